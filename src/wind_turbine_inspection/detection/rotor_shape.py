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

from typing import Sequence

from wind_turbine_inspection import _arm_grouping


def foreshortening(angles_rad: Sequence[float]) -> float:
    """The foreshortening of the most face-on view of a three-bladed rotor that shows blades in these
    directions (radians, any order, any convention of sign): in (0, 1], 1 face on; 0 when no view
    does (three within a half-plane; two that coincide or are opposite). For three directions the
    view is the only one; two are any two of the rotor's blades (120 deg apart in its plane), seen
    that face on at best: the angle between them is 120 deg face on and leaves it as the view turns.
    ValueError for other counts.

    For three, M u_0 = w_0 d_0 and M u_1 = w_1 d_1, the weights w_i making sum(w_i d_i) zero (each
    the cross product of the other two directions), and the singular values of the 2 x 2 M come in
    closed form; two unit vectors 120 deg apart, squeezed by f across their bisector, are
    2 atan(sqrt(3) f) apart. C++ (src/detection/rotor_shape.cpp), which the blade selection calls
    for every pair and triple it weighs."""
    return _arm_grouping.foreshortening([float(a) for a in angles_rad])
