"""The grouping's decisions in C++ (wind_turbine_inspection._arm_grouping): the polar view's geometry,
blade / tower / clutter, the blades' selection and the rotor-shape test, against the Python they
replaced (grouping_reference.py) on random arms; one grouping pass against its steps taken singly;
and bad input refused."""

import dataclasses
import math

import cv2
import grouping_reference as reference  # test/unit's helper
import numpy as np
import pytest
import search_inputs  # test/unit's helper

from wind_turbine_inspection import _arm_grouping
from wind_turbine_inspection.detection import grouping, lines
from wind_turbine_inspection.detection.config import load_detector_config
from wind_turbine_inspection.detection.rotor_shape import foreshortening

SIM = load_detector_config("sim")
OUTDOOR = load_detector_config("outdoor")


def test_the_polar_geometry_is_python_s_to_the_bit():
    rng = np.random.default_rng(5)
    for _ in range(3000):
        height, width = int(rng.integers(8, 900)), int(rng.integers(8, 1300))
        hub = (float(rng.uniform(-50, width + 50)), float(rng.uniform(-50, height + 50)))
        disk = float(rng.choice([0.0, rng.uniform(0, 60)]))
        scale = float(rng.choice([1.0, 0.5, rng.uniform(0.2, 1.0)]))
        config = dataclasses.replace(SIM.grouping, ray_step_px=float(rng.choice([1.0, rng.uniform(0.3, 2.5)])),
                                     ray_gap_px=float(rng.uniform(0.5, 8.0)))
        max_radius = None if rng.random() < 0.4 else float(rng.uniform(0, 700))
        bounds = None
        if rng.random() < 0.7:
            x0, y0 = int(rng.integers(0, width)), int(rng.integers(0, height))
            bounds = (x0, y0, int(rng.integers(x0, width + 1)), int(rng.integers(y0, height + 1)))
        expected = reference.polar_geometry((height, width), hub, disk, config, scale, max_radius, bounds)
        found = _arm_grouping.polar_geometry(height, width, *hub, disk, config.rays, config.ray_step_px,
                                             config.ray_gap_px, scale, max_radius, bounds)
        assert found == expected, (height, width, hub, disk, scale, max_radius, bounds)


def _random_arm(rng, hub):
    direction = float(rng.uniform(0, 2 * math.pi))
    extent = float(rng.uniform(0, 300))
    length = extent + float(rng.uniform(-5, 40))
    tip = None if rng.random() < 0.15 else hub + length * np.array([math.cos(direction), -math.sin(direction)]) \
        + rng.normal(0, 3, 2)
    return grouping.Arm(
        index=0, kind=str(rng.choice(["clutter", "blade", "tower"])),
        reason="" if rng.random() < 0.9 else "too small", direction=direction, length=length, extent=extent,
        tip=tip, taper=float(rng.uniform(-1.2, 0.4)), hub_offset=float(rng.exponential(8.0)),
        root_width=float(rng.choice([0.0, rng.uniform(1, 60)])), far_width=float(rng.uniform(0, 40)),
        fill=float(rng.uniform(0.3, 1.0)), reaches_border=bool(rng.random() < 0.3),
        outer_taper=float(rng.uniform(0.3, 1.3)), edge_length=float(rng.choice([0.0, rng.uniform(0, 400)])))


def _random_arms(rng, hub):
    arms = [_random_arm(rng, hub) for _ in range(int(rng.integers(0, 9)))]
    if arms and rng.random() < 0.3:  # an arm opposite another, as wide: the band test's case
        opposite = (arms[0].direction + math.pi + rng.normal(0, 0.05)) % (2 * math.pi)
        twin = dataclasses.replace(arms[0], direction=opposite,
                                   root_width=arms[0].root_width * float(rng.uniform(0.6, 1.6)))
        arms.append(twin)
    return arms


@pytest.mark.parametrize("config", [SIM, OUTDOOR], ids=["sim", "outdoor"])
def test_the_classification_is_python_s(config):
    rng = np.random.default_rng(11)
    hub = np.array([320.0, 180.0])
    towers = [config.tower, dataclasses.replace(config.tower, max_tilt_deg=180.0),
              dataclasses.replace(config.tower, reject=False)]
    kinds = set()
    for trial in range(3000):
        arms = _random_arms(rng, hub)
        tower = towers[trial % 3]
        slack, scale = (0.0, 1.0) if trial % 2 else (14.0, 0.5)
        expected = [dataclasses.replace(a) for a in arms]
        reference.classify_arms(expected, config.grouping, tower, slack, scale)
        grouping.classify_arms(arms, config.grouping, tower, slack, scale)
        assert [(a.kind, a.reason) for a in arms] == [(a.kind, a.reason) for a in expected]
        kinds.update(a.reason.split(" (")[0] for a in arms)
    assert len(kinds) >= 10, kinds  # every test of the classification was met


@pytest.mark.parametrize("selection", [{}, {"min_foreshortening": 0.25}, {"rotor_shape": False}, {"n_blades": 2}])
def test_the_selection_is_python_s(selection):
    config = dataclasses.replace(SIM.grouping, **selection)
    rng = np.random.default_rng(3)
    hub = np.array([320.0, 180.0])
    fallbacks = 0
    for _ in range(3000):
        arms = _random_arms(rng, hub)
        for arm in arms:
            arm.kind = "blade" if rng.random() < 0.8 else "clutter"
        expected = [arms.index(a) for a in reference.select_blades(arms, hub, config)]
        found = [arms.index(a) for a in grouping.select_blades(arms, hub, config)]
        assert found == expected
        greedy = [arms.index(a) for a in reference.select_blades(
            arms, hub, dataclasses.replace(config, rotor_shape=False))]
        fallbacks += found != greedy
    if config.rotor_shape and config.n_blades == 3:
        assert fallbacks > 100  # the rotor test changed the choice often enough to have been tested


