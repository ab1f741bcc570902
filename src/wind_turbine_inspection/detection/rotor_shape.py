"""Whether two or three blade directions seen from the hub can be one three-bladed rotor's.

A rotor's blades leave its hub 120 deg apart in the rotor plane. Any pinhole view maps the rays from
the hub to rays from the hub's image along the view's derivative there, a 2 x 2 linear map M, so the
image directions are d_i ~ M u_i (positive multiples) for unit vectors u_i 120 deg apart. Since the
u_i sum to zero, positive multiples of the d_i do too: three directions within one half-plane (a
gap of 180 deg or more between neighbours) are no rotor, whatever the view. Otherwise M is fixed by
the directions up to scale and in-plane rotation, and its singular values' ratio is the view's
foreshortening of the rotor plane: 1 face on, cos(theta) for a plane turned theta away (orthographic;
the derivative of a perspective view adds at most the off-axis tilt of a wide lens). Two blades are
120 deg apart in the plane: their angle in the image bounds how face on the view can be.

The detector's wrong blade sets are of this kind: the horizon's band taken for two blades opposite
each other round a point on the tower, or a patch of ground and the tower for blades beside a real
one (bench/detect_sim.py, 2026-12-24: every three-blade detection on the 40, 60 and 100-scenario
samples with a foreshortening under 0.1 had a blade 52-173 deg off; the right ones were all over 0.87).
"""

from __future__ import annotations

import math
from typing import Sequence

import numpy as np

_EVEN = np.array([[math.cos(2.0 * math.pi * k / 3.0) for k in range(2)],
                  [math.sin(2.0 * math.pi * k / 3.0) for k in range(2)]])  # u_0, u_1 as columns
_EVEN_INVERSE = np.linalg.inv(_EVEN).tolist()


def foreshortening(angles_rad: Sequence[float]) -> float:
    """The foreshortening of the most face-on view of a three-bladed rotor that shows blades in these
    directions (radians, any order, any convention of sign): in (0, 1], 1 face on; 0 when no view
    does (three within a half-plane; two that coincide or are opposite). For three directions the
    view is the only one; two are any two of the rotor's blades (120 deg apart in its plane), seen
    that face on at best: the angle between them is 120 deg face on and leaves it as the view turns.
    ValueError for other counts."""
    if len(angles_rad) == 2:
        return _pair_foreshortening(float(angles_rad[0]), float(angles_rad[1]))
    if len(angles_rad) != 3:
        raise ValueError(f"foreshortening: two or three blade directions, not {len(angles_rad)}")
    ordered = sorted(float(a) % (2.0 * math.pi) for a in angles_rad)
    d = [(math.cos(a), math.sin(a)) for a in ordered]
    # the weights making sum(w_i d_i) zero: each the 2-D cross product of the other two (an identity)
    w = [_cross(d[1], d[2]), _cross(d[2], d[0]), _cross(d[0], d[1])]
    if not (all(x > 0.0 for x in w) or all(x < 0.0 for x in w)):
        return 0.0
    # M u_0 = w_0 d_0 and M u_1 = w_1 d_1 (the sorted directions and the u_k turn the same way); then
    # M u_2 = w_2 d_2 follows from both sums being zero. Plain floats, a 2 x 2 at a time: numpy's
    # small-array calls were most of select_blades' time
    p, q = abs(w[0]), abs(w[1])
    m00, m01 = _apply(p * d[0][0], q * d[1][0])
    m10, m11 = _apply(p * d[0][1], q * d[1][1])
    smallest, largest = _singular_values(m00, m01, m10, m11)
    return smallest / largest if largest > 0.0 else 0.0


def _apply(first: float, second: float) -> tuple:
    """The row (first, second) times the inverse of the rotor's own directions u_0, u_1."""
    return (first * _EVEN_INVERSE[0][0] + second * _EVEN_INVERSE[1][0],
            first * _EVEN_INVERSE[0][1] + second * _EVEN_INVERSE[1][1])


def _singular_values(a: float, b: float, c: float, d: float) -> tuple:
    """(smallest, largest) singular value of [[a, b], [c, d]]: half the difference and the sum of the
    lengths of its conformal and anti-conformal parts (closed form, no cancellation)."""
    conformal = math.hypot(a + d, c - b)
    anti = math.hypot(a - d, b + c)
    return 0.5 * abs(conformal - anti), 0.5 * (conformal + anti)


def _pair_foreshortening(a: float, b: float) -> float:
    # two unit vectors 120 deg apart, squeezed by f across their bisector, are 2 atan(sqrt(3) f) apart,
    # squeezed along it 2 atan(sqrt(3) / f): the least squeezing that gives the angle between them
    between = abs(math.remainder(a - b, 2.0 * math.pi))
    half = math.tan(0.5 * between)
    if not 0.0 < between < math.pi or half <= 0.0:
        return 0.0
    return min(half / math.sqrt(3.0), math.sqrt(3.0) / half)


def _cross(p, q) -> float:
    return p[0] * q[1] - p[1] * q[0]
