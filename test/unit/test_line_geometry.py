"""The detector's geometry in C++ (wind_turbine_inspection._line_geometry, _edge_segments, and the
polar sampling of _arm_measurement): the hub vote, the segments along each arm, the edge axes and
where the axes meet, the standard Hough's runs and the segment fits, against the numpy code they
replaced (line_geometry_reference.py) on random and simulator inputs, against known geometry, and
refusing bad arrays."""

import copy
import ctypes
import ctypes.util
import dataclasses
import math

import cv2
import line_geometry_reference as reference  # test/unit's helper
import numpy as np
import pytest
import sim_views  # test/unit's helper

from wind_turbine_inspection import _arm_measurement, _edge_segments, _line_geometry
from wind_turbine_inspection.detection import grouping, hub, lines, segmentation
from wind_turbine_inspection.detection.config import load_detector_config

CONFIG = load_detector_config("sim")


def _drawn_rotor(rng, size=(360, 640)):
    """A mask of three blades round a random hub, with a tower and specks, and its Hough segments."""
    mask = np.zeros(size, np.uint8)
    centre = np.array([rng.uniform(150, size[1] - 150), rng.uniform(100, size[0] - 100)])
    phase = rng.uniform(0, 2 * math.pi)
    for k in range(3):
        angle = phase + 2 * math.pi * k / 3
        tip = centre + rng.uniform(70, 140) * np.array([math.cos(angle), -math.sin(angle)])
        cv2.line(mask, tuple(int(x) for x in centre), tuple(int(x) for x in tip), 255, int(rng.integers(5, 14)))
    cv2.line(mask, tuple(int(x) for x in centre), (int(centre[0]), size[0] - 1), 255, 12)
    for _ in range(int(rng.integers(0, 6))):
        cv2.circle(mask, (int(rng.integers(0, size[1])), int(rng.integers(0, size[0]))), int(rng.integers(2, 9)), 255,
                   -1)
    segments = lines.detect_segments(None, mask, CONFIG.edges, CONFIG.lines)
    return mask, centre, segments


@pytest.mark.parametrize("seed", range(12))
def test_the_hub_vote_is_the_numpy_vote(seed):
    mask, _, segments = _drawn_rotor(np.random.default_rng(seed))
    for count, separation in ((1, 20.0), (3, 12.0)):
        fast = hub.vote_hubs(segments, mask, 20.0, 4.0, count, separation_px=separation)
        slow = reference.vote_hubs(segments, mask, 20.0, 4.0, count, separation_px=separation)
        assert len(fast) == len(slow)
        if fast:
            np.testing.assert_allclose(fast, slow, rtol=0, atol=1e-9)


def test_within_distance_decides_as_the_c_librarys_hypot():
    """withinDistance (the vote's centroids) against libm's hypot <= radius: random offsets, offsets on
    the circle and an ulp or two off it either way, huge, tiny and NaN ones."""
    libm = ctypes.CDLL(ctypes.util.find_library("m"))
    libm.hypot.restype = ctypes.c_double
    libm.hypot.argtypes = (ctypes.c_double, ctypes.c_double)
    rng = np.random.default_rng(8)
    cases = []
    for radius in rng.uniform(0.5, 200.0, 2000):
        angle = rng.uniform(0, 2 * math.pi)
        on = (radius * math.cos(angle), radius * math.sin(angle))
        cases.append((*on, radius))
        for steps in (1, 2, 3):
            cases.append((np.nextafter(on[0], math.copysign(math.inf, on[0])) if steps != 2 else on[0],
                          on[1] if steps == 1 else np.nextafter(on[1], -math.copysign(math.inf, on[1])), radius))
        cases.append((*rng.uniform(-300, 300, 2), radius))
    cases += [(3.0, 4.0, 5.0), (1e200, 1e200, 1.0), (1e-300, 0.0, 1e-3), (math.nan, 0.0, 1.0), (math.inf, 1.0, 1.0)]
    inside = 0
    for dx, dy, radius in cases:
        expected = libm.hypot(dx, dy) <= radius
        assert _line_geometry.within_distance(dx, dy, radius) == expected, (dx, dy, radius)
        inside += expected
    assert 0 < inside < len(cases)


