"""The simulated quadrotor against its equations and its drivers' behaviour."""

import math

import numpy as np
import pytest

from wind_turbine_inspection.drones import BodyVelocity, FlyingState, TwistCommand, load_adapter
from wind_turbine_inspection.drones.commands import GRAVITY
from wind_turbine_inspection.geometry import Transform
from wind_turbine_inspection.sim.odometry import DriftingOdometry
from wind_turbine_inspection.sim.quadrotor import Quadrotor
from wind_turbine_inspection.sim.scenario import OdometryConfig, WindConfig
from wind_turbine_inspection.sim.schedule import RateSchedule
from wind_turbine_inspection.sim.sim_config import AirframeConfig, load_sim_config
from wind_turbine_inspection.sim.wind import Wind

DT = 0.005
CALM = np.zeros(3)


def airborne(name, yaw=0.0):
    quad = Quadrotor(load_adapter(name), AirframeConfig(), Transform.from_xyz_yaw([0, 0, 0], yaw))
    quad.takeoff(0.0)
    t = 0.0
    while quad.state.flying_state is FlyingState.TAKING_OFF:
        t += DT
        quad.step(DT, t, CALM)
        assert t < 10.0, "takeoff never ended"
    return quad, t


def fly(quad, t, twist, seconds, wind=CALM):
    for _ in range(int(round(seconds / DT))):
        t += DT
        quad.receive(twist, t)
        quad.step(DT, t, wind)
    return t


def test_takeoff_and_landing_state_sequence():
    quad = Quadrotor(load_adapter("bebop2"), AirframeConfig(), Transform.identity())
    seen = [quad.state.flying_state]
    assert not quad.land(0.0), "a landed drone cannot land"
    assert quad.takeoff(0.0)
    assert not quad.takeoff(0.0), "a second takeoff is ignored"
    t = 0.0
    for _ in range(2000):
        t += DT
        quad.step(DT, t, CALM)
        if quad.state.flying_state is not seen[-1]:
            seen.append(quad.state.flying_state)
    assert seen == [FlyingState.LANDED, FlyingState.TAKING_OFF, FlyingState.HOVERING]
    assert quad.state.position[2] == pytest.approx(1.0, abs=0.1)  # takeoff to about 1 m
    assert quad.land(t)
    for _ in range(2000):
        t += DT
        quad.step(DT, t, CALM)
        if quad.state.flying_state is not seen[-1]:
            seen.append(quad.state.flying_state)
    assert seen[-2:] == [FlyingState.LANDING, FlyingState.LANDED]
    assert quad.state.position[2] == 0.0


def test_constant_tilt_gives_g_tan_tilt_and_the_drag_limited_speed():
    quad, t = airborne("bebop2")
    adapter = quad.adapter
    twist = TwistCommand(linear_x=0.5)  # half of the maximum tilt
    tilt = 0.5 * math.radians(adapter.config.command.max_tilt_deg)
    t = fly(quad, t, twist, 2.0)  # attitude settled (tau 0.15 s)
    assert quad.state.pitch_forward == pytest.approx(tilt, rel=1e-3)
    v0 = quad.state.velocity[0]
    t = fly(quad, t, twist, 0.1)
    accel = (quad.state.velocity[0] - v0) / 0.1
    expected = GRAVITY * math.tan(tilt) - adapter.config.command.linear_drag * (v0 + quad.state.velocity[0]) / 2
    assert accel == pytest.approx(expected, rel=0.02)
    fly(quad, t, twist, 20.0)
    assert quad.state.velocity[0] == pytest.approx(GRAVITY * math.tan(tilt) / 0.5, rel=0.01)
    assert abs(quad.state.velocity[1]) < 1e-9 and quad.state.flying_state is FlyingState.FLYING


def test_body_commands_follow_the_heading():
    quad, t = airborne("bebop2", yaw=math.pi / 2)  # facing +y
    fly(quad, t, quad.adapter.command(BodyVelocity(vx=1.0)), 15.0)
    assert quad.state.velocity[:2] == pytest.approx([0.0, 1.0], abs=0.01)


def test_velocity_interface_reaches_the_commanded_velocity():
    quad, t = airborne("tum_sim")
    fly(quad, t, quad.adapter.command(BodyVelocity(vx=0.8, vy=-0.3, vz=0.2, yaw_rate=0.0)), 6.0)
    assert quad.state.velocity == pytest.approx([0.8, -0.3, 0.2], abs=0.02)


def test_bebop_hovers_after_its_cmd_vel_timeout_but_not_before():
    quad, t = airborne("bebop2")
    twist = TwistCommand(linear_x=1.0)
    t = fly(quad, t, twist, 3.0)
    assert not quad.hover_mode(t + 0.15)
    assert quad.hover_mode(t + 0.25)  # 0.2 s after the last message
    for _ in range(int(6.0 / DT)):  # no new message: the driver's timeout makes it hover
        t += DT
        quad.step(DT, t, CALM)
    assert np.linalg.norm(quad.state.velocity) < 0.05
    assert quad.state.flying_state is FlyingState.HOVERING


