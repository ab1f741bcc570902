"""The mission executive's state machine with a fake clock: every transition, every timeout, HOLD on
lost tracking and back, and the safe outcomes (land, emergency)."""

import dataclasses
import math

import pytest

from wind_turbine_inspection.control.executive import Action, DetectionResult, Executive, Inputs, State
from wind_turbine_inspection.control.gains import load_control_config
from wind_turbine_inspection.control.gusts import standoff_margin
from wind_turbine_inspection.control.mission_config import MissionConfig, load_mission_config
from wind_turbine_inspection.control.waypoint_controller import PoseEstimate
from wind_turbine_inspection.drones import FlyingState
from wind_turbine_inspection.planning.plan import PlannedWaypoint, WaypointKind
from wind_turbine_inspection.schema import ConfigError, from_mapping

DT = 0.05
GROUND = (0.0, 0.0, 0.0)
DETECTED = DetectionResult(True, (428.0, 240.0), (1.57, 3.66, 5.76))
PLAN = (PlannedWaypoint((7.0, 0.0, 6.0), math.pi, WaypointKind.HUB, -1, True),
        PlannedWaypoint((7.0, 0.0, 7.75), math.pi, WaypointKind.BLADE_MID, 0, True),
        PlannedWaypoint((7.0, 0.0, 9.5), math.pi, WaypointKind.BLADE_TIP, 0, True),
        PlannedWaypoint((7.0, 0.0, 6.0), math.pi, WaypointKind.HUB, 0, False),
        PlannedWaypoint((0.0, 0.0, 6.0), 0.0, WaypointKind.HOME, -1, False))


class World:
    """What the node would feed the executive: a drone that goes exactly where it is sent."""

    def __init__(self, executive):
        self.ex = executive
        self.now = 0.0
        self.flying = FlyingState.LANDED
        self.position, self.yaw = GROUND, 0.0
        self.localisation_ok = True
        self.state_silent = False
        self.battery = 100.0
        self.blown = 0.0  # m the wind has pushed the drone along -x (towards the turbine) beyond where it was sent
        self.outputs = []
        self.actions = []

    def tick(self, **extra):
        self.now = round(self.now + DT, 6)
        pose = PoseEstimate(self.position, self.yaw, self.now)
        inputs = Inputs(now=self.now, flying_state=self.flying, state_age=10.0 if self.state_silent else 0.05,
                        pose=pose, localisation_ok=self.localisation_ok, battery_percent=self.battery, **extra)
        out = self.ex.step(inputs)
        self.outputs.append(out)
        self.actions += [a for a, _ in out.actions]
        # the drone follows: takeoff/land confirmed a moment later, the target reached at once
        if Action.TAKEOFF in [a for a, _ in out.actions]:
            self.flying = FlyingState.HOVERING
        if Action.LAND in [a for a, _ in out.actions]:
            self.flying = FlyingState.LANDED
        if self.ex.target is not None and out.state in (State.CLIMB, State.SEARCH, State.DETECT, State.PLAN,
                                                         State.INSPECT, State.RETURN_HOME):
            self.position, self.yaw = self.ex.target.position, self.ex.target.yaw
            self.position = (self.position[0] + self.blown, self.position[1], self.position[2])
        return out

    def run_until(self, state, seconds=60.0, **extra):
        end = self.now + seconds
        while self.now < end:
            out = self.tick(**extra)
            if out.state is state:
                return out
        raise AssertionError(f"never reached {state.value}; now {self.outputs[-1].state.value}: "
                             f"{self.outputs[-1].message}")


def executive(**mission):
    return Executive(dataclasses.replace(load_mission_config(), **mission), load_control_config())


def fly_to_detect(world):
    world.tick(start=True)
    world.run_until(State.CLIMB)
    return world.run_until(State.DETECT)