def test_the_vote_finds_a_drawn_hub_and_nothing_without_segments():
    mask, centre, segments = _drawn_rotor(np.random.default_rng(3))
    guesses = hub.vote_hubs(segments, mask, 20.0, 4.0, 3)
    assert math.hypot(*(np.asarray(guesses[0]) - centre)) < 6.0
    assert hub.vote_hubs(segments[:1], mask, 20.0, 4.0) == []
    assert hub.vote_hubs(segments, np.zeros_like(mask), 20.0, 4.0) == []  # off the mask: no vote


@pytest.mark.parametrize("seed", range(20))
def test_the_lines_meet_where_numpy_has_them_meet(seed):
    rng = np.random.default_rng(100 + seed)
    n = int(rng.integers(2, 6))
    target = rng.uniform(0, 600, 2)
    angles = rng.uniform(0, math.pi, n)
    directions = np.column_stack([np.cos(angles), np.sin(angles)]) * rng.uniform(0.5, 2.0, (n, 1))
    points = target + directions * rng.uniform(-100, 100, (n, 1)) + rng.normal(0, 2.0, (n, 2))
    if seed % 4 == 0:
        points[0] += 40.0  # an outlier to drop
    weights = rng.uniform(0.5, 3.0, n)
    for method in ("least_squares", "intersections"):
        fast_hub, fast_residuals = hub.intersect_lines(points, directions, weights, method)
        slow_hub, slow_residuals = reference.intersect_lines(points, directions, weights, method)
        assert (fast_hub is None) == (slow_hub is None)
        if fast_hub is not None:
            np.testing.assert_allclose(fast_hub, slow_hub, rtol=0, atol=1e-9)
        np.testing.assert_allclose(fast_residuals, slow_residuals, rtol=0, atol=1e-9)


def test_lines_through_one_point_meet_there_and_parallel_lines_nowhere():
    target = np.array([123.5, 67.25])
    directions = np.array([[1.0, 0.2], [-0.3, 1.0], [0.7, -0.7]])
    points = target + directions * np.array([[10.0], [-25.0], [40.0]])
    for method in ("least_squares", "intersections"):
        found, residuals = hub.intersect_lines(points, directions, [1.0, 2.0, 1.0], method)
        np.testing.assert_allclose(found, target, atol=1e-9)
        assert residuals.max() < 1e-9
    found, residuals = hub.intersect_lines([[0.0, 0.0], [0.0, 5.0]], [[1.0, 0.0], [2.0, 0.0]], [1.0, 1.0])
    assert found is None and np.isinf(residuals).all()
    found, residuals = hub.intersect_lines(np.zeros((0, 2)), np.zeros((0, 2)), [])
    assert found is None and len(residuals) == 0
    with pytest.raises(ValueError, match="method"):
        hub.intersect_lines(points, directions, [1.0, 1.0, 1.0], "median")


def _arms_of(mask, centre):
    view = grouping.polar_view(mask, centre, 12.0, CONFIG.grouping)
    return grouping.measure_arms(view, CONFIG.grouping, CONFIG.hub, CONFIG.angles)


def test_a_segment_turned_off_the_arm_is_not_its_edge():
    """Near the hub a line crossing the arm (the horizon through the spinner) lies in its cone and
    passes near the hub: only its turn from the axis tells it from the blade's edge."""
    hub = np.array([300.0, 200.0])
    edge = [320.0, 205.0, 450.0, 203.0]  # along the arm, 1 deg off its axis
    crossing = [305.0, 197.0, 345.0, 220.0]  # 30 deg off, in the cone, its line 5 px from the hub
    segments = np.array([edge, crossing])

    def assigned(config):
        arm = grouping.Arm(index=0, kind="blade", axis_direction=np.array([1.0, 0.0]), root_width=10.0,
                           length=200.0, extent=190.0)
        grouping.assign_segments([arm], segments, hub, config)
        return sorted(int(k) for k in arm.segment_ids)

    assert assigned(CONFIG.grouping) == [0]
    assert assigned(dataclasses.replace(CONFIG.grouping, max_edge_turn_deg=90.0)) == [0, 1]
    assert assigned(dataclasses.replace(CONFIG.grouping, max_edge_turn_deg=35.0)) == [0, 1]


