"""Planar geometry for the renderer: every surface of the simulated world is a plane patch.

A textured plane maps to the image by a homography, so cv2.warpPerspective draws it exactly
(perspective-correct, sub-pixel) in one C call; a flat-shaded polygon is cv2.fillConvexPoly;
and a plane's inverse depth is an affine function of the pixel, which makes depth images exact.
This module holds the small pieces those need: the view of a camera pose, clipping against the
near plane and against image lines, regions of interest, and fixed-point polygon coordinates.
"""

from __future__ import annotations

import math
from typing import Optional, Tuple

import cv2
import numpy as np

from wind_turbine_inspection.geometry import Transform

NEAR = 0.05  # m: geometry closer than this to the camera plane is clipped
FIXED_SHIFT = 4  # fillConvexPoly's fractional bits: polygons are placed to 1/16 pixel
_FIXED_SCALE = float(1 << FIXED_SHIFT)
_GUARD = 1.0e5  # px: polygons are clipped to this far outside the image before fixed-point conversion


class View:
    """A camera pose (world_from_camera) seen through the ideal pinhole K of the render canvas."""

    def __init__(self, world_from_camera: Transform, K: np.ndarray):
        if not isinstance(world_from_camera, Transform):
            raise ValueError(f"world_from_camera must be a Transform, got {type(world_from_camera).__name__}")
        translation = np.asarray(world_from_camera.translation, dtype=float).reshape(-1)
        if translation.shape != (3,) or not np.all(np.isfinite(translation)):
            raise ValueError(f"camera pose has a non-finite or malformed translation: {translation.tolist()}")
        try:
            R_wc = world_from_camera.rotation.as_matrix()
        except Exception as err:  # scipy rejects some malformed rotations itself
            raise ValueError(f"camera pose has an invalid rotation: {err}") from None
        if R_wc.shape != (3, 3) or not np.all(np.isfinite(R_wc)) or abs(np.linalg.det(R_wc) - 1.0) > 1e-6:
            raise ValueError("camera pose has a non-finite or non-rotation orientation")
        self.world_from_camera = world_from_camera
        self.K = K
        self.K_inv = np.linalg.inv(K)
        self.R_wc = R_wc
        self.R_cw = R_wc.T
        self.position = translation
        self.t_cw = -self.R_cw @ translation

    def to_camera(self, points: np.ndarray) -> np.ndarray:
        """World points (N x 3) in camera coordinates."""
        return points @ self.R_cw.T + self.t_cw

    def project(self, points_camera: np.ndarray) -> np.ndarray:
        """Canvas pixels (N x 2) of camera points with z > 0 (no check: clip first)."""
        p = points_camera @ self.K.T
        return p[:, :2] / p[:, 2:3]

    def homography(self, origin: np.ndarray, axis_u: np.ndarray, axis_v: np.ndarray) -> np.ndarray:
        """Canvas-from-texture homography of the plane patch X = origin + s * axis_u + t * axis_v."""
        columns = np.column_stack([self.R_cw @ axis_u, self.R_cw @ axis_v, self.R_cw @ origin + self.t_cw])
        return self.K @ columns

    def up_line(self) -> np.ndarray:
        """Line l with l . (x, y, 1) proportional to the world-up component of the pixel's ray.

        l . p > 0 above the horizon (the sky side), < 0 below (the ground side); its zero set is
        the horizon, the vanishing line of every horizontal plane.
        """
        return self.K_inv.T @ (self.R_cw @ np.array([0.0, 0.0, 1.0]))

    def inverse_depth_planes(self, normals: np.ndarray, offsets: np.ndarray) -> np.ndarray:
        """q (N x 3) with 1/z = q . (x, y, 1) on the world planes n . X = d (z: optical depth).

        From X = R_wc Xc + t_wc: (R_cw n) . Xc = d - n . t_wc, and Xc = z K^-1 p.
        A plane through the camera (seen edge-on) gets q = 0, like the sky.
        """
        n_cam = normals @ self.R_cw.T
        d_cam = offsets - normals @ self.position
        safe = np.abs(d_cam) > 1e-9
        q = (n_cam @ self.K_inv) / np.where(safe, d_cam, 1.0)[:, None]
        q[~safe] = 0.0
        return q


def clip_near(points_camera: np.ndarray, near: float = NEAR) -> np.ndarray:
    """The part of a convex polygon (N x 3, camera frame) with z >= near (Sutherland-Hodgman)."""
    out = []
    count = len(points_camera)
    for i in range(count):
        a, b = points_camera[i], points_camera[(i + 1) % count]
        a_in, b_in = a[2] >= near, b[2] >= near
        if a_in:
            out.append(a)
        if a_in != b_in:
            t = (near - a[2]) / (b[2] - a[2])
            out.append(a + (b - a) * t)
    return np.array(out) if out else np.zeros((0, 3))