def test_the_whole_mission_in_order():
    world = World(executive())
    assert world.tick().state is State.IDLE  # nothing happens without a start
    fly_to_detect(world)
    assert world.position[2] == pytest.approx(6.0)  # the detection altitude above the ground
    out = world.tick()
    assert Action.REQUEST_DETECTION in world.actions
    for _ in range(3):
        out = world.tick(detection=DETECTED)
    assert out.state is State.PLAN and Action.REQUEST_PLAN in [a for a, _ in out.actions]
    out = world.tick(plan=PLAN)
    assert out.state is State.INSPECT and out.waypoint_count == 5
    world.run_until(State.RETURN_HOME)
    captures = [payload for o in world.outputs for a, payload in o.actions if a is Action.CAPTURE]
    assert captures == [0, 1, 2]  # every capture waypoint once, in order; not the way back
    world.run_until(State.DONE)
    assert [o.reached for o in world.outputs if o.reached is not None] == [0, 1, 2, 3, 4]
    transitions = " | ".join(o.transition for o in world.outputs if o.transition)
    order = ["IDLE -> TAKEOFF", "TAKEOFF -> CLIMB", "CLIMB -> DETECT", "DETECT -> PLAN", "PLAN -> INSPECT",
             "INSPECT -> RETURN_HOME", "RETURN_HOME -> LAND", "LAND -> DONE"]
    positions = [transitions.index(t) for t in order]
    assert positions == sorted(positions), transitions
    assert world.ex.abort_reason is None


def test_takeoff_is_confirmed_not_assumed_and_resent():
    world = World(executive())
    world.tick(start=True)
    world.flying = FlyingState.LANDED  # the drone did not hear it
    for _ in range(int(3.2 / DT)):
        out = world.tick()
        world.flying = FlyingState.LANDED
    assert out.state is State.TAKEOFF
    assert world.actions.count(Action.TAKEOFF) == 2


def test_takeoff_timeout_lands():
    world = World(executive(timeouts={"TAKEOFF": 2.0}))
    world.tick(start=True)
    world.flying = FlyingState.TAKING_OFF  # stuck taking off
    world.run_until(State.LAND, 5.0)
    assert "TAKEOFF timed out after 2 s" in world.ex.abort_reason
    assert Action.LAND in world.actions


def test_inconsistent_detections_do_not_plan():
    world = World(executive())
    fly_to_detect(world)
    for k in range(6):
        hub = (428.0 + (40.0 if k % 2 else 0.0), 240.0)
        out = world.tick(detection=DetectionResult(True, hub, DETECTED.blade_angles))
    assert out.state is State.DETECT


def test_a_turbine_not_in_view_is_searched_for_then_the_mission_lands():
    world = World(executive())
    fly_to_detect(world)
    searches = 0
    for _ in range(400):
        out = world.tick(detection=DetectionResult(False, message="nothing"))
        searches += out.transition is not None and "-> SEARCH" in out.transition
        if out.state in (State.LAND, State.DONE):
            break
    assert out.state in (State.LAND, State.DONE)
    assert searches >= 4  # left, right, higher, lower ...
    assert "not found" in world.ex.abort_reason


def test_a_failed_plan_aborts_and_lands():
    world = World(executive())
    fly_to_detect(world)
    for _ in range(3):
        world.tick(detection=DETECTED)
    out = world.tick(plan_error="no plan: waypoint 5: 0.43 m from the blade1")
    assert out.state is State.LAND and "waypoint 5" in world.ex.abort_reason


@pytest.mark.parametrize("cause", ["localisation", "state", "pose"])
def test_hold_while_lost_and_back(cause):
    world = World(executive())
    fly_to_detect(world)
    if cause == "localisation":
        world.localisation_ok = False
    elif cause == "state":
        world.state_silent = True
    out = None
    for _ in range(20):
        if cause == "pose":
            world.position = (math.nan, 0.0, 6.0)
        out = world.tick()
    assert out.state is State.HOLD and out.command is None  # hover: zero command
    world.localisation_ok, world.state_silent = True, False
    world.position = (0.0, 0.0, 6.0)
    out = world.run_until(State.DETECT, 5.0)
    assert "resuming DETECT" in out.transition


