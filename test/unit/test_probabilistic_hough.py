"""The probabilistic Hough transform in C++ (wind_turbine_inspection._edge_segments.probabilistic_hough)
gives cv2.HoughLinesP's segments to the bit, in its order: on random specks, drawn lines, the Canny
edges of drawn rotors, a simulator view's edges as the detector makes them, with the 32-bit counts
of a large edge image, over the steps and thresholds a configuration may choose; and refuses bad input."""

import math

import cv2
import edge_images  # test/unit's helper
import numpy as np
import pytest
import sim_views  # test/unit's helper

from wind_turbine_inspection import _edge_segments
from wind_turbine_inspection.detection import lines, segmentation
from wind_turbine_inspection.detection.config import load_detector_config

CONFIG = load_detector_config("sim")


def _opencv(edges, rho, theta, threshold, min_length, max_gap):
    found = cv2.HoughLinesP(edges, rho, theta, threshold, minLineLength=min_length, maxLineGap=max_gap)
    return np.zeros((0, 4), np.float32) if found is None else found.reshape(-1, 4).astype(np.float32)


def _ours(edges, rho, theta, threshold, min_length, max_gap):
    return _edge_segments.probabilistic_hough(edges, rho, theta, threshold, min_length, max_gap)


@pytest.mark.parametrize("kind", ["specks", "lines", "canny"])
@pytest.mark.parametrize("seed", range(4))
def test_the_segments_are_cv2_s_to_the_bit(kind, seed):
    rng = np.random.default_rng(100 * seed + len(kind))
    found = 0
    for _ in range(40):
        edges = edge_images.random_edges(rng, kind)
        parameters = (*edge_images.random_steps(rng), int(rng.integers(1, 40)), float(rng.uniform(0, 40)),
                      float(rng.uniform(0, 8)))
        expected = _opencv(edges, *parameters)
        np.testing.assert_array_equal(_ours(edges, *parameters), expected)
        found += len(expected)
    assert found > 40  # segments were found, not only empty results compared


def test_on_a_simulator_view_the_detector_s_segments_are_cv2_s():
    [(image, _)] = sim_views.detection_views("tum_sim")
    mask = segmentation.segment(image, CONFIG.segmentation)
    x0, y0, x1, y1 = lines.mask_roi(mask, 10)
    small = cv2.resize(mask[y0:y1, x0:x1], None, fx=0.5, fy=0.5, interpolation=cv2.INTER_AREA)
    edges = lines.canny(lines.blur(small, CONFIG.edges), small, CONFIG.edges)
    c = CONFIG.lines
    parameters = (c.rho_px, math.radians(c.theta_deg), c.threshold, c.min_length_px, c.max_gap_px)
    expected = _opencv(edges, *parameters)
    assert len(expected) >= 6  # a blade's two edges each, at least
    np.testing.assert_array_equal(_ours(edges, *parameters), expected)
    np.testing.assert_array_equal(lines._probabilistic_hough(edges, c), expected)


def test_more_edge_pixels_than_16_bit_counts_hold():
    rng = np.random.default_rng(3)
    edges = np.zeros((300, 300), np.uint8)
    edges[rng.random(edges.shape) < 0.4] = 255  # some 36 000 pixels: the 32-bit accumulator
    for k in range(0, 300, 25):
        edges[k, :] = 255
    assert np.count_nonzero(edges) > 32768
    parameters = (1.0, math.radians(1.0), 150, 50.0, 2.0)
    expected = _opencv(edges, *parameters)
    assert len(expected) > 0
    np.testing.assert_array_equal(_ours(edges, *parameters), expected)


def test_no_edges_and_bad_input():
    assert _ours(np.zeros((20, 30), np.uint8), 1.0, 0.01, 5, 3.0, 1.0).shape == (0, 4)
    with pytest.raises(ValueError, match="H x W"):
        _ours(np.zeros((4, 4, 3), np.uint8), 1.0, 0.01, 5, 3.0, 1.0)
    with pytest.raises(ValueError, match="rho and theta"):
        _ours(np.zeros((4, 4), np.uint8), 0.0, 0.01, 5, 3.0, 1.0)
