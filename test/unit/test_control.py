"""The controllers and the waypoint state machine on the simulated quadrotor: step responses converge
in a stated time with bounded overshoot, saturation and anti-windup behave, gains are validated."""

import collections
import dataclasses
import math

import numpy as np
import pytest

from wind_turbine_inspection.control.controllers import PIState, VectorPIState, p_control, pi_control, pi_control_2d
from wind_turbine_inspection.control.gains import ControlConfig, PGains, PIGains, load_control_config
from wind_turbine_inspection.control.odometry_agreement import OdometryAgreement
from wind_turbine_inspection.control.waypoint_controller import Phase, PoseEstimate, Target, WaypointController
from wind_turbine_inspection.control.wind_load import WindLoad
from wind_turbine_inspection.drones import BodyVelocity, FlyingState, load_adapter
from wind_turbine_inspection.geometry import Transform
from wind_turbine_inspection.paths import config_path
from wind_turbine_inspection.schema import ConfigError, from_mapping, read_yaml_mapping
from wind_turbine_inspection.sim.quadrotor import Quadrotor
from wind_turbine_inspection.sim.sim_config import AirframeConfig

CONFIG = load_control_config()
DT = 0.005
CALM = np.zeros(3)


def test_p_saturates():
    gains = PGains(kp=2.0, limit=0.5)
    assert p_control(0.1, gains) == pytest.approx(0.2)
    assert p_control(10.0, gains) == 0.5 and p_control(-10.0, gains) == -0.5


def test_pi_integrates_and_its_integral_is_bounded():
    gains = PIGains(kp=1.0, ki=0.5, limit=1.0, integral_limit=0.2)
    state = PIState()
    for _ in range(100):
        out, state = pi_control(0.1, state, gains, 0.1)
    assert out == pytest.approx(0.1 + 0.2)  # the integral term stops at its limit
    assert gains.ki * state.integral == pytest.approx(0.2)


def test_pi_does_not_wind_up_while_saturated():
    gains = PIGains(kp=1.0, ki=1.0, limit=0.5, integral_limit=0.5)
    state = PIState()
    for _ in range(50):
        out, state = pi_control(2.0, state, gains, 0.1)  # saturated all along
    assert out == 0.5 and state.integral == 0.0
    out, state = pi_control(-0.1, state, gains, 0.1)  # the error reverses: the output follows at once
    assert out < 0


def test_pi_ignores_non_finite_errors():
    out, state = pi_control(math.nan, PIState(0.3), PIGains(1.0, 1.0, 1.0, 1.0), 0.1)
    assert out == 0.0 and state.integral == 0.3
    out2, state2 = pi_control_2d(np.array([math.inf, 0.0]), VectorPIState(), PIGains(1.0, 1.0, 1.0, 1.0), 0.1)
    assert np.all(out2 == 0.0)


def test_2d_pi_keeps_the_direction_when_saturated():
    out, _ = pi_control_2d(np.array([3.0, 4.0]), VectorPIState(), PIGains(1.0, 0.0, 0.5, 0.0), 0.1)
    assert np.linalg.norm(out) == pytest.approx(0.5) and out[0] / out[1] == pytest.approx(0.75)


@pytest.mark.parametrize("edit, path", [
    (lambda d: d["altitude"].update(kp=-1.0), "altitude.kp"),
    (lambda d: d["yaw"].pop("ki"), "yaw.ki"),
    (lambda d: d["horizontal"].update(ki=-0.1), "horizontal.ki"),
    (lambda d: d["horizontal"].update(integral_limit=5.0), "horizontal.integral_limit"),
    (lambda d: d.update(rate_hz=5.0), "rate_hz"),
    (lambda d: d["thresholds"].update(yaw_deg=0.0), "thresholds.yaw_deg"),
    (lambda d: d.update(gain=1.0), "gain"),
])
def test_bad_gains_are_rejected_naming_them(edit, path):
    data = read_yaml_mapping(config_path("control.yaml"))
    edit(data)
    with pytest.raises(ConfigError) as err:
        from_mapping(ControlConfig, data)
    assert err.value.path == path


