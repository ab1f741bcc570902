"""SLAM scoring (evaluation/slam_scoring.py): alignment, the scale's direction, interpolation, TUM files."""

import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from wind_turbine_inspection.evaluation.slam_scoring import (
    Poses,
    error_at,
    interpolate,
    read_tum,
    score_trajectory,
    write_tum,
)


def circle(n=200, rate=30.0):
    t = 1.0 + np.arange(n) / rate
    xyz = np.column_stack([3.0 * np.cos(t), 2.0 * np.sin(t), 1.0 + 0.3 * t])
    quat = Rotation.from_euler("z", t).as_quat()
    return Poses(t, xyz, quat)


def moved(poses, rotation, translation, scale=1.0):
    r = Rotation.from_euler("xyz", rotation)
    return Poses(poses.stamps, scale * r.apply(poses.xyz) + translation,
                 (r * Rotation.from_quat(poses.quat_xyzw)).as_quat())


def test_a_rigidly_moved_trajectory_scores_zero():
    ref = circle()
    est = moved(ref, (0.1, -0.2, 1.0), (5.0, -3.0, 2.0))
    f = score_trajectory(est, ref).figures
    assert f["ate_se3_m"]["rmse"] < 1e-6 and f["ate_sim3_m"]["rmse"] < 1e-6
    assert f["scale"] == pytest.approx(1.0, abs=1e-6)
    assert f["rpe_frame"]["translation_rmse_m"] < 1e-6 and f["rpe_1s"]["delta_frames"] == 30


def test_scale_is_the_maps_size_over_the_worlds():
    ref = circle()
    est = moved(ref, (0.0, 0.0, 0.5), (1.0, 2.0, 0.0), scale=0.5)  # the map half as large as the world
    f = score_trajectory(est, ref).figures
    assert f["scale"] == pytest.approx(0.5, rel=1e-6)
    assert f["scale_error"] == pytest.approx(0.5, rel=1e-6)
    assert f["ate_sim3_m"]["rmse"] < 1e-6
    assert f["ate_se3_m"]["rmse"] > 0.5  # no scale correction in the headline


def test_noise_shows_in_ate_and_a_straight_line_is_aligned_at_its_first_pose():
    ref = circle()
    rng = np.random.default_rng(1)
    est = Poses(ref.stamps, ref.xyz + rng.normal(0, 0.01, ref.xyz.shape), ref.quat_xyzw)
    f = score_trajectory(est, ref).figures
    assert 0.012 < f["ate_se3_m"]["rmse"] < 0.02  # sqrt(3) * 0.01, less what the alignment absorbs
    t = 1.0 + np.arange(100) / 10.0
    line = Poses(t, np.column_stack([np.zeros(100), np.zeros(100), 0.5 * t]), np.tile([0, 0, 0, 1.0], (100, 1)))
    f = score_trajectory(moved(line, (0, 0, 0.3), (1, 1, 1)), line).figures
    assert f["alignment"].startswith("first pose")
    assert f["ate_se3_m"]["rmse"] < 1e-6


def test_reference_is_interpolated_at_the_estimates_stamps_and_gaps_are_left_out():
    ref = Poses([0.0, 1.0, 2.0, 10.0], [[0, 0, 0], [1, 0, 0], [2, 0, 0], [3, 0, 0]], np.tile([0, 0, 0, 1.0], (4, 1)))
    at, keep = interpolate(ref, [0.5, 1.5, 5.0, 11.0], max_gap=1.5)
    assert list(keep) == [True, True, False, False]
    np.testing.assert_allclose(at.xyz[:, 0], [0.5, 1.5])


def test_too_few_matches_are_refused():
    ref = circle()
    with pytest.raises(ValueError, match="ground truth"):
        score_trajectory(Poses([100.0, 101.0, 102.0], np.zeros((3, 3)), np.tile([0, 0, 0, 1.0], (3, 1))), ref)


def test_poses_are_checked_and_tum_files_round_trip(tmp_path):
    with pytest.raises(ValueError):
        Poses([0.0, 0.0], np.zeros((2, 3)), np.tile([0, 0, 0, 1.0], (2, 1)))
    with pytest.raises(ValueError):
        Poses([0.0], [[math.nan, 0, 0]], [[0, 0, 0, 1.0]])
    with pytest.raises(ValueError):
        Poses([0.0], [[0, 0, 0]], [[0, 0, 0, 0.0]])
    ref = circle(20)
    path = tmp_path / "t.tum"
    write_tum(path, ref)
    back = read_tum(path)
    np.testing.assert_allclose(back.stamps, ref.stamps, atol=1e-9)
    np.testing.assert_allclose(back.xyz, ref.xyz, atol=1e-6)
    (tmp_path / "bad.tum").write_text("1 2 3\n")
    with pytest.raises(ValueError, match="8 numbers"):
        read_tum(tmp_path / "bad.tum")


def test_error_at_a_stamp():
    ref = circle()
    est = Poses(ref.stamps, ref.xyz + [[0.0, 0.0, 0.0]] * len(ref), ref.quat_xyzw)
    score = score_trajectory(est, ref)
    assert error_at(score, ref.stamps[50]) < 1e-6
    assert error_at(score, 1e9) is None
