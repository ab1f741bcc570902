"""Property-based tests (hypothesis) of what the nodes do with bad input (issue 9): images of any size,
encoding and step, empty or short data; NaN and infinite poses and detections; stamps going back;
malformed parameters. The property is always the same: the documented error type with a message, or
a valid result; never another exception, never a NaN passed on, never a motion command on a bad pose.

The nodes are thin around these functions (ros/images.py, detection, planning, control, schema), so
this is where their message handling is decided."""

import dataclasses
import math
import types

import numpy as np
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

from wind_turbine_inspection.control.executive import Executive, Inputs, State
from wind_turbine_inspection.control.gains import load_control_config
from wind_turbine_inspection.control.mission_config import load_mission_config
from wind_turbine_inspection.control.waypoint_controller import PoseEstimate
from wind_turbine_inspection.detection import Detection, TemporalFilter, TurbineDetector, load_detector_config
from wind_turbine_inspection.detection.config import detector_config_from_mapping
from wind_turbine_inspection.drones import FlyingState
from wind_turbine_inspection.geometry import PinholeCamera, Transform
from wind_turbine_inspection.planning.config import load_planning_config
from wind_turbine_inspection.planning.estimate import Observation, ObservationError, estimate_turbine
from wind_turbine_inspection.planning.plan_io import observation_from_dict, pose_from_dict
from wind_turbine_inspection.ros.images import ImageError, image_to_rgb
from wind_turbine_inspection.schema import ConfigError
from wind_turbine_inspection.sim.faults import FaultInjector, fault_plan_from_mapping

FAST = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
ENCODINGS = ["rgb8", "bgr8", "mono8", "bgra8", "rgba8", "mono16", "32FC1", "", "yuv422", "RGB8"]
NUMBERS = st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.integers(-10 ** 6, 10 ** 6))
ANY_VALUE = st.one_of(NUMBERS, st.text(max_size=5), st.none(), st.booleans(), st.lists(NUMBERS, max_size=4))


@st.composite
def image_messages(draw):
    """A sensor_msgs/Image-like object: consistent or not in size, step and data length."""
    width, height = draw(st.integers(-2, 40)), draw(st.integers(-2, 30))
    encoding = draw(st.sampled_from(ENCODINGS))
    channels = {"mono8": 1, "bgra8": 4, "rgba8": 4}.get(encoding.lower(), 3)
    step = draw(st.one_of(st.just(max(width, 0) * channels), st.integers(-5, 200)))
    length = draw(st.one_of(st.just(max(step, 0) * max(height, 0)), st.integers(0, 5000)))
    data = bytes(draw(st.binary(min_size=length, max_size=length)))
    return types.SimpleNamespace(width=width, height=height, encoding=encoding, step=step, data=data,
                                 is_bigendian=0)


@FAST
@given(image_messages())
def test_any_image_message_converts_or_is_refused_with_a_reason(msg):
    try:
        rgb = image_to_rgb(msg)
    except ImageError as err:
        assert str(err)
        return
    assert rgb.shape == (msg.height, msg.width, 3) and rgb.dtype == np.uint8


@FAST
@given(st.integers(1, 64), st.integers(1, 64), st.sampled_from([np.uint8, np.float32, np.int16]),
       st.sampled_from([1, 2, 3, 4]))
def test_the_detector_takes_any_array_without_crashing(height, width, dtype, channels):
    detector = TurbineDetector(load_detector_config("sim"))
    image = np.random.default_rng(height * width).integers(0, 255, (height, width, channels)).astype(dtype)
    try:
        detection = detector.detect(image)
    except ValueError as err:
        assert dtype is not np.uint8 or channels != 3, err
        return
    assert isinstance(detection, Detection)
    if detection.found:
        assert all(math.isfinite(v) for v in (*detection.hub_uv, *detection.blade_angles))


@FAST
@given(st.lists(st.tuples(st.floats(-1e3, 1e3), st.booleans()), min_size=1, max_size=30))
def test_the_temporal_filter_survives_stamps_in_any_order(stamps):
    f = TemporalFilter()
    good = Detection(True, (100.0, 80.0), (1.0, 3.0, 5.0), (50.0, 50.0, 50.0), 0.9, "t")
    for stamp, seen in stamps:
        out = f.update(good if seen else Detection.not_found("t"), stamp)
        if out.found:
            assert all(math.isfinite(v) for v in (*out.hub_uv, *out.blade_angles))