def hovering(name="bebop2", yaw=0.0):
    quad = Quadrotor(load_adapter(name), AirframeConfig(), Transform.from_xyz_yaw([0.0, 0.0, 0.0], yaw))
    quad.takeoff(0.0)
    t = 0.0
    while quad.state.flying_state is not FlyingState.HOVERING:
        t += DT
        quad.step(DT, t, np.zeros(3))
    return quad, t


class NodeView:
    """What the mission node sees and does, for `fly_to`: the pose every `pose_period` s and `pose_lag`
    s old (a SLAM), the velocity differentiated from it (the node's smoothing), and each command
    reaching the drone `delay` s late."""

    def __init__(self, delay: float, pose_period: float = 0.1, pose_lag: float = 0.1):
        self.delay, self.pose_period, self.pose_lag = delay, pose_period, pose_lag
        self.history = collections.deque()
        self.held, self.last, self.velocity, self.next_pose = None, None, np.zeros(3), -math.inf

    def record(self, t, position):
        self.history.append((t, position.copy()))
        while self.history[0][0] < t - 1.0:
            self.history.popleft()

    def sample(self, state, t):
        """(pose, world velocity) the node has at t."""
        if self.held is None or t >= self.next_pose - 1e-9:
            old = [h for h in self.history if h[0] <= t - self.pose_lag]
            self.held = (t - self.pose_lag, old[-1][1] if old else state.position.copy())
            self.next_pose = t + self.pose_period
            if self.last is not None and self.held[0] > self.last[0]:
                raw = (self.held[1] - self.last[1]) / (self.held[0] - self.last[0])
                self.velocity = 0.7 * self.velocity + 0.3 * raw
            self.last = self.held
        return PoseEstimate(tuple(self.held[1]), state.yaw, self.held[0]), self.velocity


def fly_to(quad, t, target, seconds, period=1.0 / CONFIG.rate_hz, wind=CALM, node=None, preload=False):
    """Closed loop at the control rate; returns the time it settled, the trace of positions and yaws,
    and the phases. Without `node` (a NodeView) the controller sees the true pose and velocity and its
    command reaches the drone at once. `preload`: the wind estimate starts from the drone's tilt, as the
    executive does when it takes over from the autopilot's hover."""
    controller = WaypointController(CONFIG)
    if preload:
        controller.preload_wind(quad.adapter.hold_command_from_pose(quad.state.pose()))
    adapter = quad.adapter
    trace, phases, settled = [], [], None
    queue = collections.deque()
    next_control = t
    end = t + seconds
    while t < end:
        if t >= next_control - 1e-9:
            s = quad.state
            pose, velocity = (PoseEstimate(tuple(s.position), s.yaw, t), s.velocity) if node is None \
                else node.sample(s, t)
            command, phase, errors = controller.step(pose, target, t, period)
            body = s.level_pose().rotation.inv().apply(velocity)
            late = 0.0 if node is None else node.delay
            queue.append((t + late, adapter.command(command, BodyVelocity(vx=body[0], vy=body[1]))))
            phases.append(phase)
            if phase is Phase.SETTLED and settled is None:
                settled = t
            next_control += period
        while queue and queue[0][0] <= t + 1e-9:
            quad.receive(queue.popleft()[1], t)
        t += DT
        quad.step(DT, t, wind(t) if callable(wind) else wind)
        if node is not None:
            node.record(t, quad.state.position)
        trace.append((t, *quad.state.position, quad.state.yaw))
    return settled, np.array(trace), phases