def test_hold_too_long_aborts():
    world = World(executive(timeouts={"HOLD": 3.0}))
    fly_to_detect(world)
    world.localisation_ok = False
    world.run_until(State.LAND, 10.0)
    assert "held 3 s" in world.ex.abort_reason


def test_emergency_and_operator_abort():
    world = World(executive())
    fly_to_detect(world)
    out = world.tick(abort=True)
    assert out.state is State.LAND and world.ex.abort_reason == "aborted by the operator"
    world2 = World(executive())
    fly_to_detect(world2)
    out = world2.tick(emergency=True)
    assert out.state is State.EMERGENCY and (Action.EMERGENCY, None) in out.actions
    assert world2.tick(start=True).state is State.EMERGENCY  # final


def test_low_battery_returns_home():
    world = World(executive())
    fly_to_detect(world)
    world.battery = 10.0
    out = world.tick()
    assert out.state is State.RETURN_HOME and "low battery" in world.ex.abort_reason


def test_a_drone_blown_off_its_course_aborts_and_lands():
    """At the detection view, far from the turbine, gusts may swing the drone up to max_drift_far_m
    (3 m); near it (inspecting) max_drift_m (1.5 m): test_with_a_pose_the_back_off_flies_..."""
    world = World(executive())
    fly_to_detect(world)
    world.blown = 2.5
    assert world.tick().state is State.DETECT
    assert world.tick().state is State.DETECT  # 2.5 m: within the far limit
    world.blown = 3.5
    assert world.tick().state is State.DETECT  # (the drone moves after the tick)
    out = world.tick()
    assert out.state is State.LAND and out.command is None
    assert "blown 3.5 m off its course" in world.ex.abort_reason


def test_the_l_shaped_leg_of_the_waypoint_fsm_is_not_drift():
    """ALTITUDE first where the drone is, then TRANSLATION across: 3 m up and 3 m across is on course,
    though 2.1 m from the straight line between the ends."""
    world = World(executive())
    fly_to_detect(world)
    ex = world.ex
    ex.target = dataclasses.replace(ex.target, position=(3.0, 0.0, 9.0))
    start = world.position
    ex._drift(PoseEstimate(start, 0.0, world.now))  # the leg begins
    for position in [(start[0], start[1], 7.5), (start[0], start[1], 9.0), (1.5, 0.0, 9.0), (3.0, 0.0, 9.0)]:
        assert ex._drift(PoseEstimate(position, 0.0, world.now)) < 1e-9, position
    assert ex._drift(PoseEstimate((1.5, 0.0, 7.5), 0.0, world.now)) == pytest.approx(1.5)


def test_a_hover_drifting_in_hold_aborts_and_lands():
    world = World(executive())
    fly_to_detect(world)
    world.state_silent = True
    assert world.tick().state is State.HOLD
    world.position = (world.position[0] - 2.0, world.position[1], world.position[2])
    assert world.tick().state is State.HOLD  # 2 m: within the far limit (held from DETECT)
    world.position = (world.position[0] - 1.5, world.position[1], world.position[2])
    out = world.tick()
    assert out.state is State.LAND and "drifted 3.5 m while holding" in world.ex.abort_reason


def test_the_drone_landing_by_itself_ends_the_mission():
    world = World(executive())
    fly_to_detect(world)
    world.flying = FlyingState.LANDED
    assert world.tick().state is State.DONE


def test_mission_config_rejects_unknown_states_and_bad_values():
    with pytest.raises(ConfigError, match="timeouts.FLY"):
        from_mapping(MissionConfig, {"timeouts": {"FLY": 3.0}})
    with pytest.raises(ConfigError, match="detections_needed"):
        from_mapping(MissionConfig, {"detections_needed": 0})


