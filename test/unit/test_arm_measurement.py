"""The arm measurement (C++, wind_turbine_inspection._arm_measurement) on drawn arms of known shape:
what grouping.measure_arms and trace_tip promise, measured directly, and refusals of bad arrays."""

import dataclasses
import math

import blade_drawing  # test/unit's helper
import cv2
import numpy as np
import pytest

from wind_turbine_inspection import _arm_measurement
from wind_turbine_inspection.detection import grouping
from wind_turbine_inspection.detection.config import load_detector_config

HUB = np.array([320.0, 180.0])


def draw_blade(mask, angle_deg, length, root_px, tip_px=2.0, hub=HUB):
    return blade_drawing.draw_blade(mask, hub, math.radians(angle_deg), length, root_px, tip_px)


def measure(mask, hub=HUB, disk=12.0, **grouping_changes):
    config = load_detector_config("sim")
    grouping_config = dataclasses.replace(config.grouping, **grouping_changes)
    view = grouping.polar_view(mask, hub, disk, grouping_config)
    return grouping.measure_arms(view, grouping_config, config.hub, config.angles)


@pytest.mark.parametrize("phase", [0.0, 37.0, 90.0, 151.0, 268.0])
def test_three_drawn_blades_are_measured_where_they_are(phase):
    mask = np.zeros((360, 640), np.uint8)
    cv2.circle(mask, tuple(int(x) for x in HUB), 10, 255, -1)
    tips = [draw_blade(mask, phase + k * 120.0, 150.0, 16.0) for k in range(3)]
    arms = [a for a in measure(mask) if not a.reason]
    assert len(arms) == 3
    for tip in tips:
        angle = float(grouping.image_angle(*(tip - HUB)))
        arm = min(arms, key=lambda a: abs(float(grouping.wrap_pi(a.direction - angle))))
        assert abs(math.degrees(float(grouping.wrap_pi(arm.direction - angle)))) < 0.5
        assert arm.hub_offset < 1.0  # the root axis passes through the hub
        # the measured tip is the mean of the arm's outer centre points (trace_tip walks it out)
        along = (arm.tip - HUB) @ (tip - HUB) / 150.0
        assert 0.85 * 150.0 < along <= 150.0 and np.hypot(*(arm.tip - HUB)) - along < 0.5
        assert arm.taper < -0.5  # narrows outwards, as a blade does
        assert 12.0 < arm.root_width < 17.0 and arm.far_width < arm.root_width
        assert arm.fill > 0.9 and arm.axis_weight > 0
        assert arm.centre_line.shape[1] == 2 and np.isfinite(arm.centre_line).all()


def test_an_arm_widening_away_from_the_hub_reads_as_widening():
    mask = np.zeros((360, 640), np.uint8)
    draw_blade(mask, 270.0, 150.0, root_px=6.0, tip_px=30.0)  # a tower seen from the side
    arms = [a for a in measure(mask, disk=4.0) if not a.reason]
    assert len(arms) == 1 and arms[0].taper > 0.5
    assert abs(math.degrees(float(grouping.wrap_pi(arms[0].direction - 1.5 * math.pi)))) < 1.0


def test_an_empty_mask_has_no_arms():
    assert measure(np.zeros((360, 640), np.uint8)) == []


def test_the_tip_walk_follows_a_curved_blade_to_its_end():
    mask = np.zeros((360, 640), np.uint8)
    # an arc bending away from the straight line its root starts along
    t = np.linspace(0.0, 1.0, 200)
    points = np.column_stack([HUB[0] + 220.0 * t, HUB[1] - 60.0 * t ** 2]).astype(np.int32)
    cv2.polylines(mask, [points], False, 255, 7)
    end = points[-1].astype(np.float64)
    u, v = _arm_measurement.trace_tip(mask, HUB[0] + 120.0, HUB[1] - 18.0, HUB[0], HUB[1], None, None, 7.0)
    assert np.hypot(u - end[0], v - end[1]) < 5.0