def test_ardrone_keeps_its_last_command_but_hovers_on_zero():
    quad, t = airborne("ardrone2")
    t = fly(quad, t, TwistCommand(linear_x=1.0), 3.0)
    for _ in range(int(2.0 / DT)):  # silence: ardrone_autonomy keeps flying the last command
        t += DT
        quad.step(DT, t, CALM)
    assert quad.state.velocity[0] > 1.0
    fly(quad, t, TwistCommand(), 6.0)  # all zero: its own hover mode
    assert np.linalg.norm(quad.state.velocity) < 0.05


def test_wind_pushes_a_tilt_commanded_drone_but_hover_mode_holds_against_it():
    wind = np.array([0.0, 2.0, 0.0])
    quad, t = airborne("bebop2")
    t = fly(quad, t, TwistCommand(linear_x=0.3), 10.0, wind)
    assert quad.state.velocity[1] == pytest.approx(2.0, abs=0.05)  # drifts with the air
    fly(quad, t, TwistCommand(), 10.0, wind)
    assert np.linalg.norm(quad.state.velocity[:2]) < 0.05  # optical-flow hold


def test_emergency_cuts_the_motors():
    quad, t = airborne("bebop2")
    quad.emergency(t)
    assert quad.state.flying_state is FlyingState.EMERGENCY
    for _ in range(400):
        t += DT
        quad.step(DT, t, CALM)
    assert quad.state.flying_state is FlyingState.LANDED and quad.state.position[2] == 0.0


def test_non_finite_commands_do_not_poison_the_state():
    quad, t = airborne("bebop2")
    fly(quad, t, TwistCommand(linear_x=math.nan, angular_z=math.inf), 1.0)
    assert np.all(np.isfinite(quad.state.position)) and np.isfinite(quad.state.yaw)


def test_pose_orientation_follows_rep103():
    quad, t = airborne("bebop2")
    quad.state.pitch_forward, quad.state.roll_left = 0.2, 0.0
    thrust = quad.state.pose().rotation.apply([0, 0, 1])
    assert thrust[0] > 0.19  # nose down: thrust tilts forward
    quad.state.pitch_forward, quad.state.roll_left = 0.0, 0.2
    assert quad.state.pose().rotation.apply([0, 0, 1])[1] > 0.19  # rolled to accelerate left


def test_wind_gusts_are_deterministic_and_have_the_configured_spread():
    config = WindConfig(speed=1.0, direction_deg=90.0, gust_std=0.5, gust_time_constant=1.0)
    a, b = Wind(config, seed=4), Wind(config, seed=4)
    samples = np.array([a.step(0.01) for _ in range(20000)])
    assert np.array_equal([b.step(0.01) for _ in range(3)], samples[:3])
    assert not np.array_equal(Wind(config, seed=5).step(0.01), samples[0])
    assert samples[:, 1].mean() == pytest.approx(1.0, abs=0.2)
    assert samples[:, 0].std() == pytest.approx(0.5, rel=0.3)


def test_odometry_drifts_slowly_from_the_truth():
    start = Transform.from_xyz_yaw([5.0, 1.0, 0.0], 2.0)
    odom = DriftingOdometry(OdometryConfig(), seed=1, start=start)
    velocity = np.array([math.cos(2.0), math.sin(2.0), 0.0]) * 0.5  # forward at 0.5 m/s
    pose = None
    for k in range(1, 601):  # 60 s at 10 Hz
        t = k * 0.1
        truth = Transform.from_xyz_yaw(start.translation + velocity * t, 2.0)
        pose, body_velocity = odom.update(t, truth, velocity)
    assert pose.translation[0] == pytest.approx(30.0, abs=3.0)  # forward in the odom frame
    assert abs(pose.translation[1]) < 3.0
    assert pose.translation[0] != pytest.approx(30.0, abs=1e-3)  # but not exact: it drifts
    assert body_velocity[0] == pytest.approx(0.5)


def test_schedules_tick_at_their_rate_and_skip_after_stalls():
    schedule = RateSchedule(30.0)
    ticks = sum(schedule.due(k * 0.005) for k in range(1, 2000))  # 10 s, the end excluded
    assert ticks == 300
    stalled = RateSchedule(10.0)
    assert stalled.due(0.0) and stalled.due(5.0) and not stalled.due(5.05) and stalled.due(5.1)


def test_sim_config_loads_and_rejects_bad_values(tmp_path):
    config = load_sim_config()
    assert config.sensors("bebop2").camera_stabilised and not config.sensors("ardrone2").camera_stabilised
    assert config.sensors("tum_sim").odometry_rate_hz == 0.0
    bad = tmp_path / "sim.yaml"
    bad.write_text("interface: bebop2\ninterfaces: {}\nairframe: {takeoff_height: -1}\n")
    from wind_turbine_inspection.schema import ConfigError

    with pytest.raises(ConfigError, match="airframe.takeoff_height: must be > 0"):
        load_sim_config(bad)


@pytest.mark.parametrize("name", ["bebop2", "ardrone2", "tum_sim"])
def test_the_simulated_camera_is_stabilised_as_the_drones_config_says(name):
    """The SLAM node and the synthetic depth read /drone/frames/camera_stabilised; the simulator must
    render that camera (a Bebop levelled twice flew 1.3 m off its waypoints)."""
    assert load_sim_config().sensors(name).camera_stabilised == load_adapter(name).frames.camera_stabilised