def test_a_given_plan_skips_detection():
    ex = Executive(load_mission_config(), load_control_config(), plan_given=True)
    world = World(ex)
    world.tick(start=True)
    world.run_until(State.CLIMB)
    out = world.run_until(State.PLAN)
    assert (Action.REQUEST_PLAN, None) in out.actions and Action.REQUEST_DETECTION not in world.actions


def test_a_mission_restarted_in_flight_never_takes_off_again_and_goes_home_to_land():
    """The mission node killed and respawned mid-blade: the drone is hovering, the new executive has no plan."""
    world = World(executive())
    world.flying = FlyingState.HOVERING
    world.position, world.yaw = (7.0, 2.0, 8.0), math.pi
    out = world.tick(start=True)
    assert out.state is State.RETURN_HOME and "restarted" in world.ex.abort_reason
    world.tick()
    assert world.ex.target.position == (0.0, 0.0, 8.0)
    world.run_until(State.DONE)
    assert Action.TAKEOFF not in world.actions and Action.LAND in world.actions
    assert all(o.state not in (State.PLAN, State.INSPECT, State.DETECT) for o in world.outputs)


def test_a_new_slam_map_voids_the_plan_and_lands():
    """SLAM reset or restarted mid-inspection: the plan's coordinates mean nothing in the new map."""
    world = World(executive())
    fly_to_detect(world)
    out = world.tick(map_epoch=1)
    assert out.state is State.LAND and "SLAM map" in world.ex.abort_reason
    world.run_until(State.DONE)
    assert Action.TAKEOFF in world.actions and world.actions.count(Action.TAKEOFF) == 1


def test_a_respawned_mission_on_the_ground_never_starts_on_its_own():
    """auto_start is for the first start of a launch; after a crash on the ground the drone stays put."""
    ex = Executive(load_mission_config(), load_control_config(), auto_start=True, restarted=True)
    world = World(ex)
    for _ in range(100):
        assert world.tick().state is State.IDLE
    assert Action.TAKEOFF not in world.actions


def test_a_respawned_mission_in_flight_lands_without_a_start_request():
    ex = Executive(load_mission_config(), load_control_config(), restarted=True)
    world = World(ex)
    world.flying = FlyingState.HOVERING
    world.position, world.yaw = (7.0, -1.0, 6.0), math.pi
    assert world.tick().state is State.RETURN_HOME
    world.run_until(State.DONE)
    assert Action.TAKEOFF not in world.actions


def inspecting(world):
    fly_to_detect(world)
    for _ in range(3):
        world.tick(detection=DETECTED)
    out = world.tick(plan=PLAN)
    assert out.state is State.INSPECT
    return out


def test_an_abort_near_the_turbine_backs_away_before_landing():
    """SLAM drifted the drone 2 m towards the rotor, then lost it; HOLD ran out and it landed straight
    down past the lower blade, 0.9 m from it (a demo run). Near the turbine the abort flies backwards,
    away from what the camera faces, on the drone's own velocity control, then lands."""
    mission = load_mission_config()
    world = World(executive(timeouts={"HOLD": 2.0}))
    inspecting(world)
    world.localisation_ok = False
    out = world.run_until(State.BACK_OFF, 10.0)
    assert "held 2 s" in out.message and out.command is not None
    assert out.command.vx == pytest.approx(-mission.back_off_speed) and out.command.vy == 0.0
    began = world.now
    backing = []
    while True:
        out = world.tick()
        if out.state is not State.BACK_OFF:
            break
        backing.append(out.command.vx)
    assert out.state is State.LAND and (Action.LAND, None) in out.actions
    assert world.now - began == pytest.approx(mission.back_off_time, abs=2 * DT)
    assert all(vx == pytest.approx(-mission.back_off_speed) for vx in backing)
    world.run_until(State.DONE)


