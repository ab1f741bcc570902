"""The three drone adapters pin the drivers' real conventions (../shared/DESIGN.md, "Drones"):
topic names, message types, command semantics and signs, clamping, state codes, frames, cameras,
photo mechanism. If one of these changes, a real drone flies differently: change it on purpose."""

import math

import pytest

from wind_turbine_inspection.drones import (
    ADAPTERS,
    BodyVelocity,
    FlyingState,
    TwistCommand,
    adapter_from_mapping,
    load_adapter,
)
from wind_turbine_inspection.drones.commands import GRAVITY, TiltSetpoint, VelocitySetpoint
from wind_turbine_inspection.geometry import Transform
from wind_turbine_inspection.paths import config_path
from wind_turbine_inspection.schema import ConfigError, read_yaml_mapping

bebop2 = load_adapter("bebop2")
ardrone2 = load_adapter("ardrone2")
tum_sim = load_adapter("tum_sim")
ALL = [bebop2, ardrone2, tum_sim]
ids = [a.name for a in ALL]


def test_every_adapter_has_its_config_file():
    assert set(ADAPTERS) == {"bebop2", "ardrone2", "tum_sim"}
    for name in ADAPTERS:
        assert load_adapter(name).adapter_name == name
        assert load_adapter(config_path("drones", f"{name}.yaml")).config == load_adapter(name).config


def test_bebop2_topics_and_types():
    t = bebop2.topics
    assert (t.takeoff, t.land, t.emergency) == ("/bebop/takeoff", "/bebop/land", "/bebop/reset")
    assert t.cmd_vel == "/bebop/cmd_vel"
    assert (t.image, t.camera_info) == ("/bebop/image_raw", "/bebop/camera_info")
    assert t.snapshot == "/bebop/snapshot"
    assert t.flying_state == "/bebop/states/ardrone3/PilotingState/FlyingStateChanged"
    assert t.odometry == "/bebop/odom"
    assert t.ground_truth is None
    types = bebop2.config.message_types
    assert types["flying_state"] == "bebop_msgs/Ardrone3PilotingStateFlyingStateChanged"
    assert types["battery"] == "bebop_msgs/CommonCommonStateBatteryStateChanged"
    assert types["cmd_vel"] == "geometry_msgs/Twist" and types["takeoff"] == "std_msgs/Empty"


@pytest.mark.parametrize("adapter", [ardrone2, tum_sim], ids=["ardrone2", "tum_sim"])
def test_ardrone_topics_and_types(adapter):
    t = adapter.topics
    assert (t.takeoff, t.land, t.emergency) == ("/ardrone/takeoff", "/ardrone/land", "/ardrone/reset")
    assert t.cmd_vel == "/cmd_vel"
    assert (t.image, t.camera_info) == ("/ardrone/front/image_raw", "/ardrone/front/camera_info")
    assert t.flying_state == "/ardrone/navdata" and t.snapshot is None
    assert adapter.config.message_types["flying_state"] == "ardrone_autonomy/Navdata"


def test_odometry_and_ground_truth():
    assert ardrone2.topics.odometry == "/ardrone/odometry"
    assert tum_sim.topics.odometry is None
    assert tum_sim.topics.ground_truth == "/ground_truth/state"
    assert tum_sim.config.message_types["ground_truth"] == "nav_msgs/Odometry"


# --- commands ---------------------------------------------------------------------------------------

@pytest.mark.parametrize("adapter", ALL, ids=ids)
def test_signs_follow_rep103_for_every_driver(adapter):
    for axis, field in (("vx", "linear_x"), ("vy", "linear_y"), ("vz", "linear_z"), ("yaw_rate", "angular_z")):
        forward = adapter.command(BodyVelocity(**{axis: 0.2}))
        backward = adapter.command(BodyVelocity(**{axis: -0.2}))
        assert getattr(forward, field) > 0 > getattr(backward, field), f"{adapter.name} {axis}"
        others = [f for f in ("linear_x", "linear_y", "linear_z", "angular_z") if f != field]
        assert all(getattr(forward, f) == 0.0 for f in others), f"{adapter.name} {axis} leaks into {others}"


