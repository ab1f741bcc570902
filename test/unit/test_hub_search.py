"""The hub search in C++ (wind_turbine_inspection._arm_grouping's coarse_candidates, refine_hub and
mask_near, src/detection/hub_search.cpp) against the Python it replaced (hub_search_reference.py, over
grouping.py's single steps), to the bit, on simulator views and drawn rotors under several
configurations; and bad input refused."""

import dataclasses

import hub_search_reference as reference  # test/unit's helper
import numpy as np
import pytest
import search_inputs  # test/unit's helper

from wind_turbine_inspection import _arm_grouping
from wind_turbine_inspection.detection import TurbineDetector, lines
from wind_turbine_inspection.detection import detector as detector_module
from wind_turbine_inspection.detection.config import load_detector_config

SIM = load_detector_config("sim")


@pytest.fixture(scope="module")
def images():
    return search_inputs.views()


@pytest.mark.parametrize("name", list(search_inputs.configs()))
def test_the_search_is_python_s_to_the_bit(name, images):
    config = search_inputs.configs()[name]
    detector = TurbineDetector(config)
    coarse_selection = detector_module.coarse_selection(config.grouping)
    refined_count = 0
    for image in images:
        mask, segments, guesses, small = search_inputs.inputs(config, image)
        segments64 = np.asarray(segments, np.float64).reshape(-1, 4)
        expected = reference.coarse_candidates(config, coarse_selection, mask, small, guesses, segments)
        found, traced = _arm_grouping.coarse_candidates(mask, small, guesses, segments64, detector._coarse_pass,
                                                        detector._hub_search, lines.mask_roi(small, 1))
        assert traced is None
        assert [(s, tuple(h), r, w) for s, h, r, w in found] == [(s, tuple(h), r, w) for s, h, r, w in expected]
        for _, hub, reach, root in expected:
            closed = detector_module.close_hub(mask, hub, config.hub.close_factor * root)
            want = reference.refine(config, closed, hub, 1.3 * reach + 20.0, segments)
            got, _ = _arm_grouping.refine_hub(closed, float(hub[0]), float(hub[1]), 1.3 * reach + 20.0,
                                              lines.mask_roi(closed, 1), segments64, detector._fine_pass,
                                              detector._hub_search)
            assert (got is None) == (want is None)
            if want is None:
                continue
            refined_count += 1
            hub_uv, arms, blades, in_arms, indices, residuals = got
            assert hub_uv == tuple(want[0])
            assert np.array_equal(residuals, want[3])
            # the arms and blades as Arm objects, compared by their repr (every field, to the bit)
            arms = [detector_module.Arm(**f) for f in arms]
            blades = [arms[k] for k in indices] if in_arms else [detector_module.Arm(**f) for f in blades]
            assert repr(arms) == repr(want[1])
            assert repr(blades) == repr(want[2])
    assert refined_count >= 8  # most views gave a rotor to refine


def test_the_detector_traces_every_pass(images):
    detector = TurbineDetector(SIM)
    detector.trace = []
    detection = detector.detect(images[0])
    assert detection.found
    stages = [stage for stage, _, _ in detector.trace]
    assert stages[0] == "coarse" and "fine" in stages and stages.index("fine") > stages.index("coarse")
    assert all(isinstance(arms, list) and all(isinstance(a, detector_module.Arm) for a in arms)
               for _, _, arms in detector.trace)


def test_mask_near_is_python_s():
    rng = np.random.default_rng(2)
    for _ in range(3000):
        mask = np.zeros((int(rng.integers(1, 30)), int(rng.integers(1, 30))), np.uint8)
        for _ in range(int(rng.integers(0, 3))):
            mask[int(rng.integers(0, mask.shape[0])), int(rng.integers(0, mask.shape[1]))] = 255
        point = rng.uniform(-10, 40, 2)
        if rng.random() < 0.05:
            point[int(rng.integers(0, 2))] = rng.choice([np.nan, np.inf, -np.inf])
        radius = int(rng.integers(0, 7))
        assert detector_module.mask_near(mask, point, radius) == reference.mask_near(mask, point, radius)


def test_bad_input_is_refused():
    detector = TurbineDetector(SIM)
    mask = np.zeros((40, 60), np.uint8)
    with pytest.raises(ValueError, match="H x W"):
        _arm_grouping.coarse_candidates(np.zeros((4, 4, 3), np.uint8), mask, [(1.0, 1.0)], np.zeros((0, 4)),
                                        detector._coarse_pass, detector._hub_search, None)
    with pytest.raises(ValueError, match="N x 4"):
        _arm_grouping.refine_hub(mask, 10.0, 10.0, 50.0, None, np.zeros((2, 3)), detector._fine_pass,
                                 detector._hub_search)
    with pytest.raises(ValueError, match="finite"):
        _arm_grouping.refine_hub(mask, float("nan"), 10.0, 50.0, None, np.zeros((0, 4)), detector._fine_pass,
                                 detector._hub_search)
    with pytest.raises(ValueError, match="scale"):
        TurbineDetector(dataclasses.replace(SIM, grouping=dataclasses.replace(SIM.grouping, coarse_scale=0.0)))
