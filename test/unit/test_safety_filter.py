"""The adapter layer's limits: speeds, the geofence and the altitude band, whatever is asked."""

import math

import pytest

from wind_turbine_inspection.drones import BodyVelocity
from wind_turbine_inspection.drones.safety_filter import SafetyFilter, SafetyLimits, load_safety_limits

LIMITS = SafetyLimits(max_horizontal_speed=1.0, max_vertical_speed=0.5, max_yaw_rate_deg=30.0,
                      geofence_radius=20.0, max_altitude=10.0, min_altitude=0.5, margin=2.0)
FILTER = SafetyFilter(LIMITS, home_xy=(0.0, 0.0), ground_z=0.0)


def test_speeds_are_capped_keeping_the_direction():
    out, why = FILTER.filter(BodyVelocity(vx=3.0, vy=4.0, vz=2.0, yaw_rate=2.0))
    assert math.hypot(out.vx, out.vy) == pytest.approx(1.0) and out.vx / out.vy == pytest.approx(0.75)
    assert out.vz == 0.5 and out.yaw_rate == pytest.approx(math.radians(30.0))
    assert "capped" in why
    same, why = FILTER.filter(BodyVelocity(vx=0.2))
    assert same == BodyVelocity(vx=0.2) and why is None


def test_the_geofence_stops_outward_motion_but_not_the_way_back():
    # facing +x at 19.5 m from home along +x: forward is outward
    out, why = FILTER.filter(BodyVelocity(vx=0.8, vy=0.3), position=(19.5, 0.0, 5.0), yaw=0.0)
    assert out.vx == pytest.approx(0.8 * 0.25) and out.vy == pytest.approx(0.3)
    assert "geofence" in why
    out, _ = FILTER.filter(BodyVelocity(vx=0.8), position=(25.0, 0.0, 5.0), yaw=0.0)
    assert out.vx == pytest.approx(0.0)  # outside: no further out at all
    back, _ = FILTER.filter(BodyVelocity(vx=-0.8), position=(25.0, 0.0, 5.0), yaw=0.0)
    assert back.vx == pytest.approx(-0.8)  # inward is always allowed
    # the same in another heading: facing -y, the body's left (+vy) points to world +x (outward)
    out, _ = FILTER.filter(BodyVelocity(vy=0.8), position=(25.0, 0.0, 5.0), yaw=-math.pi / 2)
    assert abs(out.vy) < 1e-9


def test_the_ceiling_and_the_floor():
    up, why = FILTER.filter(BodyVelocity(vz=0.5), position=(0.0, 0.0, 9.5), yaw=0.0)
    assert up.vz == pytest.approx(0.5 * 0.25) and "ceiling" in why
    down, why = FILTER.filter(BodyVelocity(vz=-0.5), position=(0.0, 0.0, 0.6), yaw=0.0)
    assert down.vz == pytest.approx(-0.5 * 0.2) and "floor" in why
    free, _ = FILTER.filter(BodyVelocity(vz=-0.5), position=(0.0, 0.0, 5.0), yaw=0.0)
    assert free.vz == -0.5


def test_non_finite_requests_hover_and_bad_poses_are_ignored():
    out, why = FILTER.filter(BodyVelocity(vx=math.nan))
    assert out == BodyVelocity() and "non-finite" in why
    out, _ = FILTER.filter(BodyVelocity(vx=0.5), position=(math.nan, 0.0, 1.0), yaw=0.0)
    assert out.vx == 0.5  # speed limits still hold; the position-based ones need a pose


def test_the_shipped_limits_load():
    limits = load_safety_limits()
    assert limits.geofence_radius == 60.0 and limits.max_horizontal_speed == 1.0


def test_the_speed_limit_is_on_the_ground_speed_when_it_is_measured():
    # holding against the wind: the drone stands still, the command (an air speed) may pass 1 m/s
    hold, why = FILTER.filter(BodyVelocity(vx=-1.8), position=(0.0, 0.0, 5.0), yaw=0.0,
                              measured=BodyVelocity(vx=0.1))
    assert hold.vx == pytest.approx(-1.8) and why is None
    capped, why = FILTER.filter(BodyVelocity(vx=-4.0), measured=BodyVelocity())
    assert capped.vx == pytest.approx(-FILTER.limits.max_horizontal_command) and "capped" in why
    # over the ground speed limit: no more push along the motion, the rest passes
    fast, why = FILTER.filter(BodyVelocity(vx=1.5, vy=0.4), measured=BodyVelocity(vx=1.3))
    assert fast.vx == pytest.approx(0.0) and fast.vy == pytest.approx(0.4) and "ground speed 1.30" in why
    braking, _ = FILTER.filter(BodyVelocity(vx=-0.5), measured=BodyVelocity(vx=1.3))
    assert braking.vx == pytest.approx(-0.5)
    # an unknown speed: the command itself is capped, as without a measurement
    blind, _ = FILTER.filter(BodyVelocity(vx=1.8), measured=BodyVelocity(vx=math.nan))
    assert blind.vx == pytest.approx(FILTER.limits.max_horizontal_speed)