def fly_commands(world, seconds, stop_at=State.BACK_OFF, **extra):
    """Tick with the drone flying each command exactly (world frame), while the state is `stop_at`."""
    out = world.outputs[-1]
    end = world.now + seconds
    while out.state is stop_at and world.now < end:
        if out.command is not None:
            c, s = math.cos(world.yaw), math.sin(world.yaw)
            vx, vy = out.command.vx, out.command.vy
            x, y, z = world.position
            world.position = (x + (c * vx - s * vy) * DT, y + (s * vx + c * vy) * DT, z + out.command.vz * DT)
        out = world.tick(**extra)
    return out


def at_the_first_waypoint(world):
    """Inspecting, the first waypoint reached: the next leg starts there."""
    inspecting(world)
    while world.tick().reached != 0:
        assert world.now < 200.0
    assert world.outputs[-1].state is State.INSPECT


def beyond_the_drift_limit(world, by=0.5):
    """m of drift beyond the limit near the turbine (max_drift_m plus the plan's margin for the gusts)."""
    return world.ex.mission.max_drift_m + world.ex.plan_margin + by


@pytest.mark.parametrize("margin", [0.0, 0.8])
def test_near_the_turbine_the_plans_margin_for_the_gusts_is_allowed_as_drift(margin):
    """The plan stands `margin` farther off in gusts, so a drift that much larger leaves the clearance
    the limit keeps without it (random scenario 1 landed on its way home, blown 1.5 m off its leg)."""
    world = World(executive())
    at_the_first_waypoint(world)
    world.ex.plan_margin = margin
    world.blown = -(world.ex.mission.max_drift_m + margin - 0.2)
    for _ in range(5):
        assert world.tick().state is State.INSPECT
    world.blown = -(world.ex.mission.max_drift_m + margin + 0.2)
    world.tick()
    assert world.tick().state is State.BACK_OFF


def test_the_margin_asked_of_the_planner_is_the_one_the_drift_limit_allows():
    world = SwingingWorld(executive(view_tolerance=10.0), 0.4)
    fly_to_detect(world)
    for _ in range(100):
        world.tick()
    for _ in range(3):
        out = world.tick(detection=DETECTED)
    [asked] = [payload for a, payload in out.actions if a is Action.REQUEST_PLAN]
    assert world.ex.plan_margin == asked > 0.5


def test_with_a_pose_the_back_off_flies_until_the_distance_is_regained():
    """Random scenario 12: the wind carried the drone 2 m past its waypoint towards the rotor; 4 s
    backwards at 0.5 m/s did not bring it back, and it passed 1.28 m from a blade. With a good pose
    BACK_OFF flies (at the controller's full limit) to back_off_distance behind the waypoint."""
    mission = load_mission_config()
    world = World(executive())
    at_the_first_waypoint(world)
    waypoint = PLAN[1]
    world.blown = -beyond_the_drift_limit(world)  # towards what the camera faces (yaw pi: -x is ahead)
    world.tick()
    out = world.tick()
    assert out.state is State.BACK_OFF and f"blown {-world.blown:.1f} m" in world.ex.abort_reason
    world.blown = 0.0
    first = out.command
    assert first.vx < -1.0  # backwards, and faster than the blind back-off's 0.5 m/s
    began = world.now
    out = fly_commands(world, 30.0)
    assert out.state is State.LAND and "backed away" in out.message, out.message
    assert world.now - began < mission.timeout("BACK_OFF")
    behind = (world.position[0] - waypoint.position[0]) * -math.cos(waypoint.yaw)  # along -heading
    assert behind >= mission.back_off_distance - load_control_config().thresholds.horizontal - 1e-6
    assert abs(world.position[2] - waypoint.position[2]) < 0.2


