"""The standard Hough transform in C++ (wind_turbine_inspection._edge_segments.standard_hough) gives
cv2.HoughLines' lines to the bit, in its order: on random specks, drawn lines and the Canny edges of
drawings, a photo's edges as the outdoor Hough configuration makes them, with the 32-bit counts of a
large edge image, over the steps and thresholds a configuration may choose; and refuses bad input."""

import math
from pathlib import Path

import cv2
import edge_images  # test/unit's helper
import numpy as np
import pytest

from wind_turbine_inspection import _edge_segments
from wind_turbine_inspection.detection import lines, segmentation
from wind_turbine_inspection.detection.config import load_detector_config

DATASET = Path(__file__).resolve().parents[3] / "shared" / "datasets" / "real_turbine"


def _opencv(edges, rho, theta, threshold):
    found = cv2.HoughLines(edges, rho, theta, threshold)
    return np.zeros((0, 2), np.float32) if found is None else found.reshape(-1, 2)


@pytest.mark.parametrize("kind", ["specks", "lines", "canny"])
@pytest.mark.parametrize("seed", range(3))
def test_the_lines_are_cv2_s_to_the_bit(kind, seed):
    rng = np.random.default_rng(100 * seed + len(kind))
    found = 0
    for _ in range(40):
        edges = edge_images.random_edges(rng, kind)
        parameters = (*edge_images.random_steps(rng), int(rng.integers(0, 60)))
        expected = _opencv(edges, *parameters)
        np.testing.assert_array_equal(_edge_segments.standard_hough(edges, *parameters), expected)
        found += len(expected)
    assert found > 100  # lines were found, not only empty results compared


def test_on_a_photo_the_detector_s_lines_are_cv2_s():
    if not (DATASET / "images").is_dir():
        pytest.fail(f"the real photographs are missing: {DATASET} (the checkout must sit beside ../shared)")
    config = load_detector_config("outdoor_hough")
    image = cv2.cvtColor(cv2.imread(str(sorted((DATASET / "images").glob("*.jpg"))[0])), cv2.COLOR_BGR2RGB)
    mask = segmentation.segment(image, config.segmentation)
    x0, y0, x1, y1 = lines.mask_roi(mask, 10)
    small = cv2.resize(mask[y0:y1, x0:x1], None, fx=0.5, fy=0.5, interpolation=cv2.INTER_AREA)
    edges = lines.canny(lines.blur(small, config.edges), small, config.edges)
    c = config.lines
    parameters = (c.rho_px, math.radians(c.theta_deg), c.threshold)
    expected = _opencv(edges, *parameters)
    assert len(expected) >= 6  # three blades' two edges, at least
    np.testing.assert_array_equal(_edge_segments.standard_hough(edges, *parameters), expected)
    assert len(lines.detect_segments(None, mask, config.edges, config.lines)) >= 6  # lines.py takes this path


def test_more_edge_pixels_than_16_bit_counts_hold():
    rng = np.random.default_rng(3)
    edges = np.zeros((300, 300), np.uint8)
    edges[rng.random(edges.shape) < 0.4] = 255  # some 36 000 pixels: the 32-bit accumulator
    for k in range(0, 300, 25):
        edges[k, :] = 255
    assert np.count_nonzero(edges) > 32768
    parameters = (1.0, math.radians(1.0), 250)
    expected = _opencv(edges, *parameters)
    assert len(expected) > 0
    np.testing.assert_array_equal(_edge_segments.standard_hough(edges, *parameters), expected)


def test_no_edges_and_bad_input():
    assert _edge_segments.standard_hough(np.zeros((20, 30), np.uint8), 1.0, 0.01, 5).shape == (0, 2)
    with pytest.raises(ValueError, match="H x W"):
        _edge_segments.standard_hough(np.zeros((4, 4, 3), np.uint8), 1.0, 0.01, 5)
    with pytest.raises(ValueError, match="rho and theta"):
        _edge_segments.standard_hough(np.zeros((4, 4), np.uint8), 1.0, 0.0, 5)
