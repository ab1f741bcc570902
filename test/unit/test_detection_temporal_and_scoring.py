"""The temporal filter across video frames, the scoring of detections against labels, the label
transforms, and the outdoor detector on the real photographs (../shared/datasets/real_turbine)."""

import dataclasses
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
    standard_transforms,
    stress_transforms,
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
                                       ImageTransform("all", rotation_deg=-40.0, scale=1.1, mirror=True),
                                       ImageTransform("small", resize=0.5), ImageTransform("big", rotation_deg=20.0,
                                                                                           resize=1.5)])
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


def test_photometric_transforms_change_the_pixels_not_the_label():
    """Each photometric change does what it says, keeps the label and the size, and repeats itself."""
    rng = np.random.default_rng(3)
    image = cv2.GaussianBlur(rng.integers(40, 216, (60, 80, 3), dtype=np.uint8), (0, 0), 1.0)
    label = Label("x", (30.0, 20.0), (90.0, 210.0, 330.0))
    assert np.array_equal(ImageTransform("none").apply(image, label)[0], image)
    cases = {
        "gamma": (ImageTransform("g", gamma=1.6), lambda out: out.mean() < image.mean() - 10),
        "warm": (ImageTransform("w", channel_gains=(1.1, 1.0, 0.8)),
                 lambda out: out[..., 0].mean() > image[..., 0].mean() and out[..., 2].mean() < image[..., 2].mean()),
        "haze": (ImageTransform("h", haze=0.5), lambda out: out.min() >= 0.5 * 255 - 1 and out.std() < image.std()),
        "saturation": (ImageTransform("s", saturation=0.5),
                       lambda out: np.abs(out.astype(int) - out.mean(axis=2, keepdims=True)).mean()
                       < 0.6 * np.abs(image.astype(int) - image.mean(axis=2, keepdims=True)).mean()),
        "blur": (ImageTransform("b", blur_sigma=2.0), lambda out: np.abs(np.diff(out.astype(int), axis=1)).mean()
                 < 0.5 * np.abs(np.diff(image.astype(int), axis=1)).mean()),
        "noise": (ImageTransform("n", noise_sigma=8.0, seed=2),
                  lambda out: 6.0 < (out.astype(float) - image).std() < 10.0),
        "jpeg": (ImageTransform("j", jpeg_quality=20), lambda out: 0 < np.abs(out.astype(int) - image).mean() < 40),
    }
    for name, (transform, changed) in cases.items():
        out, moved = transform.apply(image, label)
        assert out.shape == image.shape and out.dtype == np.uint8, name
        assert moved == label, name
        assert changed(out), name
        assert np.array_equal(transform.apply(image, label)[0], out), name  # seeded: the same image again


def test_foliage_replaces_the_low_sky_only():
    """The tree line: below it the sky becomes leaves (green, yellower than any sky); a white tower in
    front of it, and the sky above the line, stay as they were."""
    image = np.empty((200, 240, 3), np.uint8)
    image[:] = (90, 140, 220)  # sky
    image[60:, 100:140] = (225, 228, 230)  # a white tower
    label = Label("x", (120.0, 60.0), (90.0, 210.0, 330.0))
    out, moved = ImageTransform("f", foliage=0.3, seed=1).apply(image, label)
    assert moved == label and out.shape == image.shape
    assert np.array_equal(out[:100], image[:100])  # well above the line (at 140 +- 24 px)
    assert np.array_equal(out[:, 100:140], image[:, 100:140])  # the tower
    low_sky = out[175:, :90].reshape(-1, 3).astype(int)
    assert (low_sky[:, 1] > low_sky[:, 2]).mean() > 0.95  # green over blue: leaves
    assert np.array_equal(ImageTransform("f", foliage=0.3, seed=1).apply(image, label)[0], out)
    with pytest.raises(ValueError, match="foliage"):
        ImageTransform("f", foliage=1.5)


