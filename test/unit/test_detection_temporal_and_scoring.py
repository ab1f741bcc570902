"""The temporal filter across video frames, the scoring of detections against labels, the label
transforms, and the outdoor detector on the real photographs (../shared/datasets/real_turbine)."""

import math
from pathlib import Path

import cv2
import numpy as np
import pytest

from wind_turbine_inspection.detection import Detection, TemporalFilter, TurbineDetector, load_detector_config
from wind_turbine_inspection.detection.config import TemporalConfig
from wind_turbine_inspection.detection.detection import make_detection
from wind_turbine_inspection.evaluation.detection_scoring import (
    ImageTransform,
    Label,
    load_labels,
    match_angles,
    score_detection,
    summarise,
)

DATASET = Path(__file__).resolve().parents[3] / "shared" / "datasets" / "real_turbine"


def found(hub, angles_deg, confidence=0.9):
    return make_detection(hub, [math.radians(a) for a in angles_deg], [100.0] * len(angles_deg), confidence, "test")


def test_the_filter_smooths_jitter_and_follows_a_steady_change():
    f = TemporalFilter(TemporalConfig(enabled=True, hub_time_constant_s=0.2, angle_time_constant_s=0.2))
    rng = np.random.default_rng(0)
    raw, smooth = [], []
    for k in range(60):
        hub = (300.0 + rng.normal(0, 1.0), 200.0 + rng.normal(0, 1.0))
        out = f.update(found(hub, [90.0, 210.0, 330.0]), k / 30.0)
        raw.append(hub[0])
        smooth.append(out.hub_uv[0])
    assert np.std(smooth[20:]) < 0.5 * np.std(raw[20:])
    # a steady drift of 1 px per frame is followed with a lag of about tau
    for k in range(60, 120):
        out = f.update(found((300.0 + (k - 60), 200.0), [90.0, 210.0, 330.0]), k / 30.0)
    assert abs(out.hub_uv[0] - (300.0 + 59)) < 10.0


def test_a_jump_restarts_the_filter_and_angles_wrap():
    f = TemporalFilter(TemporalConfig(max_hub_jump_px=20.0))
    f.update(found((300.0, 200.0), [1.0, 121.0, 241.0]), 0.0)
    out = f.update(found((300.0, 200.0), [3.0, 123.0, 243.0]), 0.033)
    assert 1.0 < out.blade_angles_deg[0] < 3.0
    out = f.update(found((400.0, 200.0), [3.0, 123.0, 243.0]), 0.066)
    assert out.hub_uv == (400.0, 200.0)  # the new scene, not a blend


def test_missed_frames_are_held_then_dropped_and_stamps_backwards_reset():
    f = TemporalFilter(TemporalConfig(hold_s=0.5))
    f.update(found((300.0, 200.0), [90.0, 210.0, 330.0], confidence=0.8), 10.0)
    held = f.update(Detection.not_found("test"), 10.25)
    assert held.found and held.hub_uv == (300.0, 200.0) and held.confidence == pytest.approx(0.4)
    assert not f.update(Detection.not_found("test"), 10.6).found
    f.update(found((300.0, 200.0), [90.0, 210.0, 330.0]), 11.0)
    assert f.update(found((310.0, 200.0), [90.0, 210.0, 330.0]), 5.0).hub_uv == (310.0, 200.0)
    with pytest.raises(ValueError):
        f.update(Detection.not_found("test"), math.nan)


def test_angles_are_matched_one_to_one():
    assert match_angles([90.0, 210.0, 330.0], [92.0, 328.0]) == [(0, 2.0), (2, 2.0)]
    assert match_angles([359.0], [1.0]) == [(0, 2.0)]
    label = Label("x", (10.0, 20.0), (90.0, 210.0, 330.0))
    score = score_detection(label, True, (13.0, 24.0), [91.0, 209.0, 100.0])
    assert score.hub_error_px == pytest.approx(5.0)
    assert score.blades_detected == 2  # 100 deg is not a blade of this label
    summary = summarise([score, score_detection(label, False, None, []), score_detection(Label("n", None), True,
                                                                                          (1, 1), [10.0])])
    assert summary["detection_rate"] == 0.5 and summary["false_positive_rate"] == 1.0
    assert summary["all_blades_rate"] == 0.0


@pytest.mark.parametrize("transform", [ImageTransform("r", rotation_deg=30.0), ImageTransform("m", mirror=True),
                                       ImageTransform("s", scale=0.8, shift_px=(10.0, -20.0)),
                                       ImageTransform("all", rotation_deg=-40.0, scale=1.1, mirror=True)])
def test_transforms_carry_the_label(transform):
    """A marked point and a marked direction move exactly as the label says."""
    image = np.zeros((200, 300, 3), np.uint8)
    hub, angle = (120.0, 90.0), 30.0
    tip = (hub[0] + 60.0 * math.cos(math.radians(angle)), hub[1] - 60.0 * math.sin(math.radians(angle)))
    cv2.circle(image, (120, 90), 2, (255, 0, 0), -1)
    cv2.circle(image, (int(round(tip[0])), int(round(tip[1]))), 2, (0, 255, 0), -1)
    moved, label = transform.apply(image, Label("x", hub, (angle,)))

    def centre(channel):
        v, u = np.nonzero(moved[:, :, channel] > 100)
        return np.array([u.mean(), v.mean()])

    new_hub, new_tip = centre(0), centre(1)
    assert np.hypot(*(new_hub - label.hub_uv)) < 1.0
    d = new_tip - new_hub
    assert abs((math.degrees(math.atan2(-d[1], d[0])) - label.angles_deg[0] + 180.0) % 360.0 - 180.0) < 2.0


def test_outdoor_detector_on_the_real_photographs():
    """A regression guard well inside the figures of bench/detect_real.py (docs/benchmarks.md)."""
    if not (DATASET / "labels.csv").is_file():
        pytest.fail(f"the real photographs are missing: {DATASET} (the checkout must sit beside ../shared)")
    detector = TurbineDetector(load_detector_config("outdoor"))
    scores = []
    for label in load_labels(DATASET / "labels.csv")[::2]:
        image = cv2.cvtColor(cv2.imread(str(DATASET / "images" / label.image)), cv2.COLOR_BGR2RGB)
        detection = detector.detect(image)
        scores.append(score_detection(label, detection.found, detection.hub_uv, detection.blade_angles_deg))
    summary = summarise(scores)
    assert summary["detection_rate"] >= 0.9
    assert summary["hub_median_px"] <= 6.0
    assert summary["angle_median_deg"] <= 3.0
    assert summary["all_blades_rate"] >= 0.9  # 1.0 on this half (0.89 before end-on blades were kept)