@FAST
@given(st.dictionaries(st.sampled_from(["segmentation", "lines", "grouping", "hub", "junk", "work_width"]),
                       st.one_of(ANY_VALUE, st.dictionaries(st.text(max_size=8), ANY_VALUE, max_size=3)),
                       max_size=3))
def test_malformed_detector_configurations_raise_config_error(mapping):
    try:
        detector_config_from_mapping(mapping)
    except ConfigError as err:
        assert str(err)


@FAST
@given(st.dictionaries(st.sampled_from(["hub_u", "hub_v", "blade_angles_deg", "blade_lengths_px", "x"]), ANY_VALUE,
                       max_size=5),
       st.dictionaries(st.sampled_from(["position", "orientation"]), st.lists(NUMBERS, max_size=5), max_size=2))
def test_planner_inputs_are_refused_with_a_reason_or_planned(detection, pose):
    camera = PinholeCamera(fx=500.0, fy=500.0, cx=320.0, cy=180.0, width=640, height=360)
    try:
        observation = observation_from_dict(detection)
        map_from_camera = pose_from_dict(pose)
        turbine = estimate_turbine(observation, camera, map_from_camera, load_planning_config())
    except (ConfigError, ObservationError) as err:
        assert str(err)
        return
    assert np.all(np.isfinite(turbine.hub))


@FAST
@given(st.tuples(NUMBERS, NUMBERS, NUMBERS), NUMBERS)
def test_a_nan_or_infinite_pose_never_flies_the_drone(position, yaw):
    position = tuple(float(v) for v in position)
    yaw = float(yaw)
    if all(math.isfinite(v) for v in (*position, yaw)):
        position = (math.nan, *position[1:])  # the property is about bad poses
    ex = Executive(load_mission_config(), load_control_config(), auto_start=True)
    now, out = 0.0, None
    ok_pose = PoseEstimate((0.0, 0.0, 1.0), 0.0, 0.0)
    for _ in range(10):  # airborne and climbing on a good pose
        now += 0.05
        out = ex.step(Inputs(now, FlyingState.HOVERING if now > 0.1 else FlyingState.LANDED, 0.0,
                             PoseEstimate(ok_pose.position, 0.0, now)))
    for _ in range(5):
        now += 0.05
        out = ex.step(Inputs(now, FlyingState.HOVERING, 0.0, PoseEstimate(position, yaw, now)))
        assert out.state in (State.HOLD, State.LAND, State.DONE), out.state
        if out.command is not None:
            assert (out.command.vx, out.command.vy, out.command.vz, out.command.yaw_rate) == (0.0, 0.0, 0.0, 0.0)


@FAST
@given(st.lists(st.fixed_dictionaries({"kind": st.sampled_from(["frame_drop", "brightness", "image_noise",
                                                                 "camera_dropout", "cmd_delay", "battery", "x"]),
                                       "value": NUMBERS, "start_s": NUMBERS}), max_size=3))
@example(faults=[{"kind": "image_noise", "value": -0.0, "start_s": 0.0}])  # numpy refused a scale of -0.0
def test_fault_plans_are_checked_and_the_injector_keeps_images_valid(faults):
    try:
        plan = fault_plan_from_mapping({"faults": faults})
    except ConfigError as err:
        assert str(err)
        return
    injector = FaultInjector(plan, seed=1)
    image = np.full((12, 16, 3), 128, np.uint8)
    for t in (0.0, 10.0, 1e6):
        out = injector.corrupt(image, t)
        assert out.shape == image.shape and out.dtype == np.uint8
        assert 0.0 <= injector.cmd_delay(t) <= 5.0
        assert 0.0 <= injector.battery(t, 80.0) <= 100.0


def test_a_transform_with_nan_is_refused_by_the_pose_reader():
    for bad in ({"position": [0, 0, float("nan")], "orientation": [0, 0, 0, 1]},
                {"position": [0, 0], "orientation": [0, 0, 0, 1]}, {"orientation": [0, 0, 0, 1]}):
        try:
            pose_from_dict(bad)
        except ConfigError:
            continue
        raise AssertionError(f"accepted {bad}")
    assert isinstance(pose_from_dict({"position": [0, 0, 1], "orientation": [0, 0, 0, 1]}), Transform)
    assert Observation((1.0, 2.0), (0.0, 2.0, 4.0)).blade_angles == (0.0, 2.0, 4.0)