def test_the_hypot_is_python_s_to_the_bit():
    """python_hypot.h: CPython's math.hypot, not the C library's (which differs in the last bit for
    about 4 in 1000 pairs): pixel distances, tiny, huge, subnormal, infinite and NaN ones."""
    rng = np.random.default_rng(8)
    values = np.concatenate([rng.uniform(-1000, 1000, 40000),
                             rng.uniform(-1, 1, 10000) * 10.0 ** rng.uniform(-300, 300, 10000),
                             rng.uniform(-1, 1, 2000) * 1e-310, [0.0, -0.0, np.inf, -np.inf, np.nan, 5e-324, 1.7e308]])
    pairs = [(float(x), float(y)) for x, y in zip(values, rng.permutation(values))]
    pairs += [(x, x * (1.0 + 1e-9)) for x in values[:2000]]
    libm_differs = 0
    for x, y in pairs:
        expected = math.hypot(x, y)
        found = _arm_grouping.hypot(x, y)
        assert found == expected or (math.isnan(found) and math.isnan(expected)), (x, y)
        libm_differs += float(np.hypot(x, y)) != expected and not math.isnan(expected)
    assert libm_differs > 20  # the C library's would not have passed


def test_the_foreshortening_is_python_s_to_the_bit():
    """The C++ uses CPython's own hypot (python_hypot.h), not the C library's, which rounds otherwise
    now and then: with std::hypot 228 of 200000 random sets differed in their last bits."""
    rng = np.random.default_rng(7)
    for _ in range(20000):
        angles = list(rng.uniform(-10, 10, int(rng.choice([2, 3]))))
        assert foreshortening(angles) == reference.foreshortening(angles), angles


@pytest.mark.parametrize("seed", range(6))
def test_one_pass_is_its_steps(seed):
    """group_arms gives what polar_view, measure_arms, assign_segments, classify_arms and select_blades
    give one after the other, at full resolution with segments and on the coarse pass's shrunk mask."""
    config = SIM
    mask, centre = search_inputs.drawn_mask(seed, clutter=False)
    segments = lines.detect_segments(None, mask, config.edges, config.lines)
    assert len(segments) >= 6
    small = cv2.resize(mask, (320, 180), interpolation=cv2.INTER_AREA)
    passes = [(mask, centre + 3.0, 1.0, 0.0, segments, 250.0),
              (small, (centre + 0.5) * 0.5 - 0.5, 0.5, 14.0, None, None)]
    blade_counts = []
    for image, hub, scale, slack, found_segments, max_radius in passes:
        bounds = lines.mask_roi(image, 1)
        view = grouping.polar_view(image, hub, 8.0, config.grouping, scale=scale, max_radius=max_radius, bounds=bounds)
        arms = grouping.measure_arms(view, config.grouping, config.hub, config.angles, scale=scale)
        if found_segments is not None:
            grouping.assign_segments(arms, found_segments, hub, config.grouping)
        grouping.classify_arms(arms, config.grouping, config.tower, slack, scale=scale)
        blades = grouping.select_blades(arms, hub, config.grouping)
        parameters = grouping.pass_parameters(config.grouping, config.hub, config.angles, config.tower, scale=scale,
                                              slack_px=slack)
        together, chosen = grouping.group_arms(image, hub, 8.0, parameters, max_radius=max_radius, bounds=bounds,
                                               segments=found_segments)
        assert repr(together) == repr(arms)
        assert [together.index(b) for b in chosen] == [arms.index(b) for b in blades]
        blade_counts.append(len(chosen))
        if found_segments is not None:
            assert all(len(b.segment_ids) and b.edge_length > 0 for b in chosen)  # the edges were assigned
    assert min(blade_counts) >= 2  # blades chosen in both passes (a drawn blade can merge with the tower)


def test_bad_input_is_refused():
    parameters = grouping.pass_parameters(SIM.grouping, SIM.hub, SIM.angles, SIM.tower)
    mask = np.zeros((40, 60), np.uint8)
    with pytest.raises(ValueError, match="finite"):
        _arm_grouping.group_arms(mask, float("nan"), 10.0, 4.0, parameters)
    with pytest.raises(ValueError, match="finite"):
        _arm_grouping.polar_geometry(40, 60, 10.0, 10.0, float("inf"), 360, 1.0, 3.0, 1.0)
    with pytest.raises(ValueError, match="H x W"):
        _arm_grouping.group_arms(np.zeros((4, 4, 3), np.uint8), 1.0, 1.0, 4.0, parameters)
    with pytest.raises(ValueError, match="N x 4"):
        _arm_grouping.group_arms(mask, 10.0, 10.0, 4.0, parameters, segments=np.zeros((3, 3)))
    with pytest.raises(ValueError, match="rays"):
        grouping.pass_parameters(dataclasses.replace(SIM.grouping, rays=2), SIM.hub, SIM.angles, SIM.tower)
    with pytest.raises(ValueError, match="n_blades"):
        grouping.select_parameters(dataclasses.replace(SIM.grouping, n_blades=0))
    with pytest.raises(ValueError, match="arm kind"):
        grouping.classify_arms([grouping.Arm(index=0, kind="wing")], SIM.grouping, SIM.tower)
    with pytest.raises(ValueError, match="tip"):
        grouping.select_blades([grouping.Arm(index=0, kind="blade", tip=np.zeros(3))], np.zeros(2), SIM.grouping)
    # an empty mask or one without arms: no arms, nothing raised
    arms, blades = grouping.group_arms(mask, np.array([30.0, 20.0]), 4.0, parameters)
    assert arms == [] and blades == []