def test_bebop2_normalised_tilt_values():
    # 20 deg max tilt, 1 m/s max climb, 100 deg/s max yaw, drag 0.5 /s
    twist = bebop2.command(BodyVelocity(vx=1.0, vz=0.4, yaw_rate=math.radians(50)))
    assert twist.linear_x == pytest.approx(math.degrees(math.atan(0.5 * 1.0 / GRAVITY)) / 20.0)
    assert twist.linear_z == pytest.approx(0.4)
    assert twist.angular_z == pytest.approx(0.5)
    setpoint = bebop2.interpret(twist)
    assert isinstance(setpoint, TiltSetpoint)
    # the drone flies the tilt whose steady speed is what we asked for
    assert bebop2.mapping.steady_speed(setpoint.pitch_forward) == pytest.approx(1.0)
    assert bebop2.max_horizontal_speed == pytest.approx(GRAVITY * math.tan(math.radians(20)) / 0.5)


def test_ardrone2_fractions_of_its_sdk_maxima():
    twist = ardrone2.command(BodyVelocity(vz=0.35, yaw_rate=math.radians(25)))
    assert twist.linear_z == pytest.approx(0.35 / 0.7)
    assert twist.angular_z == pytest.approx(0.25)
    assert ardrone2.interpret(TwistCommand(linear_x=1.0)).pitch_forward == pytest.approx(math.radians(12))


def test_tum_sim_is_velocity_in_si_units():
    twist = tum_sim.command(BodyVelocity(vx=0.8, vy=-0.4, vz=0.2, yaw_rate=0.5))
    assert (twist.linear_x, twist.linear_y, twist.linear_z, twist.angular_z) == pytest.approx((0.8, -0.4, 0.2, 0.5))
    assert tum_sim.interpret(twist) == VelocitySetpoint(0.8, -0.4, 0.2, 0.5)


@pytest.mark.parametrize("adapter", [bebop2, ardrone2], ids=["bebop2", "ardrone2"])
def test_normalised_commands_clamp_to_plus_minus_one(adapter):
    twist = adapter.command(BodyVelocity(vx=100.0, vy=-100.0, vz=50.0, yaw_rate=-20.0))
    assert (twist.linear_x, twist.linear_y, twist.linear_z, twist.angular_z) == (1.0, -1.0, 1.0, -1.0)
    # the drone side clamps too, as the drivers do
    setpoint = adapter.interpret(TwistCommand(linear_x=3.0, linear_y=-2.0, linear_z=9.0, angular_z=-5.0))
    max_tilt = math.radians(adapter.config.command.max_tilt_deg)
    assert (setpoint.pitch_forward, setpoint.roll_left) == pytest.approx((max_tilt, -max_tilt))
    assert setpoint.vertical_speed == pytest.approx(adapter.config.command.max_vertical_speed)


def test_tum_sim_clamps_to_its_controller_limits():
    twist = tum_sim.command(BodyVelocity(vx=5.0, vy=-5.0, vz=2.0, yaw_rate=-3.0))
    assert (twist.linear_x, twist.linear_y, twist.linear_z) == (2.0, -2.0, 0.5)
    assert twist.angular_z == pytest.approx(-1.5)


@pytest.mark.parametrize("adapter", ALL, ids=ids)
def test_non_finite_requests_hover(adapter):
    assert adapter.command(BodyVelocity(vx=math.nan, vy=0.1)) == adapter.hover() == TwistCommand()
    assert adapter.command(BodyVelocity(yaw_rate=math.inf)).is_zero()
    assert adapter.interpret(TwistCommand(linear_x=math.nan)) == adapter.interpret(TwistCommand())


def test_keepalive_rates_and_timeouts():
    assert bebop2.config.command.timeout == 0.2 and bebop2.hovers_on_silence
    assert bebop2.config.command.rate_hz >= 10.0  # >= 2 messages per 0.2 s timeout
    assert not ardrone2.hovers_on_silence and not tum_sim.hovers_on_silence
    assert ardrone2.config.command.zero_twist_hovers
    assert all(a.config.command.rate_hz >= 20.0 for a in ALL)  # issue 7: commands at >= 20 Hz


# --- flying state ------------------------------------------------------------------------------------