def test_clouds_cover_the_sky_only_and_differ_per_image():
    """Clouds: whiter than the sky over about the share asked, never over the tower; the same image
    gets the same clouds, another image other clouds."""
    image = np.empty((200, 240, 3), np.uint8)
    image[:] = (90, 140, 220)
    image[60:, 100:140] = (225, 228, 230)
    label = Label("x", (120.0, 60.0), (90.0, 210.0, 330.0))
    transform = ImageTransform("c", clouds=0.3, seed=1)
    out, moved = transform.apply(image, label)
    assert moved == label and out.shape == image.shape
    assert np.array_equal(out[60:, 100:140], image[60:, 100:140])  # the tower
    whitened = (out[..., 0].astype(int) - image[..., 0]) > 40  # red up: white blended in
    assert 0.1 < whitened.mean() < 0.4
    assert np.array_equal(transform.apply(image, label)[0], out)
    other = image.copy()
    other[0, 0] = (91, 140, 220)
    assert not np.array_equal(transform.apply(other, label)[0][1:], out[1:])


def test_the_stress_transforms_are_new_ones():
    """bench/detect_real.py --transforms stress: none of them is one the detector was tuned on."""
    standard = {dataclasses.replace(t, name="") for t in standard_transforms()}
    stress = stress_transforms()
    assert len(stress) >= 15 and len({t.name for t in stress}) == len(stress)
    assert not any(dataclasses.replace(t, name="") in standard for t in stress)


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


def _photos(step):
    if not (DATASET / "labels.csv").is_file():
        pytest.fail(f"the real photographs are missing: {DATASET} (the checkout must sit beside ../shared)")
    for label in load_labels(DATASET / "labels.csv")[::step]:
        yield label, cv2.cvtColor(cv2.imread(str(DATASET / "images" / label.image)), cv2.COLOR_BGR2RGB)


def _found_and_sky_refused(config, fixed_config, change, sky_changes):
    """How many of every 6th photo under `change` the detector finds near the label, how many the one
    with `fixed_config` finds at all, and how many photos; asserts that sky cut from each photo (above
    the rotor) under each of `sky_changes` (ImageTransform keyword arguments) gives nothing."""
    detector, fixed_detector = TurbineDetector(config), TurbineDetector(fixed_config)
    found, found_fixed, photos = 0, 0, 0
    for label, image in _photos(6):
        photos += 1
        image, moved = change.apply(image, label)
        detection = detector.detect(image)
        score = score_detection(moved, detection.found, detection.hub_uv, detection.blade_angles_deg)
        found += score.detected and score.hub_error_px < 10.0
        found_fixed += fixed_detector.detect(image).found
    for k, (label, image) in enumerate(_photos(6)):
        sky = image[:150]  # above the rotor in every photo
        for changes in sky_changes:
            changed = ImageTransform("sky", seed=k, **changes).apply(sky, label)[0]
            assert not detector.detect(changed).found, (label.image, changes)
    return found, found_fixed, photos


def test_dark_exposures_are_detected_and_dark_sky_is_not():
    """At 0.3 of the exposure the b* gap of sky and turbine is about 6 levels, under the fixed 10 that
    says an image holds something: the separation asked for falls with the lightness. Plain sky cut from
    the same photos, dark and noisy, still gives nothing."""
    config = load_detector_config("outdoor")
    assert config.segmentation.otsu_separation_lightness > 0
    fixed = dataclasses.replace(config, segmentation=dataclasses.replace(
        config.segmentation, otsu_separation_lightness=0.0, otsu_separation_chroma=0.0))  # (chroma shrinks too)
    found, found_fixed, photos = _found_and_sky_refused(
        config, fixed, ImageTransform("dark", gain=0.3),
        [{"gain": 1.0}, {"gain": 0.3}, {"gain": 0.3, "noise_sigma": 6.0}, {"gain": 0.2, "noise_sigma": 6.0}])
    assert found >= photos - 1 and found_fixed == 0


def test_pale_photos_are_detected_and_pale_sky_is_not():
    """At half the saturation the b* gap of sky and turbine is about 9 levels at full lightness, under
    the fixed 10: the separation asked for falls as b*'s median nears neutral. Plain sky cut from the
    same photos, pale, grey or pale and dark with noise, still gives nothing."""
    config = load_detector_config("outdoor")
    assert config.segmentation.otsu_separation_chroma > 0
    fixed = dataclasses.replace(config, segmentation=dataclasses.replace(config.segmentation,
                                                                         otsu_separation_chroma=0.0))
    found, found_fixed, photos = _found_and_sky_refused(
        config, fixed, ImageTransform("pale", saturation=0.5),
        [{"saturation": 0.5}, {"saturation": 0.3, "noise_sigma": 3.0}, {"saturation": 0.0, "noise_sigma": 3.0},
         {"saturation": 0.5, "gain": 0.3, "noise_sigma": 6.0}])
    assert found >= photos - 1 and found_fixed == 0


