"""The debug image: the segmentation tinted, the line segments coloured by blade, the hub and the
blade directions drawn, and a one-line caption (method, blades, confidence, time).

Colours are fixed per blade index (0 red, 1 green, 2 blue, ...) so that rviz shows the same blade
in the same colour from frame to frame when the temporal filter keeps the identities; unused
segments are grey, inferred blades dashed.
"""

from __future__ import annotations

import math

import cv2
import numpy as np

from wind_turbine_inspection.detection.detection import Detection

BLADE_COLOURS = ((230, 40, 40), (40, 200, 40), (50, 90, 255), (230, 200, 30), (200, 60, 220), (30, 210, 220))
UNUSED_COLOUR = (150, 150, 150)
MASK_TINT = (255, 140, 0)
HUB_COLOUR = (255, 255, 0)


def draw_detection(rgb: np.ndarray, detection: Detection) -> np.ndarray:
    """An H x W x 3 uint8 RGB copy of `rgb` with the detection drawn on it."""
    image = rgb.copy()
    height, width = image.shape[:2]
    mask = detection.mask
    if mask is not None and mask.shape[:2] == (height, width):
        tinted = image.copy()
        tinted[mask > 0] = MASK_TINT
        image = cv2.addWeighted(image, 0.6, tinted, 0.4, 0.0)
    thickness = max(1, int(round(min(height, width) / 360)))
    for s in detection.segments:
        colour = BLADE_COLOURS[s.blade % len(BLADE_COLOURS)] if s.blade >= 0 else UNUSED_COLOUR
        _line(image, (s.u1, s.v1), (s.u2, s.v2), colour, thickness)
    if detection.found:
        hu, hv = detection.hub_uv
        inferred = detection.inferred or (False,) * len(detection.blade_angles)
        for k, (angle, length, guess) in enumerate(zip(detection.blade_angles, detection.blade_lengths_px, inferred)):
            colour = BLADE_COLOURS[k % len(BLADE_COLOURS)]
            tip = (hu + length * math.cos(angle), hv - length * math.sin(angle))
            if guess:
                _dashed(image, (hu, hv), tip, colour, thickness)
            else:
                _line(image, (hu, hv), tip, colour, thickness)
            cv2.circle(image, _fixed(tip), 4 * 16 * thickness, colour, thickness, cv2.LINE_AA, 4)
        cv2.circle(image, _fixed((hu, hv)), 6 * 16 * thickness, HUB_COLOUR, thickness + 1, cv2.LINE_AA, 4)
        cv2.drawMarker(image, (int(round(hu)), int(round(hv))), HUB_COLOUR, cv2.MARKER_CROSS, 8 * thickness, thickness)
        caption = (f"{detection.method}  {len(detection.blade_angles)} blades  "
                   f"conf {detection.confidence:.2f}  {detection.elapsed_ms:.1f} ms")
    else:
        caption = f"{detection.method}  no turbine  {detection.elapsed_ms:.1f} ms"
    scale = 0.4 * thickness
    cv2.putText(image, caption, (6, 6 + int(14 * thickness)), cv2.FONT_HERSHEY_SIMPLEX, scale, (0, 0, 0),
                thickness + 2, cv2.LINE_AA)
    cv2.putText(image, caption, (6, 6 + int(14 * thickness)), cv2.FONT_HERSHEY_SIMPLEX, scale, (255, 255, 255),
                thickness, cv2.LINE_AA)
    return image


def _fixed(point):
    """Sub-pixel drawing: OpenCV's shift=4 takes coordinates in 1/16 pixel."""
    return int(round(point[0] * 16)), int(round(point[1] * 16))


def _line(image, a, b, colour, thickness):
    if all(math.isfinite(x) for x in (*a, *b)):
        cv2.line(image, _fixed(a), _fixed(b), colour, thickness, cv2.LINE_AA, 4)


def _dashed(image, a, b, colour, thickness, dash_px: float = 8.0):
    length = math.hypot(b[0] - a[0], b[1] - a[1])
    steps = max(1, int(length / dash_px))
    for k in range(0, steps, 2):
        t0, t1 = k / steps, min(1.0, (k + 1) / steps)
        _line(image, (a[0] + (b[0] - a[0]) * t0, a[1] + (b[1] - a[1]) * t0),
              (a[0] + (b[0] - a[0]) * t1, a[1] + (b[1] - a[1]) * t1), colour, thickness)
