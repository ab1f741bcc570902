"""The noise estimate and the segmentation's tolerance of noise (detection/noise.py)."""

import dataclasses
import math

import numpy as np
import pytest
import sim_views  # test/unit's helper

from wind_turbine_inspection import _segmentation_filters as filters
from wind_turbine_inspection.detection import (
    TurbineDetector,
    detector_config_from_mapping,
    load_detector_config,
    noise,
    segmentation,
)
from wind_turbine_inspection.schema import ConfigError


def _noisy(image, sigma, seed=0):
    noisy = image.astype(np.float32) + np.random.default_rng(seed).normal(0.0, sigma, image.shape).astype(np.float32)
    return np.clip(noisy, 0, 255).astype(np.uint8)


def _scene(height=360, width=640):
    """A smooth sky gradient with a textured ground (random grey blocks) over its lower 60 %."""
    y, x = np.mgrid[0:height, 0:width].astype(np.float32)
    image = np.stack([90 + 0.1 * x, 130 + 0.05 * y, 200 - 0.05 * x], axis=-1)
    ground = np.random.default_rng(9).integers(60, 200, (height // 4, width // 4)).astype(np.float32)
    image[int(0.4 * height):] = np.kron(ground, np.ones((4, 4), np.float32))[int(0.4 * height):, :, None]
    return np.clip(image, 0, 255).astype(np.uint8)


def _reference_grey_sigma(rgb, step, block, quantile):
    """The C++ estimate's arithmetic in numpy: the fixed-point grey level of every step-th sample, the
    absolute difference of two Laplacians, its block means, the quantile's mean scaled (Immerkaer)."""
    sampled = rgb[::step, ::step].astype(np.int64)
    grey = (sampled[..., 0] * 4899 + sampled[..., 1] * 9617 + sampled[..., 2] * 1868 + (1 << 13)) >> 14
    rows, cols = (grey.shape[0] - 2) // block, (grey.shape[1] - 2) // block
    if rows < 1 or cols < 1:
        return 0.0
    second = grey[:, :-2] - 2 * grey[:, 1:-1] + grey[:, 2:]  # along the rows, at samples 1 .. width - 2
    response = np.abs(second[:-2] - 2 * second[1:-1] + second[2:])[: rows * block, : cols * block]
    means = (response.reshape(rows, block, cols, block).sum(axis=(1, 3)) / float(block * block)).ravel()
    k = min(means.size - 1, int(quantile * means.size))
    return math.sqrt(math.pi / 2.0) / 6.0 * float(np.partition(means, k)[k])


def test_the_estimate_is_its_arithmetic_exactly():
    """Bit for bit (the C++ takes eight responses at a time where it can): images of extreme and of
    gentle content, sizes that leave a remainder after the blocks and after eight responses."""
    rng = np.random.default_rng(4)
    for height, width in [(360, 640), (97, 131), (40, 23), (9, 300), (5, 5)]:
        for image in (rng.integers(0, 256, (height, width, 3), dtype=np.uint8),
                      _noisy(np.full((height, width, 3), 128, np.uint8), 3.0, seed=height)):
            for step, block, quantile in [(2, 8, 0.1), (1, 4, 0.5), (3, 3, 0.0), (1, 1, 1.0)]:
                assert filters.noise_sigma(image, step, block, quantile) == _reference_grey_sigma(
                    image, step, block, quantile), (height, width, step, block)


@pytest.mark.parametrize("sigma", [2.0, 4.0, 8.0, 14.0])
def test_the_noise_is_read_off_the_flat_parts(sigma):
    estimate = noise.noise_sigma(_noisy(_scene(), sigma))
    assert estimate == pytest.approx(sigma, rel=0.2)


def test_texture_alone_is_not_noise():
    assert noise.noise_sigma(_scene()) < 1.0  # the ground's blocks are 60 % of the image
    assert noise.noise_sigma(np.zeros((20, 20, 3), np.uint8)) == 0.0  # no whole block: 0, not a guess


def test_bad_arrays_are_refused():
    with pytest.raises(ValueError, match="H x W x 3"):
        filters.noise_sigma(np.zeros((40, 40), np.uint8), 2, 8, 0.1)
    with pytest.raises(ValueError, match="step"):
        filters.noise_sigma(np.zeros((40, 40, 3), np.uint8), 0, 8, 0.1)


def test_the_tests_loosen_only_above_the_reference():
    config = load_detector_config("sim").segmentation
    assert noise.adapted_to_noise(config, config.noise_reference - 0.5) is config
    assert noise.adapted_to_noise(dataclasses.replace(config, noise_reference=0.0), 30.0).high == config.high
    loose = noise.adapted_to_noise(config, config.noise_reference + 4.0)
    assert loose.high[1] == config.high[1] + round(4.0 * config.noise_saturation_gain)
    assert loose.high[0] == config.high[0] and loose.high[2] == config.high[2] and loose.low == config.low
    # the texture bound grows by the noise's own mean grey step: 2 / sqrt(pi) x 0.668 per grey level
    assert loose.max_texture == pytest.approx(config.max_texture + 4.0 * 0.754, abs=0.01)


def test_the_adaptation_is_refused_where_it_has_no_meaning():
    with pytest.raises(ConfigError, match="noise_reference"):
        detector_config_from_mapping({"segmentation": {"colour_space": "lab", "noise_reference": 3.0}})
    with pytest.raises(ConfigError, match="noise_max"):
        detector_config_from_mapping({"segmentation": {"noise_reference": 5.0, "noise_max": 4.0}})


def test_beyond_the_limit_nothing_is_segmented():
    config = load_detector_config("sim").segmentation
    [(image, _)] = sim_views.detection_views("tum_sim")
    assert segmentation.segment(image, config).any()
    assert not segmentation.segment(_noisy(image, 2.0 * config.noise_max), config).any()


def test_a_noisy_view_is_detected_where_the_fixed_thresholds_see_nothing():
    """paper_sim from its detection pose with 8 grey levels of extra noise (bench/detect_sim.py
    --noise 8): the thresholds set for 1-4 levels lose the turbine; loosened by the estimate, the hub
    is found within a few pixels."""
    [(image, truth)] = sim_views.detection_views("tum_sim")
    noisy = _noisy(image, 8.0, seed=3)
    config = load_detector_config("sim")
    fixed = dataclasses.replace(config, segmentation=dataclasses.replace(config.segmentation, noise_reference=0.0))
    assert not TurbineDetector(fixed).detect(noisy).found
    detection = TurbineDetector(config).detect(noisy)
    assert detection.found and len(detection.blade_angles_deg) == 3
    assert np.hypot(*(np.asarray(detection.hub_uv) - truth.hub_uv)) < 4.0
