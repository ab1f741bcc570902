"""The rotor made of the hub search's candidates in C++ (wind_turbine_inspection._arm_grouping's
find_rotor, hidden_blade, follow_tip, extend_tip_to_edges, most_joined_blades, close_around and close_hub,
src/detection/rotor_completion.cpp and mask_morphology.cpp) against the Python they replaced
(rotor_completion_reference.py): to the bit, but for the tips moved along their edges, whose reach numpy
took as a matrix product (OpenBLAS's rounding) and the C++ as a plain sum: those within 1e-9 px."""

import copy
import dataclasses
import math

import cv2
import hub_search_reference as search  # test/unit's helper
import numpy as np
import pytest
import rotor_completion_reference as reference  # test/unit's helper
import search_inputs  # test/unit's helper

from wind_turbine_inspection import _arm_grouping
from wind_turbine_inspection.detection import TurbineDetector, grouping, lines
from wind_turbine_inspection.detection import detector as detector_module
from wind_turbine_inspection.detection.config import load_detector_config

SIM = load_detector_config("sim")
_TIP_PX = 1e-9  # how far a tip moved along its edges may lie from numpy's


def _same_arm(found, expected, tip_px=0.0):
    """Every field equal (the tip and the length within tip_px)."""
    assert (found.tip is None) == (expected.tip is None)
    if found.tip is not None:
        assert np.abs(found.tip - expected.tip).max() <= tip_px
    assert abs(found.length - expected.length) <= tip_px
    assert repr(dataclasses.replace(found, tip=None, length=0.0)) == repr(
        dataclasses.replace(expected, tip=None, length=0.0))


@pytest.fixture(scope="module")
def images():
    return search_inputs.views()


@pytest.mark.parametrize("name", list(search_inputs.configs()))
def test_the_rotor_is_python_s(name, images):
    config = search_inputs.configs()[name]
    detector = TurbineDetector(config)
    coarse_selection = detector_module.coarse_selection(config.grouping)
    rotors = hidden = 0
    for image in images:
        mask, segments, guesses, small = search_inputs.inputs(config, image)
        candidates = search.coarse_candidates(config, coarse_selection, mask, small, guesses, segments)
        expected = reference.best_rotor(config, mask, candidates, segments)
        found, _, _ = _arm_grouping.find_rotor(mask, small, guesses, np.asarray(segments, np.float64).reshape(-1, 4),
                                               detector._coarse_pass, detector._fine_pass, detector._hub_search,
                                               detector._rotor, lines.mask_roi(small, 1))
        assert (found is None) == (expected is None)
        if expected is None:
            continue
        rotors += 1
        closed, hub, blades, hidden_fields, residuals = found
        want_mask, want_hub, want_blades, _, want_hidden, want_residuals = expected
        assert np.array_equal(closed, want_mask) and hub == tuple(want_hub)
        assert np.array_equal(residuals, want_residuals)
        assert len(blades) == len(want_blades)
        for fields, want in zip(blades, want_blades):
            _same_arm(grouping.Arm(**fields), want, _TIP_PX)
        assert (hidden_fields is None) == (want_hidden is None)
        if want_hidden is not None:
            hidden += 1
            _same_arm(grouping.Arm(**hidden_fields), want_hidden, _TIP_PX)
    assert rotors >= 5 and hidden >= 1  # rotors made, one with a blade inferred behind the tower


def _arm(kind, angle_deg, length, hub, rng, **fields):
    direction = np.array([math.cos(math.radians(angle_deg)), -math.sin(math.radians(angle_deg))])
    line = hub + np.outer(np.linspace(10.0, length, 20), direction) + rng.normal(0, 1.0, (20, 2))
    return grouping.Arm(index=0, kind=kind, direction=math.radians(angle_deg), length=length,
                        extent=length - float(rng.uniform(0, 20)), tip=line[-1], centre_line=line, **fields)


def test_the_hidden_blade_is_python_s():
    rng = np.random.default_rng(4)
    hub = np.array([300.0, 200.0])
    towers = [SIM.tower, dataclasses.replace(SIM.tower, max_tilt_deg=180.0)]
    found_some = {"behind": 0, "beside": 0, "short": 0}
    for trial in range(4000):
        phase = rng.uniform(0, 360)
        blades = [_arm("blade", phase + k * rng.uniform(100, 140), rng.uniform(60, 200), hub, rng)
                  for k in range(int(rng.choice([1, 2, 2, 2, 3])))]
        arms = list(blades)
        for _ in range(int(rng.integers(0, 5))):
            kind = str(rng.choice(["tower", "clutter", "clutter"]))
            reason = str(rng.choice(["does not taper", "too short", "patchy along its axis",
                                     "too wide for its length"]))
            arms.append(_arm(kind, float(rng.choice([270.0, rng.uniform(0, 360)])), rng.uniform(10, 220), hub, rng,
                             root_width=float(rng.uniform(2, 30)), reason=reason))
        tower = towers[trial % 2]
        expected = reference.hidden_blade(copy.deepcopy(blades), copy.deepcopy(arms), hub, SIM.grouping, tower)
        found = grouping.hidden_blade(blades, arms, hub, SIM.grouping, tower)
        assert (found is None) == (expected is None)
        if expected is not None:
            assert repr(found) == repr(expected)
            found_some["behind" if "behind" in found.reason else "short" if "short" in found.reason else "beside"] += 1
    assert min(found_some.values()) >= 20, found_some  # each way of inferring it was met