@pytest.mark.parametrize("seed", range(12))
def test_the_segments_of_each_arm_and_its_edge_axis_are_numpy_s(seed):
    mask, centre, segments = _drawn_rotor(np.random.default_rng(200 + seed))
    arms = _arms_of(mask, centre)
    slow_arms = copy.deepcopy(arms)
    grouping.assign_segments(arms, segments, centre, CONFIG.grouping)
    reference.assign_segments(slow_arms, segments, centre, CONFIG.grouping)
    assert any(len(a.segment_ids) for a in arms)
    for fast, slow in zip(arms, slow_arms):
        assert list(fast.segment_ids) == list(slow.segment_ids)
        assert fast.edge_length == pytest.approx(slow.edge_length, abs=1e-9)
        fast_axis, slow_axis = grouping.edge_axis(fast, segments), reference.edge_axis(slow, segments)
        assert (fast_axis is None) == (slow_axis is None)
        if fast_axis is not None:
            np.testing.assert_allclose(np.concatenate(fast_axis), np.concatenate(slow_axis), rtol=0, atol=1e-9)


def test_a_blade_drawn_between_two_edges_has_its_axis_between_them():
    arm = grouping.Arm(index=0, kind="blade", direction=0.0, length=200.0, axis_point=np.array([100.0, 50.0]),
                       axis_direction=np.array([1.0, 0.0]))
    segments = np.array([[20.0, 44.0, 180.0, 48.0], [20.0, 56.0, 180.0, 52.0]])  # edges converging on +u
    arm.segment_ids = np.array([0, 1])
    point, direction = grouping.edge_axis(arm, segments)
    assert point[1] == pytest.approx(50.0, abs=1e-9) and direction[1] == pytest.approx(0.0, abs=1e-9)
    assert direction[0] == pytest.approx(1.0)
    arm.segment_ids = np.array([0])  # one edge: no bisector
    assert grouping.edge_axis(arm, segments) is None


@pytest.mark.parametrize("gap", [1, 3, 7])
def test_the_polar_view_is_numpy_s_to_the_bit(gap):
    rng = np.random.default_rng(gap)
    for _ in range(6):
        mask, centre, _ = _drawn_rotor(rng)
        mask = cv2.GaussianBlur(mask, (3, 3), 0)  # grey edges: samples near the 128 threshold
        hub_uv = centre + rng.uniform(-3, 3, 2)
        columns, rays = int(rng.integers(50, 400)), int(rng.choice([90, 360, 361]))
        start = int(rng.integers(0, 20))
        fast = _arm_measurement.sample_polar(mask, float(hub_uv[0]), float(hub_uv[1]), 250.0, columns, rays, start,
                                             gap)
        slow = reference.polar_samples(mask, hub_uv, 250.0, columns, rays, start, gap)
        for a, b in zip(fast, slow):
            np.testing.assert_array_equal(a, b)


@pytest.mark.parametrize("seed", range(8))
def test_the_view_sampled_for_the_arms_measures_the_arms_of_the_full_view(seed):
    """polar_view samples only what measure_arms reads (each ray out to its reach, each arm's rays out to
    its longest): the same reach and the same arms, every field to the bit, from far fewer samples,
    and every sample it took is warpPolar's. Hubs on and off the drawn rotor (off it: short rays, arms
    that wrap round ray 0)."""
    rng = np.random.default_rng(500 + seed)
    mask, centre, _ = _drawn_rotor(rng)
    mask = cv2.GaussianBlur(mask, (3, 3), 0)
    skipped, total = 0, 0  # the full view's non-empty samples, and those the other did not take
    for hub_uv in (centre, centre + rng.uniform(-15, 15, 2)):
        for scale in (1.0, 0.5):
            full = grouping.polar_view(mask, hub_uv, 12.0 * scale, CONFIG.grouping, scale=scale, full=True)
            lazy = grouping.polar_view(mask, hub_uv, 12.0 * scale, CONFIG.grouping, scale=scale)
            np.testing.assert_array_equal(lazy.reach, full.reach)
            width = lazy.samples.shape[1]
            assert lazy.binary.shape == lazy.samples.shape and width <= full.samples.shape[1]
            sampled = lazy.samples > 0
            np.testing.assert_array_equal(lazy.samples[sampled], full.samples[:, :width][sampled])
            np.testing.assert_array_equal(lazy.binary, (lazy.samples >= 128).astype(np.uint8))
            arms = [grouping.measure_arms(v, CONFIG.grouping, CONFIG.hub, CONFIG.angles, scale=scale)
                    for v in (full, lazy)]
            assert len(arms[0]) >= 2 and repr(arms[0]) == repr(arms[1])
            non_empty = int(np.count_nonzero(full.samples))
            total += non_empty
            skipped += non_empty - int(np.count_nonzero(sampled))
    assert skipped > 0.1 * total  # the mask beyond the arms' reach (the tower's foot, specks) is not sampled


