"""Distance from a point to a line segment, in any dimension (the simulator's renderer, the
mission's drift check)."""

import numpy as np


def distance_to_segment(point: np.ndarray, a: np.ndarray, b: np.ndarray) -> float:
    axis = b - a
    length2 = float(axis @ axis)
    t = 0.0 if length2 < 1e-12 else float(np.clip((point - a) @ axis / length2, 0.0, 1.0))
    return float(np.linalg.norm(point - (a + axis * t)))
