"""A blade's axis in a close view of the rotor: the image line along the middle of its silhouette,
near where a model of the turbine predicts it.

Why not the detector: from the hub waypoint, 3-4 m off, the rotor overflows the frame (no tips, a
large spinner, the nacelle's side when the rotor is yawed), which the whole-rotor detector rejects.
Here the plan's model already says where each blade should be, so each is measured alone:
cross-sections of the mask perpendicular to the predicted direction, every `step_px` along it; the
middle of the run of mask that crosses the predicted axis, when that run is a plausible blade (not
much wider or narrower than the model's chord there, not cut by the window's ends); a robust line
through the middles (`cv2.fitLine`, Huber), then the same again along that line. A silhouette's
middle is the axis's image for a round rod and within a pixel of it for a flat blade seen nearly
face on.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Optional, Tuple

import cv2
import numpy as np


@dataclasses.dataclass(frozen=True)
class AxisPrediction:
    origin_uv: Tuple[float, float]  # a point of the axis: the hub's pixel
    angle: float  # rad, CCW from +u with v down (the detector's convention)
    start_px: float  # how far from the origin the blade clears the spinner
    # the silhouette's expected width (px) at start_px and at end_px from the origin, linear between
    # and beyond (the chord tapers, perspective changes it); a run is this blade within
    # `width_tolerance` times it either way (wider: the nacelle, the tower or another blade merged)
    start_width_px: float
    end_px: float
    end_width_px: float

    def width_at(self, s: float) -> float:
        span = self.end_px - self.start_px
        t = 0.0 if abs(span) < 1e-9 else (s - self.start_px) / span
        return max(1.0, self.start_width_px + t * (self.end_width_px - self.start_width_px))


@dataclasses.dataclass(frozen=True)
class ImageLine:
    point_uv: Tuple[float, float]  # the line's point nearest the prediction's origin
    angle: float  # rad, CCW from +u with v down, pointing away from the origin
    samples: int  # cross-sections that gave a middle
    rms_px: float  # the middles' spread about the line


def close_mask(mask: np.ndarray, close_px: int) -> np.ndarray:
    """The segmentation with its speckle holes closed (a blade's run must not break in two)."""
    if close_px <= 1:
        return mask
    return cv2.morphologyEx(mask, cv2.MORPH_CLOSE, np.ones((close_px, close_px), np.uint8))


def _run_middle(values: np.ndarray, centre: int) -> Optional[Tuple[float, float]]:
    """(middle, width) in samples of the run of True that contains `centre`, or of the nearest run
    within a quarter of the window; None when there is none or it reaches the window's ends."""
    on = np.flatnonzero(values)
    if len(on) == 0:
        return None
    k = int(on[np.argmin(np.abs(on - centre))])
    if abs(k - centre) > len(values) // 4:
        return None
    lo, hi = k, k
    while lo > 0 and values[lo - 1]:
        lo -= 1
    while hi < len(values) - 1 and values[hi + 1]:
        hi += 1
    if lo == 0 or hi == len(values) - 1:
        return None
    return 0.5 * (lo + hi), float(hi - lo + 1)


def _middles(mask: np.ndarray, origin: np.ndarray, angle: float, prediction: AxisPrediction, step: float,
             tolerance: float) -> np.ndarray:
    """The middles (N x 2, pixels) of the blade's cross-sections from its start out to the border."""
    height, width = mask.shape[:2]
    along = np.array([math.cos(angle), -math.sin(angle)])
    across = np.array([along[1], -along[0]])
    out = []
    s = prediction.start_px
    while True:
        expected = prediction.width_at(s)
        half = int(math.ceil(tolerance * expected))
        offsets = np.arange(-half, half + 1, dtype=float)
        centre = origin + s * along
        if not (0.0 <= centre[0] < width and 0.0 <= centre[1] < height):
            break
        points = centre[None, :] + offsets[:, None] * across[None, :]
        cols, rows = np.round(points[:, 0]).astype(int), np.round(points[:, 1]).astype(int)
        inside = (cols >= 0) & (cols < width) & (rows >= 0) & (rows < height)
        values = np.zeros(len(offsets), bool)
        values[inside] = mask[rows[inside], cols[inside]] > 0
        # outside the image the run's end is unknown: treat as a cut
        values[~inside] = True
        run = _run_middle(values, half)
        if run is not None and expected / tolerance <= run[1] <= expected * tolerance:
            out.append(centre + (run[0] - half) * across)
        s += step
    return np.array(out).reshape(-1, 2)


def measure_axis(mask: np.ndarray, prediction: AxisPrediction, step_px: float = 4.0, min_samples: int = 20,
                 passes: int = 2, width_tolerance: float = 1.3) -> Optional[ImageLine]:
    """The blade's axis in the mask (uint8, 0 / 255, already closed), or None with fewer than
    `min_samples` cross-sections that show it."""
    if mask.ndim != 2 or mask.size == 0:
        raise ValueError(f"expected a 2-D mask, got shape {mask.shape}")
    origin = np.asarray(prediction.origin_uv, dtype=float)
    if not (np.all(np.isfinite(origin)) and math.isfinite(prediction.angle)):
        return None
    angle, line = prediction.angle, None
    for _ in range(passes):
        middles = _middles(mask, origin, angle, prediction, step_px, width_tolerance)
        if len(middles) < min_samples:
            return None
        vx, vy, x0, y0 = cv2.fitLine(middles.astype(np.float32), cv2.DIST_HUBER, 0, 0.01, 0.01).ravel()
        direction = np.array([vx, vy], dtype=float)
        if direction @ np.array([math.cos(angle), -math.sin(angle)]) < 0:
            direction = -direction
        base = np.array([x0, y0], dtype=float)
        nearest = base + ((origin - base) @ direction) * direction
        offsets = (middles - base) @ np.array([direction[1], -direction[0]])
        angle = math.atan2(-direction[1], direction[0])
        line = ImageLine((float(nearest[0]), float(nearest[1])), angle, len(middles),
                         float(np.sqrt(np.mean(offsets ** 2))))
        origin = nearest  # the next pass walks along the line measured
    return line