def test_every_sample_the_lazy_view_takes_is_warp_polar_s_on_random_grey_images():
    """The polar view's own bilinear sample (SSE2 four at a time inside the image, one at a time at its
    border) against cv2.warpPolar's remap, on noise, where every 1/32 px fraction and grey level
    comes up, with hubs inside and outside the image."""
    rng = np.random.default_rng(11)
    compared = 0
    for _ in range(200):
        height, width = (int(v) for v in rng.integers(5, 120, 2))
        mask = rng.integers(0, 256, (height, width)).astype(np.uint8)
        hub_u, hub_v = float(rng.uniform(-20, width + 20)), float(rng.uniform(-20, height + 20))
        radius, columns = float(rng.uniform(5, 200)), int(rng.integers(5, 300))
        rays, start, gap = int(rng.choice([17, 90, 360, 361])), int(rng.integers(0, 5)), int(rng.integers(1, 5))
        full = _arm_measurement.sample_polar(mask, hub_u, hub_v, radius, columns, rays, start, gap)
        lazy = _arm_measurement.sample_polar_for_arms(mask, hub_u, hub_v, radius, columns, rays, start, gap, 2.0, 1.0,
                                                      0.05)
        np.testing.assert_array_equal(lazy[2], full[2])  # the reach
        taken = lazy[0] > 0
        np.testing.assert_array_equal(lazy[0][taken], full[0][:, :lazy[0].shape[1]][taken])
        np.testing.assert_array_equal(lazy[1], (lazy[0] >= 128).astype(np.uint8))
        compared += int(taken.sum())
    assert compared > 100_000


def test_on_a_simulator_view_the_vote_and_the_axes_are_numpy_s():
    """paper_sim from its detection pose (the mission's first detection): the whole chain's inputs."""
    [(image, _)] = sim_views.detection_views("tum_sim")
    mask = segmentation.segment(image, CONFIG.segmentation)
    segments = lines.detect_segments(None, mask, CONFIG.edges, CONFIG.lines)
    fast = hub.vote_hubs(segments, mask, CONFIG.grouping.min_cross_deg, CONFIG.grouping.vote_cell_px, 3)
    slow = reference.vote_hubs(segments, mask, CONFIG.grouping.min_cross_deg, CONFIG.grouping.vote_cell_px, 3)
    np.testing.assert_allclose(fast, slow, rtol=0, atol=1e-9)
    arms = _arms_of(mask, np.asarray(fast[0]))
    slow_arms = copy.deepcopy(arms)
    grouping.assign_segments(arms, segments, np.asarray(fast[0]), CONFIG.grouping)
    reference.assign_segments(slow_arms, segments, np.asarray(fast[0]), CONFIG.grouping)
    axes = [(grouping.edge_axis(a, segments), reference.edge_axis(b, segments)) for a, b in zip(arms, slow_arms)]
    assert sum(f is not None for f, _ in axes) >= 2  # the blades' edge axes
    for fast_axis, slow_axis in axes:
        assert (fast_axis is None) == (slow_axis is None)
        if fast_axis is not None:
            np.testing.assert_allclose(np.concatenate(fast_axis), np.concatenate(slow_axis), rtol=0, atol=1e-9)


def test_bad_arrays_are_refused_with_a_reason():
    with pytest.raises(ValueError, match="N x 4"):
        _line_geometry.vote_hubs(np.zeros((3, 3)), np.zeros((10, 10), np.uint8), 20.0, 4.0, 1, 20.0, 4.0)
    with pytest.raises(ValueError, match="cell"):
        _line_geometry.vote_hubs(np.zeros((3, 4)), np.zeros((10, 10), np.uint8), 20.0, 0.0, 1, 20.0, 4.0)
    with pytest.raises(ValueError, match="one point, direction and weight"):
        _line_geometry.intersect_lines(np.zeros((3, 2)), np.zeros((2, 2)), np.ones(3), True, 6.0)
    with pytest.raises(ValueError, match="N x 6"):
        _line_geometry.assign_segments(np.zeros((2, 4)), (0.0, 0.0), np.zeros((2, 5)), 0.1, 0.1, 0.3)
    with pytest.raises(ValueError, match="geometry"):
        _arm_measurement.sample_polar(np.zeros((10, 10), np.uint8), 5.0, 5.0, 8.0, 10, 36, 10, 3)


