"""Frames: the optical mount rotation and transform composition (REP-103)."""

import math

import numpy as np
import pytest

from wind_turbine_inspection.geometry import OPTICAL_MOUNT_RPY, Transform, rotate_xy, wrap_angle


def test_optical_mount_maps_camera_axes_to_body_axes():
    mount = Transform.from_xyz_rpy([0.1, 0, 0], OPTICAL_MOUNT_RPY)  # base <- camera optical
    assert mount.rotation.apply([0, 0, 1]) == pytest.approx([1, 0, 0], abs=1e-12)  # optical z = forward
    assert mount.rotation.apply([1, 0, 0]) == pytest.approx([0, -1, 0], abs=1e-12)  # optical x = right
    assert mount.rotation.apply([0, 1, 0]) == pytest.approx([0, 0, -1], abs=1e-12)  # optical y = down
    assert mount.quaternion_xyzw == pytest.approx([-0.5, 0.5, -0.5, 0.5])  # as bebop_description publishes it


def test_composition_and_inverse():
    world_base = Transform.from_xyz_yaw([1.0, 2.0, 3.0], math.pi / 2)
    base_cam = Transform.from_xyz_rpy([0.1, 0, 0], OPTICAL_MOUNT_RPY)
    world_cam = world_base @ base_cam
    # a point 5 m in front of the camera is 5 m along the body's x, which faces world +y
    assert world_cam.apply([0, 0, 5.0]) == pytest.approx([1.0, 2.0 + 0.1 + 5.0, 3.0])
    assert (world_cam.inverse() @ world_cam).apply([1, 2, 3]) == pytest.approx([1, 2, 3])
    assert world_base.yaw == pytest.approx(math.pi / 2)


def test_quaternions_must_be_rotations():
    with pytest.raises(ValueError):
        Transform.from_xyz_quaternion([0, 0, 0], [0, 0, 0, 0])
    with pytest.raises(ValueError):
        Transform.from_xyz_quaternion([0, 0, 0], [np.nan, 0, 0, 1])
    t = Transform.from_xyz_quaternion([0, 0, 0], [0, 0, 2.0, 2.0])  # normalised
    assert t.yaw == pytest.approx(math.pi / 2)


@pytest.mark.parametrize("angle, wrapped", [(0.0, 0.0), (math.pi / 2, math.pi / 2), (3 * math.pi / 2, -math.pi / 2),
                                            (-3 * math.pi / 2, math.pi / 2), (4 * math.pi + 0.1, 0.1)])
def test_wrap_angle(angle, wrapped):
    assert wrap_angle(angle) == pytest.approx(wrapped)


def test_rotate_xy_turns_a_horizontal_vector_as_a_heading_does():
    heading = 0.7
    body_to_world = Transform.from_xyz_yaw([0.0, 0.0, 0.0], heading)
    world = body_to_world.rotation.apply([1.5, -0.4, 0.0])
    assert rotate_xy(1.5, -0.4, heading) == pytest.approx((world[0], world[1]))
    assert rotate_xy(*rotate_xy(1.5, -0.4, heading), -heading) == pytest.approx((1.5, -0.4))
