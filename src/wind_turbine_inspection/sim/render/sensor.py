"""The camera's side of rendering: the lens, the exposure, the sensor noise and motion blur.

The scene is drawn through an ideal pinhole onto a canvas large enough to hold everything the
real lens sees; `Lens.publish` then resamples it with cv2.remap through a map computed once from
the camera model, so a point lands in the published image exactly where
`PinholeCamera.project` puts it. Exposure is a lookup table, noise a precomputed texture of which
each frame takes a window: both cost a fraction of a millisecond.
"""

from __future__ import annotations

import functools
import math
from typing import Optional, Tuple

import cv2
import numpy as np

from wind_turbine_inspection.geometry import PinholeCamera

_MAP_RESIDUAL_PX = 0.01  # how exactly the precomputed map must invert the lens (checked once)
_MAX_CANVAS_RATIO = 6.0  # a lens that needs a canvas this many times the image is not supported
_CANVAS_MARGIN = 2  # px around the map's extent, for bilinear sampling


class Lens:
    """Where each published pixel looks in the ideal pinhole canvas the scene is drawn on.

    `canvas_K` is the camera's K shifted to the canvas origin (same focal lengths, so the image
    centre keeps its resolution); `ideal_x`, `ideal_y` (float32, image-sized) are the canvas
    coordinates each published pixel samples.
    """

    def __init__(self, camera: PinholeCamera):
        self.camera = camera
        width, height = camera.width, camera.height
        u, v = np.meshgrid(np.arange(width, dtype=np.float64), np.arange(height, dtype=np.float64))
        if not camera.is_distorted:
            self.canvas_size = (width, height)
            self.canvas_K = camera.K
            self.ideal_x, self.ideal_y = u.astype(np.float32), v.astype(np.float32)
            self._maps: Optional[Tuple[np.ndarray, np.ndarray]] = None
            return
        pixels = np.stack([u.ravel(), v.ravel()], axis=1).reshape(-1, 1, 2)
        ideal = camera.undistort_pixels(pixels)
        # check: the distortion of the ideal point must give the published pixel back
        rays = np.column_stack([(ideal[:, 0] - camera.cx) / camera.fx, (ideal[:, 1] - camera.cy) / camera.fy,
                                np.ones(len(ideal))])
        back, _ = cv2.projectPoints(rays.reshape(-1, 1, 3), np.zeros(3), np.zeros(3), camera.K, camera.D)
        residual = float(np.abs(back.reshape(-1, 2) - pixels.reshape(-1, 2)).max())
        if not np.isfinite(residual) or residual > _MAP_RESIDUAL_PX:
            raise ValueError(f"the camera's distortion cannot be inverted over the whole image "
                             f"(residual {residual:.3g} px): unsupported lens")
        x0 = math.floor(float(ideal[:, 0].min())) - _CANVAS_MARGIN
        y0 = math.floor(float(ideal[:, 1].min())) - _CANVAS_MARGIN
        x1 = math.ceil(float(ideal[:, 0].max())) + _CANVAS_MARGIN + 1
        y1 = math.ceil(float(ideal[:, 1].max())) + _CANVAS_MARGIN + 1
        if (x1 - x0) * (y1 - y0) > _MAX_CANVAS_RATIO * width * height:
            raise ValueError(f"the camera's distortion needs a {x1 - x0}x{y1 - y0} canvas for a "
                             f"{width}x{height} image: unsupported lens")
        self.canvas_size = (x1 - x0, y1 - y0)
        K = camera.K.copy()
        K[0, 2] -= x0
        K[1, 2] -= y0
        self.canvas_K = K
        self.ideal_x = (ideal[:, 0] - x0).reshape(height, width).astype(np.float32)
        self.ideal_y = (ideal[:, 1] - y0).reshape(height, width).astype(np.float32)
        self._maps = cv2.convertMaps(self.ideal_x, self.ideal_y, cv2.CV_16SC2)

    @property
    def is_identity(self) -> bool:
        return self._maps is None

    def publish(self, canvas: np.ndarray) -> np.ndarray:
        """The published image (a new array) from a canvas: bilinear through the lens map."""
        if self._maps is None:
            return canvas.copy()
        return cv2.remap(canvas, self._maps[0], self._maps[1], cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)

    def publish_nearest(self, canvas: np.ndarray) -> np.ndarray:
        """The published image of a label or id canvas: nearest neighbour, values never mixed."""
        if self._maps is None:
            return canvas.copy()
        return cv2.remap(canvas, self.ideal_x, self.ideal_y, cv2.INTER_NEAREST, borderMode=cv2.BORDER_REPLICATE)