ANY_FLOAT = st.floats(allow_nan=True, allow_infinity=True)


@FAST
@given(st.tuples(ANY_FLOAT, ANY_FLOAT, ANY_FLOAT, ANY_FLOAT), st.tuples(ANY_FLOAT, ANY_FLOAT, ANY_FLOAT), ANY_FLOAT)
def test_the_adapter_layer_limits_any_command_whatever_the_controller_asks(velocity, position, yaw):
    """The safety filter and every drone's command mapping: finite, within the limits, NaN means hover."""
    from wind_turbine_inspection.drones import BodyVelocity, load_adapter
    from wind_turbine_inspection.drones.safety_filter import SafetyFilter, load_safety_limits

    limits = load_safety_limits()
    cmd = BodyVelocity(*velocity)
    safe, _ = SafetyFilter(limits, (0.0, 0.0), 0.0).filter(cmd, position, yaw)
    assert safe.is_finite()
    assert math.hypot(safe.vx, safe.vy) <= limits.max_horizontal_speed + 1e-9
    assert abs(safe.vz) <= limits.max_vertical_speed + 1e-9
    assert abs(safe.yaw_rate) <= math.radians(limits.max_yaw_rate_deg) + 1e-9
    for drone in ("bebop2", "ardrone2", "tum_sim"):
        adapter = load_adapter(drone)
        twist = adapter.command(cmd)
        values = (twist.linear_x, twist.linear_y, twist.linear_z, twist.angular_z)
        assert all(math.isfinite(v) for v in values)
        if not cmd.is_finite():
            assert twist.is_zero(), f"{drone}: a NaN command must hover"
        setpoint = adapter.interpret(twist)  # what the simulator's airframe makes of it
        assert all(math.isfinite(v) for v in dataclasses.astuple(setpoint))


@FAST
@given(st.tuples(ANY_FLOAT, ANY_FLOAT, ANY_FLOAT, ANY_FLOAT))
def test_the_simulated_drone_survives_any_twist(values):
    """sim_node hands every cmd_vel to the airframe: a malformed one must not put NaN into the flight."""
    from wind_turbine_inspection.drones import load_adapter
    from wind_turbine_inspection.drones.commands import TwistCommand
    from wind_turbine_inspection.sim.scenario import load_scenario
    from wind_turbine_inspection.sim.sim_config import load_sim_config
    from wind_turbine_inspection.sim.simulator import Simulator

    adapter = load_adapter("bebop2")
    sim = Simulator(load_scenario("paper_sim"), adapter, load_sim_config(), interface="bebop2")
    sim.quadrotor.takeoff(0.0)
    for _ in range(400):
        sim.step()
    sim.quadrotor.receive(TwistCommand(*values), sim.time)
    for _ in range(200):
        sim.step()
    assert np.all(np.isfinite(sim.state.position)) and np.all(np.isfinite(sim.state.velocity))


@FAST
@given(st.sampled_from(["constant", "init_only", "scene"]), st.booleans(), st.one_of(st.none(), ANY_FLOAT),
       st.booleans(), st.integers(8, 40), st.integers(8, 30))
def test_synthetic_depth_from_any_altitude_and_image(mode, initialised, height, live, width, height_px):
    """The depth node's core: a NaN, negative or missing altitude and odd image sizes give a clear
    ValueError or a depth image of the camera's size, never an infinite or negative depth."""
    from wind_turbine_inspection.depth import DepthContext, load_synthetic_depth_config, make_strategy

    camera = PinholeCamera(fx=30.0, fy=30.0, cx=20.0, cy=15.0, width=40, height=30)
    rgb = np.full((height_px, width, 3), 200, np.uint8)
    strategy = make_strategy(mode, load_synthetic_depth_config())
    try:
        context = DepthContext(initialised=initialised, camera_height=height, height_is_live=live)
        depth = strategy.depth_for(rgb, camera, context)
    except ValueError as err:
        assert str(err)
        return
    assert depth.shape == (30, 40) and depth.dtype == np.float32
    finite = depth[np.isfinite(depth)]
    assert not np.isinf(depth).any() and np.all(finite > 0.0)