@pytest.mark.parametrize("case", ["stuck", "map restarted"])
def test_a_back_off_that_cannot_regain_its_distance_still_ends_in_a_landing(case):
    world = World(executive())
    at_the_first_waypoint(world)
    world.blown = -beyond_the_drift_limit(world)
    world.tick()
    assert world.tick().state is State.BACK_OFF
    world.blown = 0.0
    if case == "stuck":  # the wind wins: the drone does not move whatever it is told
        for _ in range(int(25.0 / DT)):
            out = world.tick()
            if out.state is not State.BACK_OFF:
                break
        assert out.state is State.LAND and "BACK_OFF timed out after 20 s" in out.transition, out.transition
        assert "landing not confirmed" not in out.message  # the BACK_OFF timeout is not the landing's
    else:  # the goal was in the old map: backwards blind for back_off_time, as without a pose
        out = world.tick(map_epoch=1)
        assert out.state is State.BACK_OFF and out.command.vx == pytest.approx(-0.5, abs=0.3)
        out = fly_commands(world, 10.0, map_epoch=1)
        assert out.state is State.LAND and "without a pose" in out.message, out.message


def test_a_wind_too_strong_for_the_drone_lands_instead_of_inspecting():
    """Holding at the detection view took 85 % of the tilt limit with gusts of +-10 %: the gusts
    would reach the limit near the rotor. The plan is not flown; the drone lands where it is, far from
    the turbine. A moderate wind flies."""
    for load, inspects in ((0.85, False), (0.4, True)):
        world = World(executive())
        world.tick(start=True)
        world.run_until(State.CLIMB)
        gusty = iter(load + 0.1 * math.sin(0.3 * k) for k in range(100000)).__next__
        while world.outputs[-1].state is not State.DETECT:
            world.tick(tilt_load=gusty())
        for _ in range(int(6.0 / DT)):  # hold the view a while before the detections come
            world.tick(tilt_load=gusty())
        for _ in range(3):
            world.tick(detection=DETECTED, tilt_load=gusty())
        out = world.tick(plan=PLAN, tilt_load=gusty())
        if inspects:
            assert out.state is State.INSPECT
        else:
            assert out.state is State.LAND and State.BACK_OFF not in [o.state for o in world.outputs]
            assert "the wind is too strong to inspect safely: holding took 85 %" in world.ex.abort_reason


def test_at_the_tilt_limit_while_inspecting_the_drone_backs_away():
    mission = load_mission_config()
    world = World(executive())
    inspecting(world)
    world.tick(tilt_load=0.99)
    for _ in range(int(mission.saturation_time / DT) - 2):
        assert world.tick(tilt_load=1.0).state is State.INSPECT
    world.tick(tilt_load=0.5)  # a moment off the limit starts the count again
    for _ in range(int(mission.saturation_time / DT) - 2):
        assert world.tick(tilt_load=1.0).state is State.INSPECT
    world.run_until(State.BACK_OFF, 1.0, tilt_load=1.0)
    assert "at the tilt limit for 1.5 s" in world.ex.abort_reason


@pytest.mark.parametrize("where", ["climbing", "operator during back-off", "back_off_time 0"])
def test_far_from_the_turbine_or_told_to_an_abort_lands_at_once(where):
    world = World(executive(timeouts={"HOLD": 2.0}, back_off_time=0.0 if where == "back_off_time 0" else 4.0))
    if where == "climbing":
        world.tick(start=True)
        world.run_until(State.CLIMB)
        out = world.tick(abort=True)
    else:
        inspecting(world)
        world.localisation_ok = False
        if where == "operator during back-off":
            world.run_until(State.BACK_OFF, 10.0)
            out = world.tick(abort=True)
        else:
            out = world.run_until(State.LAND, 10.0)
    assert out.state is State.LAND and (Action.LAND, None) in out.actions
    assert State.BACK_OFF not in [o.state for o in world.outputs[:-1]] or where == "operator during back-off"