@pytest.mark.parametrize("code, state", [(0, FlyingState.LANDED), (1, FlyingState.TAKING_OFF),
                                         (2, FlyingState.HOVERING), (3, FlyingState.FLYING),
                                         (4, FlyingState.LANDING), (5, FlyingState.EMERGENCY),
                                         (6, FlyingState.LANDED), (7, FlyingState.TAKING_OFF),
                                         (8, FlyingState.EMERGENCY), (99, FlyingState.UNKNOWN)])
def test_bebop2_flying_state_codes(code, state):
    assert bebop2.flying_state(code) is state


@pytest.mark.parametrize("code, state", [(0, FlyingState.UNKNOWN), (1, FlyingState.LANDED), (2, FlyingState.LANDED),
                                         (3, FlyingState.FLYING), (4, FlyingState.HOVERING), (5, FlyingState.LANDED),
                                         (6, FlyingState.TAKING_OFF), (7, FlyingState.FLYING),
                                         (8, FlyingState.LANDING), (9, FlyingState.FLYING)])
def test_ardrone2_navdata_state_codes(code, state):
    assert ardrone2.flying_state(code) is state


def test_tum_sim_uses_the_navdata_codes_it_publishes():
    assert [tum_sim.flying_state(c) for c in (2, 6, 3, 8)] == [FlyingState.LANDED, FlyingState.TAKING_OFF,
                                                               FlyingState.FLYING, FlyingState.LANDING]
    assert tum_sim.flying_state(0) is FlyingState.UNKNOWN


def test_canonical_codes_a_simulator_publishes():
    assert [bebop2.flying_state_code(s) for s in (FlyingState.LANDED, FlyingState.TAKING_OFF, FlyingState.HOVERING,
                                                  FlyingState.FLYING, FlyingState.LANDING)] == [0, 1, 2, 3, 4]
    assert [ardrone2.flying_state_code(s) for s in (FlyingState.LANDED, FlyingState.TAKING_OFF,
                                                    FlyingState.FLYING, FlyingState.LANDING)] == [1, 6, 3, 8]


def test_decodes_messages_by_their_field():
    class Navdata:
        state, batteryPercent = 4, 63.0

    class BebopBattery:
        percent = 88

    assert ardrone2.flying_state(Navdata()) is FlyingState.HOVERING
    assert ardrone2.battery_percent(Navdata()) == 63.0
    assert bebop2.battery_percent(BebopBattery()) == 88.0
    Navdata.batteryPercent = math.nan
    assert ardrone2.battery_percent(Navdata()) is None


# --- frames, cameras, photos ------------------------------------------------------------------------

def test_frames():
    assert (bebop2.frames.base, bebop2.frames.odom, bebop2.frames.camera) == ("base_link", "odom", "camera_optical")
    assert bebop2.frames.driver_publishes_odom_tf
    assert (ardrone2.frames.base, ardrone2.frames.camera) == ("ardrone_base_link", "ardrone_base_frontcam")
    assert (tum_sim.frames.base, tum_sim.frames.camera) == ("base_link", "ardrone_base_frontcam")
    for adapter in ALL:
        mount = adapter.camera_mount()
        assert mount.rotation.apply([0, 0, 1]) == pytest.approx([1, 0, 0], abs=1e-9), adapter.name
    assert bebop2.camera_mount().translation == pytest.approx([0.1, 0, 0])
    assert ardrone2.camera_mount().translation == pytest.approx([0.21, 0, 0])


def test_default_cameras():
    cam = bebop2.default_camera()
    assert (cam.width, cam.height) == (856, 480)
    assert (cam.fx, cam.fy, cam.cx, cam.cy) == pytest.approx((537.29, 527.00, 427.33, 240.23), abs=0.01)
    assert cam.distortion == pytest.approx((0.004974, -0.000130, -0.001212, 0.002192, 0.0))
    cam = ardrone2.default_camera()
    assert (cam.width, cam.height) == (640, 360) and cam.distortion[0] == pytest.approx(-0.526629, abs=1e-6)
    cam = tum_sim.default_camera()
    assert (cam.width, cam.height, cam.cx, cam.cy) == (640, 360, 320.5, 180.5)
    assert cam.fx == cam.fy == pytest.approx(374.67, abs=0.01) and not cam.is_distorted
    assert math.degrees(cam.horizontal_fov) == pytest.approx(81.0, abs=0.01)


def test_photo_mechanisms():
    assert bebop2.takes_onboard_photos
    assert not ardrone2.takes_onboard_photos and not tum_sim.takes_onboard_photos