@pytest.mark.parametrize("name", ["bebop2", "ardrone2", "tum_sim"])
def test_a_2_m_step_settles_within_20_s_with_little_overshoot(name):
    quad, t = hovering(name)
    start = quad.state.position.copy()
    target = Target((start[0] + 2.0, start[1], start[2]), 0.0)
    settled, trace, phases = fly_to(quad, t, target, 30.0)
    assert settled is not None and settled - t < 20.0, f"{name}: not settled in 20 s"
    overshoot = trace[:, 1].max() - target.position[0]
    assert overshoot < 0.3, f"{name}: overshoot {overshoot:.2f} m"
    assert abs(trace[-1, 1] - target.position[0]) < CONFIG.thresholds.horizontal


def test_phases_come_in_the_papers_order():
    quad, t = hovering()
    start = quad.state.position.copy()
    target = Target((start[0] + 1.0, start[1] - 1.0, start[2] + 1.0), math.radians(45.0))
    settled, trace, phases = fly_to(quad, t, target, 40.0)
    assert settled is not None
    firsts = [phases.index(p) for p in (Phase.ALTITUDE, Phase.ROTATION, Phase.TRANSLATION, Phase.SETTLED)]
    assert firsts == sorted(firsts)
    # altitude reached before the drone moves sideways much
    at_rotation = firsts[1]
    assert abs(trace[at_rotation * 10, 3] - target.position[2]) < 0.15
    assert abs(trace[-1, 4] - target.yaw) < math.radians(CONFIG.thresholds.yaw_deg)


def test_yaw_step_converges_with_bounded_overshoot():
    quad, t = hovering()
    p = quad.state.position.copy()
    target = Target(tuple(p), math.radians(90.0))
    settled, trace, _ = fly_to(quad, t, target, 20.0)
    assert settled is not None and settled - t < 10.0
    assert np.degrees(trace[:, 4].max()) < 90.0 + 5.0


def test_wind_is_rejected_by_the_integrator():
    quad, t = hovering()
    p = quad.state.position.copy()
    target = Target(tuple(p), 0.0)
    wind = np.array([0.0, 1.5, 0.0])
    settled, trace, _ = fly_to(quad, t, target, 40.0, wind=wind)
    assert abs(trace[-1, 2] - p[1]) < CONFIG.thresholds.horizontal  # held its place against 1.5 m/s


@pytest.mark.parametrize("name", ["bebop2", "ardrone2"])
def test_the_tilt_load_of_a_hovering_drone_is_the_wind_over_its_top_speed(name):
    """DroneAdapter.tilt_load: the share of the tilt limit flown; hovering in a steady wind (the
    autopilot's hold, no speed over the ground) that is the wind over the speed the tilt limit flies."""
    quad, t = hovering(name, yaw=0.7)
    wind = np.array([2.0, -1.0, 0.0])  # 2 m/s along x, 1 m/s across
    for _ in range(int(10.0 / DT)):
        t += DT
        quad.step(DT, t, wind)
    load = quad.adapter.tilt_load(quad.state.pose())
    c, s = math.cos(0.7), math.sin(0.7)
    along, across = c * wind[0] + s * wind[1], -s * wind[0] + c * wind[1]
    assert load == pytest.approx(max(abs(along), abs(across)) / quad.adapter.max_horizontal_speed, rel=0.02)
    assert quad.adapter.tilt_load(Transform.from_xyz_rpy([0, 0, 0], [0.0, -math.radians(30), 0.0])) > 1.0
    assert load_adapter("tum_sim").tilt_load(quad.state.pose()) is None  # its own autopilot's limit


