"""The tapering blade the detection tests draw (a helper module, not a test)."""

import math

import cv2
import numpy as np


def draw_blade(image, hub, angle_rad, length, root_px, tip_px, colour=255):
    """A straight blade tapering from `root_px` wide at `hub` to `tip_px` at its tip, filled with
    `colour` (anti-aliased, sub-pixel corners); the angle counter-clockwise from +u with v down.
    Returns the tip."""
    hub = np.asarray(hub, np.float64)
    direction = np.array([math.cos(angle_rad), -math.sin(angle_rad)])
    across = np.array([-direction[1], direction[0]])
    tip = hub + length * direction
    corners = np.array([hub + 0.5 * root_px * across, tip + 0.5 * tip_px * across,
                        tip - 0.5 * tip_px * across, hub - 0.5 * root_px * across])
    cv2.fillPoly(image, [np.round(corners * 16).astype(np.int32)], colour, cv2.LINE_AA, 4)
    return tip
