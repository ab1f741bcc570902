"""segmentation_statistics.cpp (Otsu's split of a histogram, the border's commonest colour) against
the numpy it replaced (segmentation_statistics_reference.py), to the bit: random and degenerate
histograms, the histograms of real photographs and simulator views, and images with and without a
fill at their border."""

from pathlib import Path

import cv2
import numpy as np
import pytest
import segmentation_statistics_reference as reference  # test/unit's
import sim_views  # test/unit's helper

from wind_turbine_inspection import _segmentation_filters as filters
from wind_turbine_inspection.detection import segmentation

DATASET = Path(__file__).resolve().parents[3] / "shared" / "datasets" / "real_turbine"


def histograms():
    rng = np.random.default_rng(12)
    yield np.zeros(256)
    yield np.eye(256)[17] * 1000  # one level
    yield (np.eye(256)[3] + np.eye(256)[250]) * 5  # two levels
    for _ in range(300):
        counts = rng.integers(0, 2000, 256).astype(np.float64)
        counts[rng.random(256) < rng.random()] = 0  # gaps, runs of empty levels
        yield counts
    for _ in range(100):  # two peaks, as sky and turbine give
        levels = np.concatenate([rng.normal(rng.uniform(60, 140), rng.uniform(1, 20), rng.integers(10, 100000)),
                                 rng.normal(rng.uniform(120, 200), rng.uniform(1, 20), rng.integers(10, 50000))])
        yield np.bincount(np.clip(np.rint(levels), 0, 255).astype(int), minlength=256).astype(np.float64)


def test_otsu_is_numpys_to_the_bit():
    for counts in histograms():
        assert filters.otsu_of_histogram(counts) == reference.otsu_of_histogram(counts)
    with pytest.raises(ValueError, match="256 counts"):
        filters.otsu_of_histogram(np.zeros(255))


def test_otsu_of_images_is_numpys():
    images = [image for image, _ in sim_views.detection_views("tum_sim", shifts_m=(0.0, 6.0))]
    photos = sorted((DATASET / "images").glob("*.jpg"))
    assert photos, f"no photos in {DATASET / 'images'}: the real_turbine dataset is missing"
    images += [cv2.cvtColor(cv2.imread(str(p)), cv2.COLOR_BGR2RGB) for p in photos[:8]]
    for image in images:
        lab = cv2.cvtColor(image, cv2.COLOR_RGB2LAB)
        for channel in range(3):
            plane = np.ascontiguousarray(lab[..., channel])
            counts = cv2.calcHist([plane], [0], None, [256], [0, 256]).ravel()
            assert segmentation.otsu_threshold(plane) == reference.otsu_of_histogram(counts)


def test_the_border_colour_is_numpys():
    rng = np.random.default_rng(5)
    images = [rng.integers(0, 256, (h, w, 3), dtype=np.uint8) for h, w in ((1, 1), (1, 9), (7, 1), (40, 60))]
    few = rng.integers(0, 3, (50, 80, 3), dtype=np.uint8) * 100  # ties among few colours
    images += [few, np.zeros((30, 30, 3), np.uint8)]
    view = sim_views.detection_views("tum_sim")[0][0]
    height, width = view.shape[:2]
    rotated = cv2.warpAffine(view, cv2.getRotationMatrix2D((width / 2, height / 2), 30, 1.0), (width, height))
    images += [rotated, view]
    for image in images:
        assert filters.commonest_border_colour(image) == reference.commonest_border_colour(image), image.shape
    assert filters.commonest_border_colour(rotated)[0] == (0, 0, 0)
