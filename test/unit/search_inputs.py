"""The inputs the hub search and rotor tests compare the C++ with its Python reference on (a helper
module, not a test): simulator views and drawn rotors, several configurations, and what the detector
hands the search for each view."""

import dataclasses
import math

import cv2
import numpy as np
import sim_views  # test/unit's helper
from blade_drawing import draw_blade  # test/unit's helper

from wind_turbine_inspection.detection import hub as hub_geometry
from wind_turbine_inspection.detection import lines, segmentation
from wind_turbine_inspection.detection.config import load_detector_config


def configs():
    """The configurations compared: the simulator's, the outdoor one, and one with the other hub options."""
    sim, outdoor = load_detector_config("sim"), load_detector_config("outdoor")
    return {
        "sim": sim,
        "outdoor": outdoor,  # the tower's axis as one more line, any rotor shape
        "sim, tower axis, intersections, mask axes": dataclasses.replace(
            sim, hub=dataclasses.replace(sim.hub, tower_axis_weight=1.5, method="intersections", axis_from="mask",
                                         iterations=5),
            grouping=dataclasses.replace(sim.grouping, accept_residual_px=0.0)),
    }


def drawn_mask(seed, clutter=True):
    """(mask, hub): a binary mask of three tapering blades round a random hub at a random phase and the
    tower, with a cloud touching a blade and specks unless not `clutter`."""
    rng = np.random.default_rng(seed)
    mask = np.zeros((360, 640), np.uint8)
    centre = np.array([rng.uniform(200, 440), rng.uniform(120, 200)])
    phase = rng.uniform(0, 2 * math.pi)
    for k in range(3):
        draw_blade(mask, centre, phase + 2 * math.pi * k / 3, rng.uniform(90, 150), rng.uniform(10, 18), 3.0)
    draw_blade(mask, centre, 1.5 * math.pi + rng.normal(0, 0.05), 359 - centre[1], 8.0, 22.0)
    cv2.circle(mask, tuple(int(x) for x in centre), 9, 255, -1)
    if clutter:
        cv2.ellipse(mask, (int(rng.uniform(0, 640)), int(rng.uniform(0, 120))), (40, 14), 0, 0, 360, 255, -1)
        for _ in range(4):
            cv2.circle(mask, (int(rng.integers(0, 640)), int(rng.integers(0, 360))), int(rng.integers(2, 6)), 255, -1)
    return np.where(mask >= 128, 255, 0).astype(np.uint8), centre


def drawn(seed):
    """drawn_mask's rotor in colour: white on a blue sky."""
    mask, _ = drawn_mask(seed)
    image = np.full((360, 640, 3), (90, 140, 200), np.uint8)
    image[mask > 0] = (235, 235, 235)
    return image


def views():
    """Three tum_sim views and a Bebop 2 view of the paper's scenario, and six drawn rotors."""
    found = [image for image, _ in sim_views.detection_views("tum_sim", shifts_m=(0.0, -6.0, 5.0))]
    found += [image for image, _ in sim_views.detection_views("bebop2", shifts_m=(3.0,))]
    return found + [drawn(seed) for seed in range(6)]


def inputs(config, image):
    """(mask, segments, hub guesses, the shrunk mask): what the detector hands the search."""
    mask = segmentation.segment(image, config.segmentation)
    segments = lines.detect_segments(cv2.cvtColor(image, cv2.COLOR_RGB2GRAY), mask, config.edges, config.lines)
    g = config.grouping
    guesses = hub_geometry.vote_hubs(segments, mask, g.min_cross_deg, g.vote_cell_px, g.hypotheses,
                                     separation_px=g.first_disk_px)
    small = cv2.resize(mask, (max(8, int(round(mask.shape[1] * g.coarse_scale))),
                              max(8, int(round(mask.shape[0] * g.coarse_scale)))), interpolation=cv2.INTER_AREA)
    return mask, segments, guesses, small