def test_bad_arrays_are_refused_with_a_reason():
    samples = np.zeros((8, 10), np.uint8)
    common = dict(hub_u=0.0, hub_v=0.0, disk_radius=1.0, step=0.1, radius_step=1.0, image_width=10,
                  image_height=10, min_ray_px=1.0, min_length_px=5.0, arm_margin_rad=0.1, width_jump=2.0,
                  root_fraction=0.5, tip_fraction=0.1, scale=1.0)
    with pytest.raises(ValueError, match="reach"):
        _arm_measurement.measure_arms(samples, samples, np.zeros(3), **common)
    with pytest.raises(ValueError, match="differ in shape"):
        _arm_measurement.measure_arms(samples, np.zeros((8, 9), np.uint8), np.zeros(8), **common)
    with pytest.raises(ValueError, match="2-D"):
        _arm_measurement.measure_arms(np.zeros(8, np.uint8), samples, np.zeros(8), **common)
    with pytest.raises(ValueError, match="positive"):
        _arm_measurement.measure_arms(samples, samples, np.zeros(8), **dict(common, step=0.0))
    with pytest.raises(ValueError, match="centre_line"):
        _arm_measurement.trace_tip(samples, 1.0, 1.0, 0.0, 0.0, None, np.zeros((4, 3)), 2.0)


def _blade_holding_its_chord(mask, length=170.0, half_width=9.0):
    """A blade along +u from HUB, 18 px wide out to 60 % of its length, then tapering to 4 px: its root
    part alone hardly narrows (random scenario 26's blades)."""
    hub_u, hub_v = HUB
    outline = np.array([[hub_u, hub_v - half_width], [hub_u + 0.6 * length, hub_v - half_width],
                        [hub_u + length, hub_v - 2.0], [hub_u + length, hub_v + 2.0],
                        [hub_u + 0.6 * length, hub_v + half_width], [hub_u, hub_v + half_width]])
    cv2.fillPoly(mask, [np.round(outline * 16).astype(np.int32)], 255, cv2.LINE_AA, 4)
    cv2.circle(mask, (int(hub_u), int(hub_v)), 10, 255, -1)


def _measure_along_u(mask, width_bulge_px):
    arms = measure(mask, width_bulge_px=width_bulge_px)
    assert arms, "no arm measured"
    return min(arms, key=lambda a: abs(float(grouping.wrap_pi(a.direction))))


def test_a_blade_goes_on_past_a_cloud_merged_beside_it():
    """A cloud beside the blade two thirds of the way out makes its width jump: cut there, the blade
    would not taper (a blade's chord holds out to mid-span) and was lost; measured past the growth it
    comes back from (`grouping.width_bulge_px`), it reaches its tip and tapers."""
    mask = np.zeros((360, 640), np.uint8)
    _blade_holding_its_chord(mask)
    cv2.ellipse(mask, (int(HUB[0]) + 110, int(HUB[1]) - 20), (5, 12), 0.0, 0.0, 360.0, 255, -1)
    config = load_detector_config("sim").grouping
    cut = _measure_along_u(mask, 0.0)
    assert cut.extent < 100.0 and cut.taper > -config.min_taper  # the old reading: "does not taper"
    arm = _measure_along_u(mask, 12.0)
    assert arm.extent > 150.0 and arm.taper < -config.min_taper
    assert abs(math.degrees(float(grouping.wrap_pi(arm.direction)))) < 1.0


def test_an_arm_does_not_go_on_along_something_else():
    """Past a growth of its width the arm must be one piece (a band running beside the blade, joined to
    it by a blob, is not the blade going on) and centred where it was (a band running on alone from a
    blade that ends, off to one side, is not either): the arm ends at the growth."""
    beside = np.zeros((360, 640), np.uint8)
    _blade_holding_its_chord(beside)
    cv2.rectangle(beside, (int(HUB[0]) + 60, int(HUB[1]) - 30), (int(HUB[0]) + 200, int(HUB[1]) - 22), 255, -1)
    cv2.ellipse(beside, (int(HUB[0]) + 64, int(HUB[1]) - 15), (5, 10), 0.0, 0.0, 360.0, 255, -1)
    on_alone = np.zeros((360, 640), np.uint8)
    _blade_holding_its_chord(on_alone, length=160.0)
    on_alone[:, int(HUB[0]) + 92:] = 0  # a blunt end at 92 px
    cv2.rectangle(on_alone, (int(HUB[0]) + 84, int(HUB[1]) - 19), (int(HUB[0]) + 200, int(HUB[1]) - 9), 255, -1)
    cv2.ellipse(on_alone, (int(HUB[0]) + 88, int(HUB[1])), (5, 20), 0.0, 0.0, 360.0, 255, -1)
    for mask, growth_px in ((beside, 60.0), (on_alone, 84.0)):
        arm = _measure_along_u(mask, 12.0)
        assert arm.extent < growth_px, (growth_px, arm.extent)  # from the 12 px disk: it ends in the growth