def test_a_far_rotor_is_looked_at_again_enlarged():
    """Photos shrunk to 0.35 in a black border (a far rotor, its blades a few pixels wide): the second
    look at the mask's box, enlarged, finds them where the first does not; the results are in the
    input's pixels (the hub, the mask's size and place)."""
    config = load_detector_config("outdoor")
    assert config.small_rotor_px > 0
    detector = TurbineDetector(config)
    once = TurbineDetector(dataclasses.replace(config, small_rotor_px=0))
    far = ImageTransform("far", scale=0.35, border="black")
    errors, found_once = [], 0
    for label, image in _photos(6):
        image, moved = far.apply(image, label)
        detection = detector.detect(image)
        assert detection.mask.shape == image.shape[:2]
        score = score_detection(moved, detection.found, detection.hub_uv, detection.blade_angles_deg)
        errors.append(score.hub_error_px if score.detected else math.inf)
        if detection.found:
            u, v = (int(round(x)) for x in detection.hub_uv)
            assert detection.mask[v - 3:v + 4, u - 3:u + 4].any()  # the mask pasted back where the hub is
        found_once += once.detect(image).found
    assert max(errors) < 5.0, errors
    assert found_once < len(errors)  # what the second look is for


def test_photos_of_other_sizes_are_worked_at_the_tuned_width():
    """Half-size and 1.5 x photos are enlarged or shrunk to the outdoor configuration's 640 px (its pixel
    sizes are those of that width); hubs and masks come back in the input's pixels."""
    detector = TurbineDetector(load_detector_config("outdoor"))
    for factor in (0.5, 1.5):
        transform = ImageTransform("resized", resize=factor)
        errors = []
        for label, image in _photos(6):
            image, moved = transform.apply(image, label)
            detection = detector.detect(image)
            assert detection.mask.shape == image.shape[:2]
            score = score_detection(moved, detection.found, detection.hub_uv, detection.blade_angles_deg)
            errors.append(score.hub_error_px if score.detected else math.inf)
        # every one found (at half size, worked as it is, one of these nine was not)
        assert np.isfinite(errors).all() and np.median(errors) <= 6.0 * factor, (factor, errors)


def test_a_black_or_grey_border_is_not_turbine():
    """Rotated with cv2.warpAffine's black border (as most tools fill it) or a letterbox's grey: both
    are as neutral in b* as the turbine, and drew long straight edges and pulled Otsu's threshold until
    the fill was left out of the mask and of the histograms."""
    config = load_detector_config("outdoor")
    assert config.segmentation.fill_tolerance >= 0
    unfilled = dataclasses.replace(config, segmentation=dataclasses.replace(config.segmentation, fill_tolerance=-1))
    detector, unfilled_detector = TurbineDetector(config), TurbineDetector(unfilled)
    rotated = ImageTransform("rotated", rotation_deg=30.0, border="black")
    errors, blades, blades_unfilled = [], 0, 0
    for k, (label, image) in enumerate(_photos(6)):
        image, moved = rotated.apply(image, label)
        assert (image[0, 0] == 0).all()  # the corner is the fill
        if k % 2:  # every second one with a letterbox's grey (114, as YOLO pads) in place of the black
            image = _grey_fill(image, rotated, label)
        detection = detector.detect(image)
        score = score_detection(moved, detection.found, detection.hub_uv, detection.blade_angles_deg)
        errors.append(score.hub_error_px if score.detected else math.inf)
        blades += score.detected and score.blades_detected >= 3
        other = unfilled_detector.detect(image)
        other_score = score_detection(moved, other.found, other.hub_uv, other.blade_angles_deg)
        blades_unfilled += other_score.blades_detected >= 3
    assert np.isfinite(errors).all() and np.median(errors) <= 6.0, errors
    assert blades >= len(errors) - 1 and blades_unfilled < blades


def _grey_fill(image, transform, label):
    """The transformed photo with its black fill painted grey (114, as YOLO's letterbox pads)."""
    covered = transform.apply(np.full_like(image, 255), label)[0] > 0
    return np.where(covered, image, np.uint8(114)).astype(np.uint8)
