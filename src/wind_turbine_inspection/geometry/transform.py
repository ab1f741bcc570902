"""Rigid transforms between frames (REP-103: x forward, y left, z up; optical: z forward, x right, y down).

Rotations are scipy's `Rotation`; this module adds only the frame bookkeeping around it.
`Transform(a_from_b)` maps coordinates given in frame b into frame a, like tf2's lookup of
(target=a, source=b).
"""

from __future__ import annotations

import dataclasses
import math
from typing import Sequence, Tuple

import numpy as np
from scipy.spatial.transform import Rotation

# base_link -> camera optical frame rotation for a forward-looking camera (REP-103, as URDF rpy).
OPTICAL_MOUNT_RPY = (-math.pi / 2.0, 0.0, -math.pi / 2.0)


@dataclasses.dataclass(frozen=True)
class Transform:
    rotation: Rotation
    translation: np.ndarray

    @classmethod
    def identity(cls) -> Transform:
        return cls(Rotation.identity(), np.zeros(3))

    @classmethod
    def from_xyz_rpy(cls, xyz: Sequence[float], rpy: Sequence[float]) -> Transform:
        """URDF convention: rpy are fixed-axis roll (x), pitch (y), yaw (z), applied in that order."""
        return cls(Rotation.from_euler("xyz", rpy), np.asarray(xyz, dtype=float))

    @classmethod
    def from_xyz_quaternion(cls, xyz: Sequence[float], quaternion_xyzw: Sequence[float]) -> Transform:
        q = np.asarray(quaternion_xyzw, dtype=float)
        norm = float(np.linalg.norm(q))
        if not math.isfinite(norm) or norm < 1e-9:
            raise ValueError(f"not a rotation quaternion: {list(q)}")
        return cls(Rotation.from_quat(q / norm), np.asarray(xyz, dtype=float))

    @classmethod
    def from_xyz_yaw(cls, xyz: Sequence[float], yaw: float) -> Transform:
        return cls(Rotation.from_euler("z", yaw), np.asarray(xyz, dtype=float))

    def __matmul__(self, other: Transform) -> Transform:
        """(a_from_b @ b_from_c) = a_from_c."""
        return Transform(self.rotation * other.rotation, self.rotation.apply(other.translation) + self.translation)

    def inverse(self) -> Transform:
        inv = self.rotation.inv()
        return Transform(inv, -inv.apply(self.translation))

    def apply(self, points: np.ndarray) -> np.ndarray:
        """Map points (3 or N x 3) from the source frame into the target frame."""
        return self.rotation.apply(np.asarray(points, dtype=float)) + self.translation

    @property
    def quaternion_xyzw(self) -> np.ndarray:
        return self.rotation.as_quat()

    @property
    def rpy(self) -> np.ndarray:
        return self.rotation.as_euler("xyz")

    @property
    def yaw(self) -> float:
        """Heading of the x axis in the target frame's horizontal plane (rad, CCW from +x)."""
        x_axis = self.rotation.apply([1.0, 0.0, 0.0])
        return math.atan2(x_axis[1], x_axis[0])


def rotate_xy(x: float, y: float, angle: float) -> Tuple[float, float]:
    """A horizontal vector turned by `angle` (rad, CCW from above): body to world by the heading, or
    world to body by minus the heading."""
    c, s = math.cos(angle), math.sin(angle)
    return c * x - s * y, s * x + c * y


def wrap_angle(angle: float) -> float:
    """The same angle in [-pi, pi)."""
    return (angle + math.pi) % (2.0 * math.pi) - math.pi