# --- configuration errors ----------------------------------------------------------------------------

def bebop2_data():
    return read_yaml_mapping(config_path("drones", "bebop2.yaml"))


@pytest.mark.parametrize("edit, path", [
    (lambda d: d.update(speed=1), "drone.speed"),
    (lambda d: d["command"].update(max_tilt_deg="ten"), "drone.command.max_tilt_deg"),
    (lambda d: d["command"].update(max_tilt_deg=80.0), "drone.command.max_tilt_deg"),
    (lambda d: d["command"].update(rate_hz=5.0), "drone.command.rate_hz"),
    (lambda d: d["command"].pop("linear_drag"), "drone.command.linear_drag"),
    (lambda d: d["topics"].update(cmd_vel="bebop/cmd_vel"), "drone.topics.cmd_vel"),
    (lambda d: d["message_types"].pop("battery"), "drone.message_types.battery"),
    (lambda d: d["flying_state"]["codes"].update({"soaring": [9]}), "drone.flying_state.codes"),
    (lambda d: d["flying_state"]["codes"].update({"flying": [3, 2]}), "drone.flying_state.codes.flying"),
    (lambda d: d["flying_state"]["codes"].update({"landing": []}), "drone.flying_state.codes.landing"),
    (lambda d: d.update(adapter="mavic"), "drone.adapter"),
    (lambda d: d["camera"].update(fx=-5.0), "drone.camera.fx"),
    (lambda d: d["photo"].update(mechanism="selfie"), "drone.photo.mechanism"),
])
def test_bad_drone_configs_are_rejected_naming_the_key(edit, path):
    data = bebop2_data()
    edit(data)
    with pytest.raises(ConfigError) as err:
        adapter_from_mapping(data)
    assert err.value.path == path, str(err.value)


@pytest.mark.parametrize("name", ["bebop2", "ardrone2", "tum_sim", "sim"])
def test_drone_files_can_be_ros_parameters(name):
    """rosparam load fails on nulls and non-string keys (XML-RPC), so the files must hold neither."""
    def walk(value, path):
        assert value is not None, f"{name}.yaml: {path} is null"
        if isinstance(value, dict):
            for key, item in value.items():
                assert isinstance(key, str), f"{name}.yaml: {path}.{key} is not a string key"
                walk(item, f"{path}.{key}")
        elif isinstance(value, list):
            for i, item in enumerate(value):
                walk(item, f"{path}[{i}]")

    walk(read_yaml_mapping(config_path("drones", f"{name}.yaml")), name)


def test_unknown_drone_name():
    with pytest.raises(ConfigError, match="unknown drone 'mavic'"):
        load_adapter("mavic")


def test_the_hold_command_flies_the_tilt_the_hover_holds():
    """The command that, with the drone at rest, makes the adapter ask for the tilt it hovers at now;
    from a pose's roll and pitch, in a frame of another heading; zero for a velocity-commanded drone."""
    bebop = load_adapter("bebop2")
    pitch, roll_left = math.radians(6.0), math.radians(-3.0)
    hold = bebop.hold_command(pitch, roll_left)
    twist = bebop.command(hold, BodyVelocity(vx=0.0, vy=0.0))
    tilt = bebop.interpret(twist)
    assert tilt.pitch_forward == pytest.approx(pitch, abs=1e-6)
    assert tilt.roll_left == pytest.approx(roll_left, abs=1e-6)
    attitude = Transform.from_xyz_rpy([0.0, 0.0, 0.0], (-roll_left, pitch, 1.0))
    own = bebop.hold_command_from_pose(attitude)
    assert own == pytest.approx((math.cos(1.0) * hold.vx - math.sin(1.0) * hold.vy,
                                 math.sin(1.0) * hold.vx + math.cos(1.0) * hold.vy))
    assert bebop.hold_command_from_pose(attitude, yaw=0.0) == pytest.approx((hold.vx, hold.vy))
    assert bebop.hold_command(math.nan, math.radians(80.0)).vy == pytest.approx(
        bebop.hold_command(0.0, math.radians(bebop.config.command.max_tilt_deg)).vy)  # NaN: no tilt; at most the limit
    assert load_adapter("tum_sim").hold_command(pitch, roll_left) == BodyVelocity(vx=0.0, vy=0.0)
