"""Random edge images the Hough tests hold the C++ to cv2 on, and random steps for them (a helper
module, not a test)."""

import math

import cv2
import numpy as np


def random_edges(rng, kind):
    """An edge image of random size: `specks` (random pixels), `lines` (drawn, 1-11 px thick, some beyond
    the border) or `canny` (the Canny edges of such lines)."""
    height, width = int(rng.integers(8, 260)), int(rng.integers(8, 360))
    image = np.zeros((height, width), np.uint8)
    if kind == "specks":
        image[rng.random((height, width)) < rng.uniform(0.001, 0.08)] = 255
        return image
    for _ in range(int(rng.integers(1, 8))):
        ends = rng.integers(-20, max(width, height) + 20, 4)
        cv2.line(image, (int(ends[0]), int(ends[1])), (int(ends[2]), int(ends[3])), 255, int(rng.integers(1, 12)))
    return image if kind == "lines" else cv2.Canny(cv2.GaussianBlur(image, (5, 5), 1.0), 40, 120)


def random_steps(rng):
    """(rho in px, theta in rad): the Hough transform's steps, drawn as the detector's configurations
    and odd ones take them."""
    return float(rng.choice([1.0, 2.0, 0.7])), math.radians(float(rng.choice([0.5, 1.0, 2.0, 0.3, 3.7])))
