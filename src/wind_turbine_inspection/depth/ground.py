"""The depth of a flat ground seen by a camera of known height and attitude, per pixel.

A pixel's viewing ray r (optical frame, z = 1, distortion removed) points down by `down = -(R r)_z`
in the level frame (R = level_from_camera). It meets the ground h metres below the camera at
t = h / down, at optical depth t * r_z = h / down. Rays that point up, or down by less than
`min_depression` from the horizon, or meet the ground farther than `max_depth`, get NaN: there the
depth is infinite or too sensitive to the attitude (a relative error of cot(depression) per radian).

The rays are computed once per camera and the downward components once per attitude, so a frame
costs one division per pixel.
"""

from __future__ import annotations

import math
from typing import Dict, Tuple

import numpy as np

from wind_turbine_inspection.geometry import PinholeCamera


class GroundPlane:
    def __init__(self, max_depth: float = 30.0, min_depression_deg: float = 1.0):
        if not max_depth > 0:
            raise ValueError(f"max_depth must be > 0, got {max_depth}")
        self.max_depth = float(max_depth)
        self.sin_min_depression = math.sin(math.radians(min_depression_deg))
        self._rays: Dict[PinholeCamera, Tuple[np.ndarray, np.ndarray]] = {}
        self._down: Dict[Tuple[PinholeCamera, bytes], Tuple[np.ndarray, np.ndarray]] = {}

    def rays(self, camera: PinholeCamera) -> Tuple[np.ndarray, np.ndarray]:
        """(H x W x 3 float32 rays with z = 1, H x W float32 their lengths) of every pixel centre."""
        cached = self._rays.get(camera)
        if cached is None:
            v, u = np.mgrid[0:camera.height, 0:camera.width]
            pixels = np.stack([u.ravel(), v.ravel()], axis=1).astype(np.float64)
            rays = camera.rays(pixels).reshape(camera.height, camera.width, 3).astype(np.float32)
            cached = (rays, np.linalg.norm(rays, axis=2).astype(np.float32))
            if len(self._rays) > 4:
                self._rays.clear()
            self._rays[camera] = cached
        return cached

    def downward(self, camera: PinholeCamera, level_from_camera: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
        """(down component of each ray, which rays point below the horizon by the minimum depression)."""
        r = np.ascontiguousarray(np.asarray(level_from_camera, dtype=np.float64))
        key = (camera, np.round(r, 9).tobytes())
        cached = self._down.get(key)
        if cached is None:
            rays, lengths = self.rays(camera)
            up = r[2].astype(np.float32)
            down = -(rays[:, :, 0] * up[0] + rays[:, :, 1] * up[1] + rays[:, :, 2] * up[2])
            below = down > np.float32(max(self.sin_min_depression, 1e-6)) * lengths
            cached = (down.astype(np.float32), below)
            if len(self._down) > 16:
                self._down.clear()
            self._down[key] = cached
        return cached

    def below_horizon(self, camera: PinholeCamera, level_from_camera: np.ndarray) -> np.ndarray:
        """H x W bool: the pixels whose ray points below the horizon at all."""
        down, _ = self.downward(camera, level_from_camera)
        return down > 0.0

    def depth(self, camera: PinholeCamera, level_from_camera: np.ndarray, height: float) -> np.ndarray:
        """H x W float32 optical depth of the ground `height` metres below the camera; NaN elsewhere."""
        if not (math.isfinite(height) and height > 0.0):
            raise ValueError(f"height must be a positive number of metres, got {height}")
        down, below = self.downward(camera, level_from_camera)
        with np.errstate(divide="ignore", invalid="ignore"):
            depth = np.float32(height) / down
        depth[~below | (depth > self.max_depth)] = np.nan
        return depth