def test_the_tips_are_python_s():
    rng = np.random.default_rng(9)
    hub = np.array([320.0, 180.0])
    moved = 0
    for _ in range(300):
        mask = np.zeros((360, 640), np.uint8)
        angle = rng.uniform(0, 360)
        length = rng.uniform(60, 150)
        direction = np.array([math.cos(math.radians(angle)), -math.sin(math.radians(angle))])
        far = hub + (length + rng.uniform(0, 60)) * direction + rng.normal(0, 8, 2)
        cv2.line(mask, tuple(int(x) for x in hub), tuple(int(x) for x in far), 255, int(rng.integers(3, 12)))
        arm = _arm("blade", angle, length, hub, rng, far_width=float(rng.uniform(2, 8)), full_direction=direction,
                   axis_point=hub + 10 * direction, axis_direction=direction,
                   segment_ids=np.arange(int(rng.integers(0, 4))))
        segments = np.array([[*(hub + rng.uniform(0, 1.5 * length) * direction + rng.normal(0, 2, 2)),
                              *(hub + rng.uniform(0, 1.5 * length) * direction + rng.normal(0, 2, 2))]
                             for _ in range(4)], np.float32)
        max_turn = math.radians(float(rng.choice([5.0, 20.0, 180.0])))
        expected = copy.deepcopy(arm)
        reference.trace_tip(mask, expected, hub, max_turn=max_turn)
        grouping.trace_tip(mask, arm, hub, max_turn=max_turn)
        assert np.array_equal(arm.tip, expected.tip) and arm.length == expected.length  # to the bit
        before = arm.tip.copy()
        reference.extend_tip_to_edges(expected, segments, hub)
        grouping.extend_tip_to_edges(arm, segments, hub)
        assert np.abs(arm.tip - expected.tip).max() <= _TIP_PX and abs(arm.length - expected.length) <= _TIP_PX
        moved += not np.array_equal(before, arm.tip)
    assert moved >= 30  # the edges moved tips often enough to have been tested


def test_the_pieces_and_the_closing_are_python_s():
    rng = np.random.default_rng(12)
    for trial in range(300):
        mask = np.zeros((int(rng.integers(20, 200)), int(rng.integers(20, 300))), np.uint8)
        for _ in range(int(rng.integers(0, 8))):
            cv2.circle(mask, (int(rng.integers(0, mask.shape[1])), int(rng.integers(0, mask.shape[0]))),
                       int(rng.integers(1, 12)), 255, -1)
        hub = np.array([rng.uniform(-5, mask.shape[1] + 5), rng.uniform(-5, mask.shape[0] + 5)])
        size = float(rng.choice([rng.uniform(0, 40), rng.uniform(250, 300)]) if trial % 10 == 0 else rng.uniform(0, 40))
        assert np.array_equal(detector_module.close_around(mask, hub, size), reference.close_around(mask, hub, size))
        assert np.array_equal(detector_module.close_hub(mask, hub, size), reference.close_hub(mask, hub, size))
        blades = [_arm("blade", rng.uniform(0, 360), rng.uniform(5, 150), hub, rng)
                  for _ in range(int(rng.integers(0, 4)))]
        assert grouping.most_joined_blades(mask, blades) == reference.most_joined_blades(mask, blades)


def test_bad_arms_are_refused():
    mask = np.zeros((40, 60), np.uint8)
    arm = grouping.Arm(index=0, kind="blade", tip=np.array([30.0, 20.0]), segment_ids=np.array([5]))
    with pytest.raises(ValueError, match="out of range"):
        grouping.extend_tip_to_edges(arm, np.zeros((2, 4)), np.array([10.0, 10.0]))
    with pytest.raises(ValueError, match="centre_line"):
        grouping.most_joined_blades(mask, [grouping.Arm(index=0, centre_line=np.zeros((3, 3)))])
    with pytest.raises(ValueError, match="tip"):
        grouping.trace_tip(mask, grouping.Arm(index=0, tip=np.zeros(4)), np.zeros(2))