def test_the_wind_load_tells_a_gusty_wind_near_the_limit_and_a_saturation():
    load = WindLoad(window=10.0, saturation=0.97)
    assert load.verdict(0.9, 5.0) is None  # nothing known: no verdict
    for k in range(200):  # 20 s at 10 Hz, mean 0.7 +-0.15: mean + 2 sd = 1.0
        load.add(0.1 * k, 0.7 + 0.15 * math.copysign(1.0, math.sin(k)))
    mean, sd, span = load.statistics()
    assert mean == pytest.approx(0.7, abs=0.02) and sd == pytest.approx(0.15, abs=0.01)
    assert span == pytest.approx(10.0, abs=0.15)
    assert "holding took 70 %" in load.verdict(0.9, 5.0) and load.verdict(1.05, 5.0) is None
    assert load.verdict(0.9, 15.0) is None  # a window shorter than asked for cannot tell
    assert load.saturated_for(20.0) == 0.0
    for k in range(11):
        load.add(20.0 + 0.1 * k, 1.0)
    assert load.saturated_for(21.0) == pytest.approx(1.0)
    load.add(21.1, None)  # the tilt unknown: the run ends
    assert load.saturated_for(21.1) == 0.0


def test_a_view_target_settles_within_its_looser_tolerance():
    """The detection view (Target.tolerance 2): a drone held 0.25 m off it settles there in a few
    seconds; a photo waypoint (tolerance 1) does not, until its patience widens the thresholds."""
    for tolerance, settles in ((2.0, True), (1.0, False)):
        controller = WaypointController(CONFIG)
        target = Target((0.0, 0.0, 5.0), 0.0, tolerance=tolerance)
        pose = PoseEstimate((0.25, 0.0, 5.0 - 0.15), 0.0, 0.0)  # 0.25 m across, 0.15 m low
        phases = [controller.step(dataclasses.replace(pose, stamp=0.05 * k), target, 0.05 * k, 0.05)[1]
                  for k in range(200)]
        assert (Phase.SETTLED in phases) is settles, tolerance


def test_flying_direct_uses_the_full_limit_and_keeps_the_wind_estimate():
    """BACK_OFF's controller: 3 m from the goal it asks for 1.8 m/s (the waypoint FSM cruises at 0.5),
    and far from the goal it does not wind the wind estimate up."""
    controller = WaypointController(CONFIG)
    controller.preload_wind((0.6, 0.0))
    pose, goal = PoseEstimate((0.0, 0.0, 5.0), 0.0, 0.0), Target((-3.0, 0.0, 5.0), 0.0)
    command, errors = controller.fly_direct(pose, goal, 0.05)
    assert errors.horizontal == pytest.approx(3.0)
    assert command.vx == pytest.approx(-CONFIG.horizontal.kp * 3.0 + 0.6) and abs(command.vy) < 1e-9
    for _ in range(100):
        controller.fly_direct(pose, goal, 0.05)
    assert controller.wind_command == pytest.approx([0.6, 0.0])
    cruise, _, _ = WaypointController(CONFIG).step(pose, goal, 0.0, 0.05)
    assert math.hypot(cruise.vx, cruise.vy) <= CONFIG.horizontal.p_limit + 1e-9


@pytest.mark.parametrize("name", ["bebop2", "ardrone2"])
def test_taking_over_from_the_hover_in_a_strong_wind_starts_from_its_tilt(name):
    """A bench mission (random:12, 2.8 m/s) aborted 4 s into the climb, blown 1.5 m off: the autopilot's
    hover had held the drone tilted against the wind, the controller took over with a zero wind
    estimate and the integral needed 10-20 s to learn it. Starting it from the hover's tilt
    (DroneAdapter.hold_command) keeps the climb on its line."""
    wind = np.array([2.0, -2.0, 0.0])  # 2.8 m/s, diagonal to the heading
    drifts = {}
    for preload in (False, True):
        quad, t = hovering(name, yaw=0.4)
        end = t + 5.0
        while t < end:  # the autopilot's hover holds the drone against the wind
            t += DT
            quad.step(DT, t, wind)
        assert math.hypot(quad.state.pitch_forward, quad.state.roll_left) > math.radians(5.0)
        start = quad.state.position.copy()
        target = Target((start[0], start[1], start[2] + 4.0), quad.state.yaw)
        settled, trace, _ = fly_to(quad, t, target, 20.0, wind=wind, preload=preload)
        drifts[preload] = float(np.linalg.norm(trace[:, 1:3] - start[:2], axis=1).max())
        assert settled is not None or not preload, name
    assert drifts[False] > 1.0, drifts  # the hazard is real
    assert drifts[True] < 0.3, drifts


