"""The velocity from map poses (control/pose_velocity.py): smooth motion is followed, a new map or a
jump of the pose is not taken for motion."""

import numpy as np
import pytest

from wind_turbine_inspection.control.pose_velocity import PoseVelocity


def fly(estimate, velocity, start=0.0, seconds=2.0, rate=20.0, epoch=0, origin=(0.0, 0.0, 0.0)):
    out = None
    for k in range(int(seconds * rate)):
        t = start + k / rate
        out = estimate.update(t, np.asarray(origin) + np.asarray(velocity) * (t - start), epoch)
    return out


def test_steady_motion_is_followed():
    estimate = PoseVelocity()
    assert np.allclose(fly(estimate, [0.5, -0.2, 0.1]), [0.5, -0.2, 0.1], atol=1e-3)


def test_a_new_map_starts_the_estimate_over_at_rest():
    """The SLAM's reset: the pose jumps to the new map's origin; no velocity is taken from that."""
    estimate = PoseVelocity()
    fly(estimate, [0.5, 0.0, 0.0], origin=(5.0, 3.0, 4.0))
    after = estimate.update(2.05, [0.0, 0.0, 0.0], 1)
    assert np.allclose(after, 0.0)
    # and from then on the new map's motion, not the old
    assert np.allclose(fly(estimate, [0.0, 0.3, 0.0], start=2.1, epoch=1), [0.0, 0.3, 0.0], atol=1e-3)


def test_a_jump_before_the_new_map_is_announced_is_not_motion():
    """The pose of the new map may come before its state message: a step faster than any flight."""
    estimate = PoseVelocity(max_speed=10.0)
    fly(estimate, [0.5, 0.0, 0.0])
    after = estimate.update(2.0, [-6.0, 4.0, 0.0], 0)  # 7 m in 0.05 s
    assert np.allclose(after, 0.0) and estimate.jumps == 1
    # fast but flyable steps are motion
    estimate = PoseVelocity(max_speed=10.0)
    estimate.update(0.0, [0.0, 0.0, 0.0], 0)
    assert np.linalg.norm(estimate.update(0.05, [0.4, 0.0, 0.0], 0)) > 2.0


def test_old_repeated_and_non_finite_samples_change_nothing():
    estimate = PoseVelocity()
    before = fly(estimate, [0.5, 0.0, 0.0]).copy()
    assert np.allclose(estimate.update(1.0, [9.0, 9.0, 9.0], 0), before)  # older than the last
    assert np.allclose(estimate.update(1.95, [0.975, 0.0, 0.0], 0), before)  # the same stamp
    assert np.allclose(estimate.update(2.1, [np.nan, 0.0, 0.0], 0), before)
    assert np.allclose(estimate.update(float("nan"), [1.0, 0.0, 0.0], 0), before)


def test_a_bad_limit_is_refused():
    with pytest.raises(ValueError, match="max_speed"):
        PoseVelocity(max_speed=0.0)