def _edges_of_a_rotor(seed):
    mask, _, _ = _drawn_rotor(np.random.default_rng(seed))
    return cv2.Canny(cv2.GaussianBlur(mask, (5, 5), 1.0), 40, 120)


@pytest.mark.parametrize("seed", range(8))
def test_the_hough_runs_and_the_fits_are_numpy_s(seed):
    """lines._standard_hough's runs and lines._refine against their numpy code: the runs exactly (the
    same float32 arithmetic), the fits to 1e-4 px (a closed-form eigenvector where numpy used LAPACK)."""
    from wind_turbine_inspection.detection import lines as line_module

    config = load_detector_config("outdoor_hough").lines
    edges = _edges_of_a_rotor(300 + seed)
    found = cv2.HoughLines(edges, config.rho_px, math.radians(config.theta_deg), config.threshold)
    runs = line_module._standard_hough(edges, config)
    expected = reference.standard_hough_runs(edges, found, config)
    assert len(runs) >= 6
    np.testing.assert_array_equal(runs, expected)
    probabilistic = cv2.HoughLinesP(edges, 1.0, math.radians(0.5), 12, minLineLength=10, maxLineGap=3)
    for segments in (runs, probabilistic.reshape(-1, 4).astype(np.float32)):
        fitted = line_module._refine(edges, segments)
        np.testing.assert_allclose(fitted, reference.refine_segments(edges, segments), rtol=0, atol=1e-4)
        assert np.abs(fitted - segments).max() > 0.01  # the fits moved something


def test_a_fit_lands_on_its_edge_and_lone_segments_stay():
    from wind_turbine_inspection.detection import lines as line_module

    edges = np.zeros((100, 200), np.uint8)
    cv2.line(edges, (20, 50), (180, 58), 255, 1)
    fitted = line_module._refine(edges, np.array([[20.0, 51.5, 180.0, 56.5], [5.0, 5.0, 5.0, 5.0]], np.float32))
    slope = (fitted[0, 3] - fitted[0, 1]) / (fitted[0, 2] - fitted[0, 0])
    assert slope == pytest.approx(8.0 / 160.0, abs=0.003)
    np.testing.assert_array_equal(fitted[1], [5.0, 5.0, 5.0, 5.0])  # no length: left as it was
    assert line_module._refine(np.zeros_like(edges), fitted).shape == (2, 4)
    with pytest.raises(ValueError, match="N x 2"):
        _edge_segments.hough_runs(edges, np.zeros((3, 3), np.float32), 60, 3.0, 10.0)
    with pytest.raises(ValueError, match="N x 4"):
        _edge_segments.refine_segments(edges, np.zeros((3, 3), np.float32))


def test_the_hub_blob_radius_is_numpy_s():
    rng = np.random.default_rng(11)
    checked = 0
    for _ in range(8):
        mask, centre, _ = _drawn_rotor(rng)
        cv2.circle(mask, tuple(int(x) for x in centre), int(rng.integers(4, 20)), 255, -1)
        for hub_uv in [centre, centre + rng.uniform(-15, 15, 2), np.array([2.0, 3.0]), np.array([-5.0, 10.0]),
                       np.array([639.4, 359.5]), np.array([np.nan, 1.0])]:
            if not np.isfinite(hub_uv).all():
                assert grouping.hub_blob_radius(mask, hub_uv) == 0.0
                continue
            expected = reference.hub_blob_radius(mask, hub_uv)
            assert grouping.hub_blob_radius(mask, hub_uv) == expected
            checked += expected > 0
    assert checked >= 8
    # blobs wider than the smaller window the transform is made on first, and a blob filling the
    # window (no background in it)
    wide = 0
    for radius in (22, 26, 35, 45, 90):
        mask = np.zeros((240, 320), np.uint8)
        cv2.circle(mask, (150, 110), radius, 255, -1)
        for hub_uv in (np.array([150.0, 110.0]), np.array([160.3, 105.6])):
            expected = reference.hub_blob_radius(mask, hub_uv)
            assert grouping.hub_blob_radius(mask, hub_uv) == expected
            wide += expected > 24
    assert wide >= 6
    # background inside the small window (about 26 px off) but nearer beyond it (25 px below the hub)
    mask = np.full((240, 320), 255, np.uint8)
    mask[110 + 25, :] = 0
    mask[110 + 10, 150 + 24] = 0
    assert grouping.hub_blob_radius(mask, np.array([150.0, 110.0])) == reference.hub_blob_radius(
        mask, np.array([150.0, 110.0])) == pytest.approx(25.0)