@pytest.mark.parametrize("name", ["bebop2", "ardrone2", "tum_sim"])
def test_backing_off_in_a_wind_towards_the_rotor_moves_away_from_it(name):
    """BACK_OFF flies open loop (no pose needed): backwards plus the wind the controller had learnt
    (executive.back_off_command). With the plain backwards command a tilt-commanded drone in 2.8 m/s
    towards the rotor moved 1.7 m towards it in 4 s (bench mission random:2, 0.12 m from a blade)."""
    from wind_turbine_inspection.control.executive import back_off_command
    wind = np.array([2.8, 0.0, 0.0])  # the drone faces +x, the rotor ahead: the wind blows it there
    moved = {}
    for with_wind in (False, True):
        quad, t = hovering(name)
        start = quad.state.position.copy()
        fly_to(quad, t, Target(tuple(start), 0.0), 40.0, wind=wind, preload=True)  # holds, the wind learnt
        controller = WaypointController(CONFIG)  # the wind the position controller learnt, as fly_to's
        controller.preload_wind(quad.adapter.hold_command_from_pose(quad.state.pose()))
        t, x0 = t + 40.0, quad.state.position[0]
        command = back_off_command(0.5, controller.wind_command if with_wind else (0.0, 0.0), quad.state.yaw)
        end = t + 4.0
        while t < end:
            s = quad.state
            body = s.level_pose().rotation.inv().apply(s.velocity)
            quad.receive(quad.adapter.command(command, BodyVelocity(vx=body[0], vy=body[1])), t)
            t += DT
            quad.step(DT, t, wind)
        moved[with_wind] = float(quad.state.position[0] - x0)
    assert moved[True] < -1.2, moved  # backwards, about 0.5 m/s for 4 s, less the lag
    if name != "tum_sim":  # tum_simulator's own velocity loop holds against the wind either way
        assert moved[False] > 0.0, moved


def test_the_wind_preload_is_bounded_and_ignores_nonsense():
    controller = WaypointController(CONFIG)
    controller.preload_wind((math.nan, 1.0))
    pose = PoseEstimate((0.0, 0.0, 5.0), 0.0, 0.0)
    command, _, _ = controller.step(pose, Target((0.0, 0.0, 5.0), 0.0), 0.0, 0.05)
    assert command.vx == pytest.approx(0.0) and command.vy == pytest.approx(0.0)
    controller.preload_wind((50.0, 0.0))
    command, _, _ = controller.step(pose, Target((0.0, 0.0, 5.0), 0.0), 0.05, 0.05)
    assert command.vx == pytest.approx(CONFIG.horizontal.integral_limit, rel=0.01)


def gusty(mean, std, time_constant=2.0, seed=2):
    """A wind of `mean` (m/s, world) with first-order gusts of `std` per horizontal axis (as the simulator's)."""
    rng = np.random.default_rng(seed)
    state = {"t": 0.0, "gust": np.zeros(3)}

    def wind(t):
        dt = t - state["t"]
        if dt > 0:
            a = math.exp(-dt / time_constant)
            state["gust"][:2] = a * state["gust"][:2] + std * math.sqrt(1 - a * a) * rng.normal(size=2)
            state["t"] = t
        return np.asarray(mean, float) + state["gust"]
    return wind


def test_a_waypoint_settles_in_gusty_wind():
    """1.5 m/s with gusts of 0.8 m/s: single samples leave the 15 cm threshold now and then; the
    settle test on the errors' means still ends (one on every sample waited for ever in a bench run)."""
    quad, t = hovering()
    start = quad.state.position.copy()
    target = Target((start[0] + 2.0, start[1], start[2]), 0.0)
    settled, trace, _ = fly_to(quad, t, target, 60.0, wind=gusty([0.0, 1.5, 0.0], 0.8, seed=2))
    assert settled is not None and settled - t < 40.0
    after = trace[trace[:, 0] >= settled]
    error = np.hypot(after[0, 1] - target.position[0], after[0, 2] - target.position[1])
    assert error < 2 * CONFIG.thresholds.horizontal  # the patience's widest