def clip_halfplane(polygon: np.ndarray, line: np.ndarray) -> np.ndarray:
    """The part of a convex 2-D polygon (N x 2) with line . (x, y, 1) >= 0.

    Called a few dozen times per frame on polygons of a handful of vertices, so the loop runs on
    Python floats (numpy's per-element overhead would dominate).
    """
    if len(polygon) == 0:
        return polygon
    a, b, c = float(line[0]), float(line[1]), float(line[2])
    points = polygon.tolist()
    values = [a * x + b * y + c for x, y in points]
    if min(values) >= 0.0:
        return polygon
    if max(values) < 0.0:
        return np.zeros((0, 2))
    out = []
    count = len(points)
    for i in range(count):
        j = (i + 1) % count
        vi, vj = values[i], values[j]
        if vi >= 0.0:
            out.append(points[i])
        if (vi >= 0.0) != (vj >= 0.0):
            t = vi / (vi - vj)
            (xi, yi), (xj, yj) = points[i], points[j]
            out.append([xi + (xj - xi) * t, yi + (yj - yi) * t])
    return np.array(out) if len(out) >= 3 else np.zeros((0, 2))


def rectangle(width: int, height: int, margin: float = 0.5) -> np.ndarray:
    """The image rectangle as a polygon, `margin` pixels beyond the outer pixel centres."""
    return np.array([[-margin, -margin], [width - 1 + margin, -margin], [width - 1 + margin, height - 1 + margin],
                     [-margin, height - 1 + margin]])


def polygon_area(polygon: np.ndarray) -> float:
    if len(polygon) < 3:
        return 0.0
    return float(cv2.contourArea(polygon.astype(np.float32)))


def bounding_roi(polygon: np.ndarray, width: int, height: int) -> Optional[Tuple[int, int, int, int]]:
    """(x0, y0, x1, y1), end-exclusive, of the pixels a polygon may touch, within the image; None if outside."""
    if len(polygon) < 3:
        return None
    (left, top), (right, bottom) = polygon.min(axis=0).tolist(), polygon.max(axis=0).tolist()
    x0 = max(0, math.floor(left))
    y0 = max(0, math.floor(top))
    x1 = min(width, math.ceil(right) + 1)
    y1 = min(height, math.ceil(bottom) + 1)
    if x1 <= x0 or y1 <= y0:
        return None
    return x0, y0, x1, y1


def to_fixed(polygon: np.ndarray, width: int, height: int) -> np.ndarray:
    """Fixed-point (FIXED_SHIFT) int32 vertices for cv2.fillConvexPoly, clipped to a guard band first."""
    if np.abs(polygon).max() > _GUARD:
        for line in ((1.0, 0.0, _GUARD), (-1.0, 0.0, width + _GUARD), (0.0, 1.0, _GUARD),
                     (0.0, -1.0, height + _GUARD)):
            polygon = clip_halfplane(polygon, np.array(line))
            if len(polygon) == 0:
                return np.zeros((0, 2), np.int32)
    return np.round(polygon * _FIXED_SCALE).astype(np.int32)


def fill_polygon(image: np.ndarray, polygon: np.ndarray, colour, antialiased: bool = False) -> None:
    """Fill a convex polygon (canvas coordinates, N x 2) with sub-pixel placement."""
    if len(polygon) < 3:
        return
    points = to_fixed(polygon, image.shape[1], image.shape[0])
    if len(points) >= 3:
        cv2.fillConvexPoly(image, points, colour, cv2.LINE_AA if antialiased else cv2.LINE_8, FIXED_SHIFT)


def roi_mask(polygon: np.ndarray, roi: Tuple[int, int, int, int]) -> np.ndarray:
    """A uint8 mask (255 inside) of a convex polygon over an ROI."""
    x0, y0, x1, y1 = roi
    mask = np.zeros((y1 - y0, x1 - x0), np.uint8)
    fill_polygon(mask, polygon - np.array([x0, y0]), 255)
    return mask


def translated_inverse(H: np.ndarray, roi: Tuple[int, int, int, int]) -> np.ndarray:
    """Texture-from-ROI-pixel map for cv2.warpPerspective(..., WARP_INVERSE_MAP) of a canvas homography H."""
    x0, y0 = roi[0], roi[1]
    shift = np.array([[1.0, 0.0, x0], [0.0, 1.0, y0], [0.0, 0.0, 1.0]])
    return np.linalg.inv(H) @ shift