@functools.lru_cache(maxsize=8)
def lens_for(camera: PinholeCamera) -> Lens:
    """The (cached) lens of a camera: the map costs a fraction of a second to build."""
    return Lens(camera)


# --- exposure ------------------------------------------------------------------------------------

_SHOULDER = 0.8  # of full scale: above it, highlights are compressed rather than clipped


@functools.lru_cache(maxsize=256)
def _exposure_table(gain_milli: int) -> np.ndarray:
    gain = gain_milli / 1000.0
    # a gain in linear light is a scale in gamma-encoded values (gamma 2.2)
    x = np.arange(256, dtype=np.float64) / 255.0 * gain ** (1.0 / 2.2)
    knee = _SHOULDER + (1.0 - _SHOULDER) * np.tanh((x - _SHOULDER) / (1.0 - _SHOULDER))
    out = np.where(x < _SHOULDER, x, knee)
    table = np.clip(np.round(out * 255.0), 0, 255).astype(np.uint8)
    table.flags.writeable = False
    return table


def exposure_table(gain: float) -> np.ndarray:
    """256-entry uint8 table that applies the camera gain (1 = identity below the highlight shoulder)."""
    return _exposure_table(int(round(gain * 1000.0)))


# --- noise ---------------------------------------------------------------------------------------


class SensorNoise:
    """Per-pixel Gaussian sensor noise, deterministic per frame: a window into a precomputed texture.

    Adding signed noise to uint8 with saturation is two saturating OpenCV operations on the
    positive and the negative part, without a detour through a wider type.
    """

    def __init__(self, std: float, width: int, height: int, seed: int):
        self.std = float(std)
        self.width, self.height = width, height
        self.seed = int(seed)
        self._positive: Optional[np.ndarray] = None
        self._negative: Optional[np.ndarray] = None
        if self.std <= 0.0:
            return
        rng = np.random.default_rng([self.seed, 0x5E75])
        shape = (height + height // 2 + 16, width + width // 2 + 16, 3)
        noise = np.round(rng.standard_normal(shape, dtype=np.float32) * np.float32(self.std))
        self._positive = np.clip(noise, 0, 255).astype(np.uint8)
        self._negative = np.clip(-noise, 0, 255).astype(np.uint8)

    def apply(self, image: np.ndarray, frame_index: int) -> np.ndarray:
        """The image with this frame's noise (in place; also returned)."""
        if self._positive is None:
            return image
        rng = np.random.default_rng([self.seed, int(frame_index) & 0xFFFFFFFF, 0x5E76])
        oy = int(rng.integers(0, self._positive.shape[0] - self.height + 1))
        ox = int(rng.integers(0, self._positive.shape[1] - self.width + 1))
        window = (slice(oy, oy + self.height), slice(ox, ox + self.width))
        cv2.add(image, self._positive[window], dst=image)
        cv2.subtract(image, self._negative[window], dst=image)
        return image


# --- motion blur ---------------------------------------------------------------------------------

MAX_BLUR_PX = 31


def motion_blur(image: np.ndarray, dx: float, dy: float) -> np.ndarray:
    """The image smeared along the displacement (dx, dy) pixels (a line kernel); unchanged below a pixel."""
    length = math.hypot(dx, dy)
    if not np.isfinite(length) or length < 1.0:
        return image
    if length > MAX_BLUR_PX - 1:
        dx, dy = dx * (MAX_BLUR_PX - 1) / length, dy * (MAX_BLUR_PX - 1) / length
    size = 2 * int(math.ceil(max(abs(dx), abs(dy)) / 2.0)) + 1
    kernel = np.zeros((size, size), np.float32)
    c = (size - 1) / 2.0
    scale = 16  # cv2.line's shift: sub-pixel end points
    p0 = (int(round((c - dx / 2) * scale)), int(round((c - dy / 2) * scale)))
    p1 = (int(round((c + dx / 2) * scale)), int(round((c + dy / 2) * scale)))
    cv2.line(kernel, p0, p1, 1.0, 1, cv2.LINE_AA, 4)
    total = float(kernel.sum())
    if total <= 0.0:
        return image
    kernel /= total
    return cv2.filter2D(image, -1, kernel, borderType=cv2.BORDER_REFLECT)