def test_a_waypoint_settles_with_the_present_error_inside_the_threshold():
    """A mean inside the threshold over the settle time is not enough: the photo is taken on
    settling, and a drone still 0.27 m off a 0.2 m threshold took one there (CI)."""
    controller = WaypointController(CONFIG)
    target = Target((0.0, 0.0, 5.0), 0.0)
    threshold = CONFIG.thresholds.horizontal
    phases = []
    for k in range(int(3.0 / 0.05)):  # swinging about a point inside: the mean inside, some samples not
        x = (0.9 * threshold) * math.sin(2 * math.pi * 0.05 * k / 0.8) + 0.6 * threshold
        _, phase, errors = controller.step(PoseEstimate((x, 0.0, 5.0), 0.0, 0.05 * k), target, 0.05 * k, 0.05)
        phases.append((phase, errors.horizontal))
    settled = [h for p, h in phases if p is Phase.SETTLED]
    assert settled, "never settled"
    first = next(h for p, h in phases if p is Phase.SETTLED)
    assert first < threshold


def test_a_leg_into_a_wind_stronger_than_the_cruise_command():
    """2 m/s against a 5 m leg: the cruise command alone loses (a bench mission drifted away for ever);
    without headway the integral grows until the drone gets there."""
    quad, t = hovering()
    start = quad.state.position.copy()
    target = Target((start[0] + 5.0, start[1], start[2]), 0.0)
    settled, trace, _ = fly_to(quad, t, target, 90.0, wind=np.array([-2.0, 0.0, 0.0]))
    assert settled is not None, f"ended {trace[-1, 1] - target.position[0]:+.2f} m from the target"
    assert trace[:, 1].min() > start[0] - 1.0  # not blown back far first


def test_the_wind_estimate_outlives_the_waypoint():
    """The integral that holds the drone against the wind is kept when the next waypoint starts."""
    controller = WaypointController(CONFIG)
    pose = PoseEstimate((0.0, 0.0, 5.0), 0.0, 0.0)
    for k in range(200):  # 10 s pushed 0.3 m off its station
        controller.step(pose, Target((0.3, 0.0, 5.0), 0.0), 0.05 * k, 0.05)
    learned = controller._xy_state.integral.copy()
    assert learned[0] > 0.5
    controller.reset()
    assert np.allclose(controller._xy_state.integral, learned)


def test_a_drone_passing_through_the_waypoint_has_not_settled():
    """Every sample of a pass at 0.25 m/s is within 15 cm for over a second, but the drone moves on:
    settling there sent it into the next leg with 0.4 m/s to brake (a bench mission overshot 1.4 m)."""
    controller = WaypointController(CONFIG)
    target = Target((0.0, 0.0, 5.0), 0.0)
    phases = []
    for k in range(int(2.4 / 0.05)):
        x = -0.3 + 0.25 * 0.05 * k
        _, phase, _ = controller.step(PoseEstimate((x, 0.0, 5.0), 0.0, 0.05 * k), target, 0.05 * k, 0.05)
        phases.append(phase)
    assert Phase.TRANSLATION in phases and Phase.SETTLED not in phases
    for k in range(48, 48 + 30):  # then it stops at 0.05 m: settled after the settle time
        _, phase, _ = controller.step(PoseEstimate((0.05, 0.0, 5.0), 0.0, 0.05 * k), target, 0.05 * k, 0.05)
    assert phase is Phase.SETTLED