def test_the_first_take_over_from_the_hover_starts_the_wind_estimate_from_it():
    """The hover's hold (DroneAdapter.hold_command, from the tilt) seeds the controller's wind estimate
    once, on the first tick it flies; later holds (after a HOLD, say) leave the learnt estimate alone."""
    ex = executive()
    world = World(ex)
    world.tick(start=True)
    world.run_until(State.CLIMB, hover_hold=(0.6, -0.3))
    world.tick(hover_hold=(0.6, -0.3))  # the first tick the controller flies
    assert ex.controller.wind_command == pytest.approx([0.6, -0.3], abs=0.05)
    world.tick(hover_hold=(-1.0, 1.0))
    assert ex.controller.wind_command == pytest.approx([0.6, -0.3], abs=0.05)


def test_a_pose_that_disagrees_with_the_odometry_lands_backing_away_blind():
    """Random scenario 14: the SLAM's pose froze (reporting OK) while the drone climbed away; the
    node's OdometryAgreement says so, and the executive lands, backing off without the pose."""
    mission = load_mission_config()
    world = World(executive())
    at_the_first_waypoint(world)
    fault = "the SLAM and the driver's odometry disagree by 0.1 m across and 1.6 m in height over 3.0 s"
    out = world.tick(localisation_fault=fault)
    assert out.state is State.BACK_OFF and world.ex.abort_reason == fault
    assert world.ex.back_off_goal is None  # blind: the pose is not to be flown by
    assert out.command.vx == pytest.approx(-mission.back_off_speed, abs=0.3)
    out = fly_commands(world, 10.0, localisation_fault=fault)
    assert out.state is State.LAND and "without a pose" in out.message


class SwingingWorld(World):
    """The drone swings on a circle of `radius` m about where it is sent (gusts)."""

    def __init__(self, executive, radius):
        super().__init__(executive)
        self.radius = radius

    def tick(self, **extra):
        out = super().tick(**extra)
        if out.state in (State.CLIMB, State.DETECT):
            x, y, z = self.position
            self.position = (x + self.radius * math.cos(self.now), y + self.radius * math.sin(self.now), z)
        return out


@pytest.mark.parametrize("radius", [0.0, 0.3])
def test_the_plan_is_asked_to_stand_farther_off_by_the_gusts_swing(radius):
    world = SwingingWorld(executive(view_tolerance=10.0), radius)
    mission = world.ex.mission  # a circle's rms distance from its centre is its radius
    margin = standoff_margin(radius, mission.gust_standoff_gain, mission.gust_standoff_allowance,
                             mission.max_gust_standoff)
    assert margin < mission.max_gust_standoff
    fly_to_detect(world)
    for _ in range(100):  # 5 s at the detection view before the detections come
        world.tick()
    for _ in range(3):
        out = world.tick(detection=DETECTED)
    assert out.state is State.PLAN
    payloads = [payload for a, payload in out.actions if a is Action.REQUEST_PLAN]
    assert payloads == [pytest.approx(margin, abs=0.05)]


def test_without_a_measured_swing_the_plan_stands_off_by_the_whole_margin():
    world = World(executive(min_gust_span=3.0))
    fly_to_detect(world)
    for _ in range(3):
        out = world.tick(detection=DETECTED)
    assert out.state is State.PLAN
    assert [p for a, p in out.actions if a is Action.REQUEST_PLAN] == [world.ex.mission.max_gust_standoff]


VIEWS_PLAN = (PLAN[0],
              PlannedWaypoint((7.0, 0.0, 6.0), math.pi, WaypointKind.VIEW),
              PlannedWaypoint((7.0, 0.0, 5.2), math.pi, WaypointKind.VIEW),
              PlannedWaypoint((7.0, 0.0, 6.8), math.pi, WaypointKind.VIEW)) + PLAN[1:]
