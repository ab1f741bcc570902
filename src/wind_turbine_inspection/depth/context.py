"""What a depth strategy may know besides the image: the SLAM's state, the camera's height and attitude."""

from __future__ import annotations

import dataclasses
import math
from typing import Optional, Sequence

import numpy as np
from scipy.spatial.transform import Rotation

from wind_turbine_inspection.geometry import OPTICAL_MOUNT_RPY


def level_from_camera(mount_rpy: Sequence[float] = OPTICAL_MOUNT_RPY, body_roll: float = 0.0,
                      body_pitch: float = 0.0) -> np.ndarray:
    """3 x 3 rotation from the camera's optical frame to the level frame (x forward, z up, the body's
    heading): the mount (base_link -> optical, URDF rpy) on a body with this roll and pitch (rad).
    A stabilised camera (the Bebop's) is level whatever the body does: pass zero roll and pitch."""
    body = Rotation.from_euler("xyz", (body_roll, body_pitch, 0.0))
    mount = Rotation.from_euler("xyz", mount_rpy)
    return (body * mount).as_matrix()


@dataclasses.dataclass(frozen=True)
class DepthContext:
    # The SLAM has a map (state OK or LOST); NOT_INITIALISED = False.
    initialised: bool = False
    # m, the camera's optical centre above the ground; None = unknown (no ground depth).
    camera_height: Optional[float] = None
    # The height is measured now (an altimeter), not only known at takeoff.
    height_is_live: bool = False
    # camera optical -> level frame (z up); None = the nominal forward mount on a level body.
    level_from_camera: Optional[np.ndarray] = None

    def __post_init__(self):
        if self.camera_height is not None:
            h = float(self.camera_height)
            if not (math.isfinite(h) and h > 0.0):
                raise ValueError(f"camera_height must be a positive number of metres, got {self.camera_height}")
            object.__setattr__(self, "camera_height", h)
        if self.level_from_camera is not None:
            r = np.asarray(self.level_from_camera, dtype=float)
            if r.shape != (3, 3) or not np.all(np.isfinite(r)) or not np.allclose(r @ r.T, np.eye(3), atol=1e-6):
                raise ValueError("level_from_camera must be a 3 x 3 rotation matrix")
            object.__setattr__(self, "level_from_camera", r)

    def rotation(self) -> np.ndarray:
        return self.level_from_camera if self.level_from_camera is not None else level_from_camera()