def test_a_cross_wind_does_not_carry_the_drone_off_a_long_leg():
    """10 m with 2 m/s across it: the cross-track error gets its share of the cruise command (with
    the plain error the cruise towards a far target hardly corrected it: 1.5 m off, a bench abort)."""
    quad, t = hovering()
    start = quad.state.position.copy()
    target = Target((start[0] + 10.0, start[1], start[2]), 0.0)
    settled, trace, _ = fly_to(quad, t, target, 90.0, wind=np.array([0.0, 2.0, 0.0]))
    assert settled is not None
    assert np.abs(trace[:, 2] - start[1]).max() < 1.0  # the wind starts at once; the old controller: 5.6 m


def test_a_late_command_and_a_lagging_pose_do_not_set_the_drone_swinging():
    """cmd_vel 0.3 s late, the pose at 10 Hz and 0.1 s old, in paper_sim's wind: with horizontal kp
    1.0 the climb swung +-0.7 m and never settled (the fault bench's mission timed out in CLIMB)."""
    quad, t = hovering()
    start = quad.state.position.copy()
    target = Target((start[0], start[1], start[2] + 6.0), 0.0)
    settled, trace, _ = fly_to(quad, t, target, 60.0, wind=gusty([0.0, 0.5, 0.0], 0.2, seed=3),
                               node=NodeView(delay=0.3))
    assert settled is not None and settled - t < 30.0
    late = trace[trace[:, 0] > trace[-1, 0] - 20.0]
    swing = np.hypot(late[:, 1] - target.position[0], late[:, 2] - target.position[1]).max()
    assert swing < 0.4, f"swinging {swing:.2f} m about the target"


def test_the_odometry_agreement_tells_a_frozen_slam_from_a_drifting_odometry():
    """The SLAM's map -> odom moves as fast as the drone when the SLAM's pose freezes; the odometry's
    own drift (a few cm/s, a slow yaw error) moves it slowly."""
    check = OdometryAgreement(window=3.0, max_disagreement=2.0, max_vertical=1.0)
    # healthy: the correction creeps (2 cm/s and 1 deg/min) while the drone flies 0.5 m/s for 20 s,
    # and swings by +-0.5 m across (the yaw's corrections, 10 m from the odometry's origin)
    for k in range(200):
        t = 0.1 * k
        correction = Transform.from_xyz_yaw([0.02 * t, 0.5 * math.sin(t), 0.0], math.radians(t / 60.0))
        assert check.update(t, correction, (0.5 * t, 2.0, 6.0)) is None, t
    # frozen: the SLAM's pose stands still at p while the odometry sees the drone climb at 0.5 m/s, so
    # the correction map -> odom = p - odom moves down as fast as the drone rises
    check.reset()
    verdicts = []
    for k in range(60):
        t = 20.0 + 0.1 * k
        odom = np.array([10.0, 2.0, 6.0 + 0.5 * (t - 20.0)])
        correction = Transform.from_xyz_yaw(np.array([10.0, 2.0, 6.0]) - odom, 0.0)
        verdicts.append(check.update(t, correction, odom))
    assert all(v is None for v in verdicts[:30])  # under a window known: it cannot tell yet
    assert verdicts[-1] is not None and "0.0 m across and 1.5 m in height over 3.0 s" in verdicts[-1]
    assert check.update(math.nan, Transform.identity(), (0.0, 0.0, 0.0)) is None  # bad input: no verdict
    assert check.update(1.0, Transform.identity(), (0.0, 0.0, 0.0)) is None  # the clock went back: start over
    assert check.largest[1] == pytest.approx(1.5, abs=0.06) and check.largest[0] < 1.1
    check.reset()  # frozen while the drone is carried across at 1 m/s: 3 m in 3 s
    for k in range(40):
        t = 30.0 + 0.1 * k
        odom = np.array([10.0 + (t - 30.0), 2.0, 6.0])
        verdict = check.update(t, Transform.from_xyz_yaw(np.array([10.0, 2.0, 6.0]) - odom, 0.0), odom)
    assert verdict is not None and "3.0 m across and 0.0 m in height" in verdict
