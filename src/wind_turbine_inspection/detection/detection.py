"""The detector's result: `Detection` (hub pixel, blade angles and lengths, confidence) and `Segment`.

Conventions (the same as the TurbineDetection message and the simulator's detection truth):
pixels are (u right, v down) with integer coordinates at pixel centres (OpenCV's convention); blade
angles are radians counter-clockwise from +u with v pointing down (pi/2 points up in the image), in
[0, 2 pi), sorted ascending; a blade's angle is the direction from the hub to its tip.

A Detection is NaN-free except for `hub_uv`, which is (NaN, NaN) exactly when `found` is False:
then the blade tuples are empty and the confidence is 0. `Detection.not_found` builds that value.
"""

from __future__ import annotations

import dataclasses
import math
from typing import NamedTuple, Optional, Tuple

import numpy as np

TWO_PI = 2.0 * math.pi


class Segment(NamedTuple):
    """An image line segment from (u1, v1) to (u2, v2); `blade` is the blade index it supports, -1 if none.
    (A named tuple, immutable: a frozen dataclass's construction, a detection's fifty of them, was a
    twentieth of an outdoor frame's Python.)"""

    u1: float
    v1: float
    u2: float
    v2: float
    blade: int = -1

    @property
    def length(self) -> float:
        return math.hypot(self.u2 - self.u1, self.v2 - self.v1)


# eq=False: `mask` is an array, which == cannot compare to one truth value
@dataclasses.dataclass(frozen=True, eq=False)
class Detection:
    found: bool
    hub_uv: Tuple[float, float]
    blade_angles: Tuple[float, ...]  # rad, CCW from +u with v down, [0, 2 pi), ascending
    blade_lengths_px: Tuple[float, ...]  # hub to the visible tip, same order as blade_angles
    confidence: float  # 0..1
    method: str  # e.g. "hsv+hough", "lab+lsd"
    segments: Tuple[Segment, ...] = ()
    elapsed_ms: float = 0.0  # the whole detect() call, segmentation included
    mask: Optional[np.ndarray] = None  # the segmentation (uint8, 0/255), for the debug image
    # Which blades were not seen but inferred (a blade hidden behind the tower), same order as blade_angles.
    inferred: Tuple[bool, ...] = ()

    @staticmethod
    def not_found(method: str, segments: Tuple[Segment, ...] = (), elapsed_ms: float = 0.0,
                  mask: Optional[np.ndarray] = None) -> Detection:
        return Detection(found=False, hub_uv=(math.nan, math.nan), blade_angles=(), blade_lengths_px=(),
                         confidence=0.0, method=method, segments=segments, elapsed_ms=float(elapsed_ms), mask=mask)

    @property
    def blade_angles_deg(self) -> Tuple[float, ...]:
        return tuple(math.degrees(a) for a in self.blade_angles)

    def with_elapsed(self, elapsed_ms: float) -> Detection:
        return dataclasses.replace(self, elapsed_ms=float(elapsed_ms))


def wrap_angle(angle: float) -> float:
    """`angle` in [0, 2 pi) (float % can round a tiny negative angle up to exactly 2 pi)."""
    wrapped = float(angle) % TWO_PI
    return 0.0 if wrapped >= TWO_PI else wrapped


def make_detection(hub_uv, angles, lengths, confidence: float, method: str, segments=(), mask=None,
                   inferred=None) -> Detection:
    """A found Detection with its blades sorted by angle and every number checked finite.

    Raises ValueError on a non-finite value: the detector treats that as "not found" rather than
    publish a NaN (the contract says outputs are NaN-free).
    """
    hub = (float(hub_uv[0]), float(hub_uv[1]))
    angles = [wrap_angle(a) for a in angles]
    lengths = [float(x) for x in lengths]
    flags = [bool(f) for f in inferred] if inferred is not None else [False] * len(angles)
    if len(lengths) != len(angles) or len(flags) != len(angles):
        raise ValueError("blade angles, lengths and inferred flags differ in number")
    values = [*hub, *angles, *lengths, float(confidence)]
    if not all(math.isfinite(v) for v in values):
        raise ValueError("non-finite value in a detection")
    order = sorted(range(len(angles)), key=lambda i: angles[i])
    return Detection(found=True, hub_uv=hub, blade_angles=tuple(angles[i] for i in order),
                     blade_lengths_px=tuple(lengths[i] for i in order),
                     confidence=float(min(1.0, max(0.0, confidence))), method=method, segments=tuple(segments),
                     mask=mask, inferred=tuple(flags[i] for i in order))
