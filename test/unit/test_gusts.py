"""The gusts' swing about a held position and the standoff margin it asks of the planner."""

import dataclasses
import math

import numpy as np
import pytest

from wind_turbine_inspection.control.gusts import GustMeter, standoff_margin
from wind_turbine_inspection.planning import load_planning_config, with_standoff_margin


def test_the_swing_is_the_rms_distance_from_the_mean_position():
    meter = GustMeter(window=30.0)
    assert meter.swing() is None
    for k in range(400):  # a steady 1 m offset (the controller's lag in a steady wind) and a 0.4 m circle
        t = 0.05 * k
        meter.add(t, (1.0 + 0.4 * math.cos(t), -0.5 + 0.4 * math.sin(t)))
    rms, span = meter.swing()
    assert rms == pytest.approx(0.4, abs=0.01)  # the steady offset is no swing
    assert span == pytest.approx(19.95)


def test_only_the_window_counts_and_bad_samples_are_ignored():
    meter = GustMeter(window=5.0)
    for k in range(200):
        meter.add(0.05 * k, (2.0 if k < 100 else 0.0, 0.0))  # a swing that ended 5 s ago
    meter.add(10.0, (float("nan"), 0.0))
    meter.add(float("inf"), (0.0, 0.0))
    rms, span = meter.swing()
    assert rms == pytest.approx(0.0) and span <= 5.0


@pytest.mark.parametrize("rms, margin", [(0.0, 0.0), (0.05, 0.0), (0.25, 0.475), (0.49, 1.0), (float("nan"), 1.0)])
def test_the_margin_grows_with_the_swing_within_its_cap(rms, margin):
    assert standoff_margin(rms, gain=2.5, allowance=0.15, cap=1.0) == pytest.approx(margin)


def test_the_planner_stands_farther_off_by_the_margin_up_to_its_cap():
    config = load_planning_config()
    assert with_standoff_margin(config, 0.0) is config
    assert with_standoff_margin(config, 0.6).standoff == pytest.approx(config.standoff + 0.6)
    assert with_standoff_margin(config, 99.0).standoff == pytest.approx(config.standoff + config.max_standoff_margin)
    for bad in (-0.1, float("nan"), float("inf")):
        with pytest.raises(ValueError, match="standoff margin"):
            with_standoff_margin(config, bad)


def test_farther_off_the_close_views_spread_as_much_unless_told_not_to():
    config = load_planning_config()
    views = config.rotor_plane_measurement.views
    farther = with_standoff_margin(config, 1.5).rotor_plane_measurement.views
    scale = (config.standoff + 1.5) / config.standoff
    assert np.allclose(farther, np.asarray(views) * scale)  # the planes through each axis as far apart
    fixed = dataclasses.replace(config, rotor_plane_measurement=dataclasses.replace(
        config.rotor_plane_measurement, spread_views_with_distance=False))
    assert with_standoff_margin(fixed, 1.5).rotor_plane_measurement.views == views
