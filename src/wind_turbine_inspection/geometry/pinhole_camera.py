"""The pinhole camera with lens distortion, as ROS describes it in sensor_msgs/CameraInfo.

Projection and undistortion are OpenCV's (cv2.projectPoints, cv2.undistortPointsIter), so the
simulator, the planner and the C++ SLAM (which also uses OpenCV) agree on the model exactly.
Pixel coordinates follow ROS and OpenCV: +u right, +v down, the centre of the top-left pixel at
(0, 0). Camera coordinates are the optical frame: +z forward, +x right, +y down.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any, Tuple

import cv2
import numpy as np

from wind_turbine_inspection.schema import ConfigError, read_yaml_mapping, require

# Distortion models OpenCV's standard model covers, with the coefficient counts ROS uses.
_SUPPORTED_MODELS = {"plumb_bob": (4, 5, 8), "rational_polynomial": (8,)}
# cv2.undistortPoints stops after 5 iterations, up to half a pixel off at the corners of a strong
# lens (the AR.Drone's); iterate to convergence instead.
_UNDISTORT_CRITERIA = (cv2.TERM_CRITERIA_COUNT | cv2.TERM_CRITERIA_EPS, 200, 1e-12)


@dataclasses.dataclass(frozen=True)
class PinholeCamera:
    width: int
    height: int
    fx: float
    fy: float
    cx: float
    cy: float
    distortion: Tuple[float, ...] = (0.0, 0.0, 0.0, 0.0, 0.0)
    distortion_model: str = "plumb_bob"

    def __post_init__(self):
        object.__setattr__(self, "distortion", tuple(float(d) for d in self.distortion))
        self.validate()

    def validate(self) -> None:
        require(self.width > 0 and self.height > 0, "width",
                f"image size must be positive, got {self.width}x{self.height}")
        for name in ("fx", "fy"):
            value = getattr(self, name)
            require(math.isfinite(value) and value > 0, name,
                    f"must be a positive focal length in pixels, got {value}")
        for name in ("cx", "cy"):
            value = getattr(self, name)
            require(math.isfinite(value), name, f"must be finite, got {value}")
        counts = _SUPPORTED_MODELS.get(self.distortion_model)
        require(counts is not None, "distortion_model",
                f"unsupported model {self.distortion_model!r} (supported: {', '.join(_SUPPORTED_MODELS)})")
        allowed = " or ".join(map(str, counts))
        require(len(self.distortion) in counts, "distortion",
                f"{self.distortion_model} takes {allowed} coefficients, got {len(self.distortion)}")
        require(all(math.isfinite(d) for d in self.distortion), "distortion", "coefficients must be finite")

    # --- construction -----------------------------------------------------------------------

    @classmethod
    def from_camera_info(cls, info: Any) -> PinholeCamera:
        """From a sensor_msgs/CameraInfo (or anything with its ROS 1 field names)."""
        k = list(info.K)
        if len(k) != 9:
            raise ConfigError("camera_info.K", f"expected 9 values, got {len(k)}")
        try:
            return cls(width=int(info.width), height=int(info.height), fx=float(k[0]), fy=float(k[4]),
                       cx=float(k[2]), cy=float(k[5]), distortion=tuple(info.D) or (0.0,) * 5,
                       distortion_model=info.distortion_model or "plumb_bob")
        except ConfigError as err:
            raise err.prefixed("camera_info") from None

    @classmethod
    def from_calibration_yaml(cls, path: str) -> PinholeCamera:
        """From a camera_calibration / camera_info_manager YAML file (image_width, camera_matrix, ...)."""
        data = read_yaml_mapping(path)
        try:
            k = data["camera_matrix"]["data"]
            return cls(width=int(data["image_width"]), height=int(data["image_height"]),
                       fx=float(k[0]), fy=float(k[4]), cx=float(k[2]), cy=float(k[5]),
                       distortion=tuple(data.get("distortion_coefficients", {}).get("data", (0.0,) * 5)),
                       distortion_model=data.get("distortion_model", "plumb_bob"))
        except (KeyError, IndexError, TypeError, ValueError) as err:
            if isinstance(err, ConfigError):
                raise ConfigError(str(path), str(err)) from None
            raise ConfigError(str(path), f"not a camera calibration file ({err!r})") from None

    @classmethod
    def from_horizontal_fov(cls, width: int, height: int, hfov_rad: float) -> PinholeCamera:
        """An ideal camera as Gazebo's camera plugin makes it: square pixels, centre at half the size.

        Gazebo puts the principal point at ((w + 1) / 2, (h + 1) / 2), as tum_simulator's camera_info shows.
        """
        f = (width / 2.0) / math.tan(hfov_rad / 2.0)
        return cls(width=width, height=height, fx=f, fy=f, cx=(width + 1) / 2.0, cy=(height + 1) / 2.0)

    def scaled(self, width: int, height: int) -> PinholeCamera:
        """The same lens at another image size (a resized stream)."""
        sx, sy = width / self.width, height / self.height
        return dataclasses.replace(self, width=width, height=height, fx=self.fx * sx, fy=self.fy * sy,
                                   cx=(self.cx + 0.5) * sx - 0.5, cy=(self.cy + 0.5) * sy - 0.5)

    # --- matrices ---------------------------------------------------------------------------

    @property
    def K(self) -> np.ndarray:
        return np.array([[self.fx, 0.0, self.cx], [0.0, self.fy, self.cy], [0.0, 0.0, 1.0]])

    @property
    def D(self) -> np.ndarray:
        return np.asarray(self.distortion, dtype=float)

    @property
    def is_distorted(self) -> bool:
        return any(d != 0.0 for d in self.distortion)

    @property
    def horizontal_fov(self) -> float:
        """Horizontal field of view in radians (of the undistorted pinhole)."""
        return 2.0 * math.atan2(self.width / 2.0, self.fx)

    def camera_info_fields(self) -> dict:
        """The sensor_msgs/CameraInfo fields (ROS 1 names) of this camera, for a node to fill a message."""
        k = self.K.ravel().tolist()
        return {"width": self.width, "height": self.height, "distortion_model": self.distortion_model,
                "D": list(self.distortion), "K": k, "R": [1.0, 0, 0, 0, 1.0, 0, 0, 0, 1.0],
                "P": [self.fx, 0.0, self.cx, 0.0, 0.0, self.fy, self.cy, 0.0, 0.0, 0.0, 1.0, 0.0]}

    # --- geometry ---------------------------------------------------------------------------

    def project(self, points: np.ndarray) -> np.ndarray:
        """Pixels (N x 2) of camera-frame points (N x 3); NaN for points not in front of the camera."""
        pts = np.asarray(points, dtype=float).reshape(-1, 3)
        out = np.full((len(pts), 2), np.nan)
        front = pts[:, 2] > 1e-9
        if np.any(front):
            pixels, _ = cv2.projectPoints(pts[front].reshape(-1, 1, 3), np.zeros(3), np.zeros(3), self.K, self.D)
            out[front] = pixels.reshape(-1, 2)
        return out

    def undistort_pixels(self, pixels: np.ndarray) -> np.ndarray:
        """Where the pixels (N x 2) would be seen by the same camera without distortion."""
        px = np.asarray(pixels, dtype=float).reshape(-1, 1, 2)
        if not self.is_distorted:
            return px.reshape(-1, 2).copy()
        return cv2.undistortPointsIter(px, self.K, self.D, None, self.K, _UNDISTORT_CRITERIA).reshape(-1, 2)

    def rays(self, pixels: np.ndarray) -> np.ndarray:
        """Camera-frame viewing directions (N x 3, z = 1) through the pixels, distortion removed."""
        px = np.asarray(pixels, dtype=float).reshape(-1, 1, 2)
        normalised = cv2.undistortPointsIter(px, self.K, self.D, None, None, _UNDISTORT_CRITERIA).reshape(-1, 2)
        return np.hstack([normalised, np.ones((len(normalised), 1))])

    def back_project(self, pixels: np.ndarray, depth) -> np.ndarray:
        """Camera-frame points (N x 3) seen at the pixels at depth z (scalar or N values, metres)."""
        return self.rays(pixels) * np.asarray(depth, dtype=float).reshape(-1, 1)

    def contains(self, pixels: np.ndarray, margin: float = 0.0) -> np.ndarray:
        """Which pixels (N x 2) lie inside the image, `margin` pixels from its border."""
        px = np.asarray(pixels, dtype=float).reshape(-1, 2)
        with np.errstate(invalid="ignore"):
            return ((px[:, 0] >= -0.5 + margin) & (px[:, 0] <= self.width - 0.5 - margin)
                    & (px[:, 1] >= -0.5 + margin) & (px[:, 1] <= self.height - 0.5 - margin))