# the blades re-planned on a rotor measured turned: the flown hub and views kept
REFINED = VIEWS_PLAN[:4] + (PlannedWaypoint((7.1, 0.3, 7.75), math.pi - 0.1, WaypointKind.BLADE_MID, 0, True),
                            PlannedWaypoint((7.2, 0.6, 9.5), math.pi - 0.1, WaypointKind.BLADE_TIP, 0, True),
                            PlannedWaypoint((7.0, 0.0, 6.0), math.pi - 0.1, WaypointKind.HUB, 0, False),
                            PLAN[-1])


def at_the_last_view(world):
    """Inspecting VIEWS_PLAN up to its last close view, where the refinement is asked for."""
    fly_to_detect(world)
    for _ in range(3):
        world.tick(detection=DETECTED)
    world.tick(plan=VIEWS_PLAN)
    for _ in range(2000):
        out = world.tick()
        if Action.REFINE_PLAN in [a for a, _ in out.actions]:
            return out
    raise AssertionError("no REFINE_PLAN")


def test_the_close_views_are_kept_and_the_refined_plan_is_flown_from_the_next_waypoint():
    world = World(executive())
    out = at_the_last_view(world)
    views = [payload for o in world.outputs for a, payload in o.actions if a is Action.CAPTURE_VIEW]
    assert views == [1, 2, 3]  # a frame at every view, none at the hub photo
    assert dict(out.actions)[Action.REFINE_PLAN] == 4  # the refined plan resumes at the blade's first point
    for _ in range(40):  # the planner takes its time: the drone holds at the last view
        out = world.tick()
        assert out.state is State.INSPECT and out.waypoint_index == 3 and world.position == (7.0, 0.0, 6.8)
        assert out.reached is None and "refining" in out.message
    out = world.tick(refined_plan=REFINED)
    assert out.waypoint_count == len(REFINED) and out.waypoint_index == 4
    assert "plan refined" in out.message
    world.run_until(State.DONE)
    assert [o.reached for o in world.outputs if o.reached is not None] == list(range(len(REFINED)))
    captures = [payload for o in world.outputs for a, payload in o.actions if a is Action.CAPTURE]
    assert captures == [0, 4, 5]
    flown = [o.transition for o in world.outputs if o.transition]
    assert not any("ABORT" in t for t in flown), flown
    assert sum(a is Action.REFINE_PLAN for a in world.actions) == 1


@pytest.mark.parametrize("answer", ["error", "timeout", "changes_the_flown"])
def test_without_a_usable_refinement_the_plan_is_flown_as_it_was(answer):
    world = World(executive(refine_timeout=3.0))
    at_the_last_view(world)
    if answer == "error":
        out = world.tick(refine_error="rotor plane not measured: 1 blade axes triangulated, 2 needed")
        assert "1 blade axes" in out.message
    elif answer == "timeout":
        for _ in range(int(3.0 / DT)):
            out = world.tick()
            assert out.waypoint_index == 3
        out = world.tick()
        assert "no refined plan within 3 s" in out.message
    else:
        moved = (dataclasses.replace(VIEWS_PLAN[0], position=(6.0, 0.0, 6.0)),) + REFINED[1:]
        out = world.tick(refined_plan=moved)
        assert "changes waypoints already flown" in out.message
    assert out.waypoint_index == 4 and out.waypoint_count == len(VIEWS_PLAN)
    world.run_until(State.DONE)
    assert [o.reached for o in world.outputs if o.reached is not None] == list(range(len(VIEWS_PLAN)))
    assert world.ex.abort_reason is None


def test_a_refined_plan_that_comes_while_the_drone_holds_is_flown_after_the_hold():
    world = World(executive())
    at_the_last_view(world)
    world.localisation_ok = False
    world.run_until(State.HOLD)
    world.tick(refined_plan=REFINED)  # answered while holding
    world.localisation_ok = True
    out = world.run_until(State.INSPECT)
    for _ in range(5):
        out = world.tick()
    assert out.waypoint_count == len(REFINED) and out.waypoint_index >= 4
