"""The mission executive: an explicit state machine over the whole inspection.

IDLE -> TAKEOFF -> CLIMB -> DETECT (N consistent detections; SEARCH within limits when the turbine is
not found) -> PLAN -> INSPECT (the waypoint state machine over the plan, a photo at every capture
waypoint once settled; a frame kept at every VIEW waypoint, and after the last of a run of them the
drone holds there while the planner refines the plan from those frames, at most `refine_timeout`,
then flies the refined plan from the next waypoint, or the plan as it was) -> RETURN_HOME -> LAND ->
DONE. HOLD (hover, zero command) while the pose is stale or the localisation lost or the drone's
state silent, and back once they recover; ABORT -> LAND on a timeout, a failed plan, a lost
search, low battery, an operator's abort, a pose that disagrees with the driver's odometry, or a
wind too strong for the drone (its load before INSPECT, or the tilt limit reached while inspecting);
ABORT -> BACK_OFF -> LAND near the turbine: away from the rotor first, to a distance behind the
waypoint with a pose, backwards for a few seconds without one. EMERGENCY on request (motors cut).
Every waiting state has a timeout.

`Executive.step(inputs)` is pure in its inputs and the executive's own memory: the node feeds it the
clock, the drone's flying state, the pose, and the answers to the requests it made; it returns the
command to send and the actions to take. Takeoff and landing are confirmed by the drone's own
flying state, never assumed.
"""

from __future__ import annotations

import dataclasses
import enum
import math
from typing import List, Optional, Sequence, Tuple

import numpy as np

from wind_turbine_inspection.control.gains import ControlConfig
from wind_turbine_inspection.control.gusts import GustMeter, standoff_margin
from wind_turbine_inspection.control.mission_config import MissionConfig
from wind_turbine_inspection.control.waypoint_controller import Errors, Phase, PoseEstimate, Target, WaypointController
from wind_turbine_inspection.control.wind_load import WindLoad
from wind_turbine_inspection.drones.commands import BodyVelocity
from wind_turbine_inspection.drones.flying_state import FlyingState
from wind_turbine_inspection.geometry import distance_to_segment, rotate_xy
from wind_turbine_inspection.planning.plan import PlannedWaypoint, WaypointKind


class State(enum.Enum):
    IDLE = "IDLE"
    TAKEOFF = "TAKEOFF"
    CLIMB = "CLIMB"
    SEARCH = "SEARCH"
    DETECT = "DETECT"
    PLAN = "PLAN"
    INSPECT = "INSPECT"
    RETURN_HOME = "RETURN_HOME"
    LAND = "LAND"
    DONE = "DONE"
    HOLD = "HOLD"
    ABORT = "ABORT"
    BACK_OFF = "BACK_OFF"
    EMERGENCY = "EMERGENCY"


FLYING_STATES = (State.CLIMB, State.SEARCH, State.DETECT, State.PLAN, State.INSPECT, State.RETURN_HOME)
COMMANDED_STATES = FLYING_STATES + (State.BACK_OFF,)  # the states whose command is flown (others hover)
FINAL_STATES = (State.DONE, State.EMERGENCY)


class Action(enum.Enum):
    TAKEOFF = "takeoff"
    LAND = "land"
    EMERGENCY = "emergency"
    REQUEST_DETECTION = "request_detection"
    REQUEST_PLAN = "request_plan"  # payload: the standoff margin for the gusts, m (None: a given plan)
    CAPTURE = "capture"  # payload: the waypoint index
    CAPTURE_VIEW = "capture_view"  # payload: the waypoint index (a VIEW: a frame to measure the rotor by)
    REFINE_PLAN = "refine_plan"  # payload: the index of the next waypoint, where the refined plan resumes


@dataclasses.dataclass(frozen=True)
class DetectionResult:
    found: bool
    hub_uv: Tuple[float, float] = (math.nan, math.nan)
    blade_angles: Tuple[float, ...] = ()
    message: str = ""


@dataclasses.dataclass(frozen=True)
class Inputs:
    now: float
    flying_state: FlyingState
    state_age: float  # s since the drone last reported its flying state (inf: never)
    pose: Optional[PoseEstimate]  # base_link in map, None when there is none
    localisation_ok: bool = True
    detection: Optional[DetectionResult] = None  # the answer to a REQUEST_DETECTION, when it came this tick
    plan: Optional[Sequence[PlannedWaypoint]] = None  # the answer to a REQUEST_PLAN
    plan_error: Optional[str] = None
    refined_plan: Optional[Sequence[PlannedWaypoint]] = None  # the answer to a REFINE_PLAN ...
    refine_error: Optional[str] = None  # ... or why there is none (the plan is flown as it was)
    start: bool = False
    abort: bool = False
    emergency: bool = False
    battery_percent: Optional[float] = None
    map_epoch: int = 0  # counts the localisation's map restarts; a new map voids every target in the old one
    # the command (world frame, m/s) that holds the drone as the autopilot's hover holds it now
    # (DroneAdapter.hold_command from its tilt), None when the drone is not in the autopilot's hover
    hover_hold: Optional[Tuple[float, float]] = None
    # the share of its tilt limit the drone flies now (DroneAdapter.tilt_load), None when unknown
    tilt_load: Optional[float] = None
    # why the pose cannot be trusted though the localisation says OK (OdometryAgreement), else None
    localisation_fault: Optional[str] = None


@dataclasses.dataclass(frozen=True)
class Outputs:
    state: State
    substate: str  # the waypoint phase while a controller flies, else ""
    command: Optional[BodyVelocity]  # None: send the drone's hover
    actions: Tuple[Tuple[Action, object], ...]
    waypoint_index: int
    waypoint_count: int
    errors: Optional[Errors]
    message: str
    transition: Optional[str] = None  # "A -> B: why", when the state changed this tick
    reached: Optional[int] = None  # the plan waypoint settled at this tick


def back_off_command(speed: float, wind_command_world: Sequence[float], yaw: Optional[float]) -> BodyVelocity:
    """BACK_OFF's command: backwards at `speed` plus the controller's wind estimate (world frame) turned
    into the body by the heading. Without the wind a tilt-commanded drone drifts downwind: a bench
    mission (random:2, 2.8 m/s towards the rotor) backed off forwards, to 0.12 m from a blade."""
    if yaw is None or not math.isfinite(yaw) or not all(math.isfinite(v) for v in wind_command_world):
        return BodyVelocity(vx=-speed)
    wx, wy = rotate_xy(float(wind_command_world[0]), float(wind_command_world[1]), -yaw)
    return BodyVelocity(vx=-speed + wx, vy=wy)


class Executive:
    def __init__(self, mission: MissionConfig, control: ControlConfig, auto_start: bool = False,
                 plan_given: bool = False, restarted: bool = False):
        """plan_given: the plan comes from a file, so CLIMB goes straight to PLAN (no detection).
        restarted: a mission already started in this launch (the node was respawned): never start on
        its own again; a drone found flying is brought home and landed."""
        self.mission = mission
        self.control = control
        self.auto_start = auto_start and not restarted
        self.restarted = restarted
        self.plan_given = plan_given
        self.controller = WaypointController(control)
        self.state = State.IDLE
        self.entered: Optional[float] = None
        self.resume_state: Optional[State] = None
        self.good_since: Optional[float] = None
        self.ground: Optional[PoseEstimate] = None  # the pose on the ground before takeoff
        self.home: Optional[Target] = None  # where the detection view is (above the takeoff spot)
        self.target: Optional[Target] = None
        self.search_targets: Optional[List[Target]] = None  # None: no search planned yet
        self.detections: List[DetectionResult] = []
        self.failed_detections = 0
        self.detection_pending = False
        self.plan: Tuple[PlannedWaypoint, ...] = ()
        self.index = 0
        self.captured = set()
        self.viewed = set()  # the VIEW waypoints whose frame was kept
        self.refine_since: Optional[float] = None  # when the refinement awaited was asked for (None: none)
        self.refine_answer: Optional[Tuple[Optional[Tuple[PlannedWaypoint, ...]], Optional[str]]] = None
        self.abort_reason: Optional[str] = None
        self.last_land_sent = -math.inf
        self.last_takeoff_sent = -math.inf
        self.last_time: Optional[float] = None
        self.reached: Optional[int] = None
        self.message = "waiting for the start"
        self.map_epoch: Optional[int] = None  # the map the mission's targets are in
        self.leg: Optional[Tuple[np.ndarray, np.ndarray]] = None  # (where the drone began, the target)
        self.wind_preloaded = False  # the controller's wind estimate started from the hover's tilt
        self.last_yaw: Optional[float] = None  # the heading of the last pose flown with (BACK_OFF without one)
        self.wind_load = WindLoad(mission.wind_window, mission.saturation_load)
        self.gusts = GustMeter(mission.gust_window)  # the swing about the held position before the plan
        self.plan_margin = 0.0  # m farther off than its standoff the plan was asked to stand (the gusts)
        self.back_off_goal: Optional[Target] = None  # where BACK_OFF flies with a pose (None: backwards blind)
        self.back_off_blind = 0.0  # s BACK_OFF has flown without a pose

    # --- the tick -------------------------------------------------------------------------------

    def step(self, i: Inputs) -> Outputs:
        dt = 0.0 if self.last_time is None else max(0.0, i.now - self.last_time)
        self.last_time = i.now
        actions: List[Tuple[Action, object]] = []
        transitions: List[str] = []
        if self.entered is None:
            self.entered = i.now

        def go(state: State, why: str) -> None:
            transitions.append(f"{self.state.value} -> {state.value}: {why}")
            self.state, self.entered, self.message = state, i.now, why
            self.controller.reset()
            if state is State.PLAN:
                # the planner is asked once, on entry, to stand off farther for the gusts measured
                # (a plan given from a file is flown as it is)
                margin = None if self.plan_given else self.standoff_margin()
                self.plan_margin = margin or 0.0
                actions.append((Action.REQUEST_PLAN, margin))

        pose_ok = i.pose is not None and i.pose.is_finite() and i.localisation_ok \
            and i.now - i.pose.stamp <= self.mission.pose_timeout
        if i.flying_state is FlyingState.LANDED and pose_ok and self.state in (State.IDLE, State.TAKEOFF):
            self.ground = i.pose
        if self.refine_since is not None and (i.refined_plan is not None or i.refine_error is not None):
            # kept until INSPECT flies again: the answer may come while the drone holds
            self.refine_answer = (None if i.refined_plan is None else tuple(i.refined_plan), i.refine_error)

        # --- what overrides every state -------------------------------------------------------
        if i.emergency and self.state is not State.EMERGENCY:
            go(State.EMERGENCY, "emergency requested: motors cut")
            actions.append((Action.EMERGENCY, None))
        elif self.state in FINAL_STATES:
            pass
        elif i.flying_state is FlyingState.EMERGENCY and self.state is not State.IDLE:
            go(State.EMERGENCY, "the drone reports an emergency")
        elif i.abort and self.state not in (State.LAND, State.IDLE):
            self._abort(go, "aborted by the operator")
        elif i.abort and self.state is State.IDLE:
            go(State.DONE, "aborted before takeoff")
        elif self.state in FLYING_STATES or self.state is State.HOLD:
            self._supervise(i, pose_ok, go)

        # the load while our command holds the drone (another state's ends a run at the tilt limit)
        flown = self.state in (State.CLIMB, State.SEARCH, State.DETECT, State.PLAN, State.INSPECT)
        self.wind_load.add(i.now, i.tilt_load if flown else None)

        # --- the state's own work -----------------------------------------------------------------
        command: Optional[BodyVelocity] = None
        errors: Optional[Errors] = None
        substate = ""
        self.reached = None
        state = self.state
        timeout = self.mission.timeouts.get(state.value)
        timed_out = timeout is not None and i.now - self.entered > timeout
        if timed_out and state not in (State.HOLD, State.LAND):  # HOLD times out in _supervise
            self._abort(go, f"{state.value} timed out after {timeout:g} s")
            state = self.state

        if state is State.IDLE:
            if (i.start or self.auto_start or self.restarted) and i.flying_state.airborne and pose_ok:
                # Started while the drone flies: this node was restarted mid-mission. It never takes off
                # again and has no plan it can trust, so it flies home (the map origin is the takeoff
                # spot) at its present altitude and lands.
                self.abort_reason = "the mission restarted while the drone was flying"
                self.home = Target((0.0, 0.0, i.pose.position[2]), i.pose.yaw, tolerance=self.mission.view_tolerance)
                go(State.RETURN_HOME, "the drone is already flying (mission restarted): returning home to land")
            elif (i.start or self.auto_start) and i.flying_state is FlyingState.LANDED:
                go(State.TAKEOFF, "start")
            elif i.start or self.auto_start:
                self.message = f"waiting for the drone to report landed (it reports {i.flying_state.value})"
        if self.state is State.TAKEOFF:
            if i.flying_state.airborne:
                go(State.CLIMB, "takeoff confirmed by the drone")
            elif i.now - self.last_takeoff_sent >= 3.0 and i.flying_state is FlyingState.LANDED:
                actions.append((Action.TAKEOFF, None))  # again every 3 s: a message may be lost
                self.last_takeoff_sent = i.now
        elif state in FLYING_STATES:
            command, errors, substate = self._fly(i, dt, go, actions)
        if self.state is State.BACK_OFF:
            command = self._back_off(i, pose_ok, dt, go)
        if self.state is State.LAND:
            if i.flying_state is FlyingState.LANDED:
                suffix = f" ({self.abort_reason})" if self.abort_reason else ""
                go(State.DONE, "landing confirmed by the drone" + suffix)
            elif i.now - self.last_land_sent >= self.mission.land_resend_period or self.last_land_sent < self.entered:
                actions.append((Action.LAND, None))  # at once, then again until the drone reports landed
                self.last_land_sent = i.now
                land_timeout = self.mission.timeout("LAND")
                if i.now - self.entered > land_timeout:  # (not another state's timeout that led here)
                    self.message = f"landing not confirmed after {land_timeout:g} s: still sending land"
        return Outputs(state=self.state, substate=substate, command=command, actions=tuple(actions),
                       waypoint_index=self.index, waypoint_count=len(self.plan), errors=errors,
                       message=self.message, transition="; ".join(transitions) or None, reached=self.reached)

    # --- supervision --------------------------------------------------------------------------------

    def _abort(self, go, reason: str, map_kept: bool = True) -> None:
        """ABORT, then LAND; near the turbine (inspecting, or holding from it) BACK_OFF first, since the
        pose that put the drone there may be what failed, and straight down passes the lower blades.
        map_kept: the map the targets are in still holds (False: BACK_OFF flies blind)."""
        self.abort_reason = self.abort_reason or reason
        near = self.state is State.INSPECT or (self.state is State.HOLD and self.resume_state is State.INSPECT)
        go(State.ABORT, reason)
        if near and self.mission.back_off_time > 0:
            self.back_off_goal, self.back_off_blind = None, 0.0
            if map_kept and self.target is not None:
                # behind the waypoint being flown, facing the rotor as it did: a drone carried past
                # its waypoint towards the rotor gets back that much more
                yaw = self.target.yaw
                x, y, z = self.target.position
                d = self.mission.back_off_distance
                self.back_off_goal = Target((x - d * math.cos(yaw), y - d * math.sin(yaw), z), yaw)
            go(State.BACK_OFF, f"abort: {reason}; backing away from the turbine before landing")
        else:
            go(State.LAND, f"abort: {reason}")

    def _back_off(self, i: Inputs, pose_ok: bool, dt: float, go) -> Optional[BodyVelocity]:
        """BACK_OFF's tick: to the goal behind the waypoint while the pose is good (the BACK_OFF timeout
        caps it), else backwards blind, holding against the wind as the controller did, for
        `back_off_time` in all; then LAND."""
        if i.flying_state is FlyingState.LANDED:
            go(State.LAND, f"abort: {self.abort_reason}; on the ground")
            return None
        if self.map_epoch is not None and i.map_epoch != self.map_epoch:
            self.map_epoch, self.back_off_goal = i.map_epoch, None  # a new map: the goal is gone
        if i.localisation_fault:
            self.back_off_goal = None  # the pose is not to be flown by
        goal = self.back_off_goal
        if goal is not None and pose_ok:
            command, errors = self.controller.fly_direct(i.pose, goal, dt)
            # how far past the goal, away from the rotor, the drone is (the goal - drone along the heading)
            beyond = errors.horizontal_world[0] * math.cos(goal.yaw) + errors.horizontal_world[1] * math.sin(goal.yaw)
            if beyond >= -self.control.thresholds.horizontal:
                go(State.LAND, f"abort: {self.abort_reason}; backed away "
                               f"{self.mission.back_off_distance + beyond:.1f} m behind the waypoint")
                return None
            self.message = f"backing away: {-beyond:.1f} m to go"
            return command
        self.back_off_blind += dt
        if self.back_off_blind >= self.mission.back_off_time:
            go(State.LAND, f"abort: {self.abort_reason}; backed away {self.back_off_blind:.0f} s without a pose")
            return None
        return back_off_command(self.mission.back_off_speed, self.controller.wind_command,
                                i.pose.yaw if i.pose is not None and i.pose.is_finite() else self.last_yaw)

    def _supervise(self, i: Inputs, pose_ok: bool, go) -> None:
        if self.map_epoch is None:
            self.map_epoch = i.map_epoch
        elif i.map_epoch != self.map_epoch:
            # The SLAM started a new map (reset, or the node restarted): home and the plan were in the
            # old one, so nothing can be flown to; land (backing away first when inspecting).
            self.map_epoch = i.map_epoch
            self._abort(go, "the SLAM map started over: the plan's frame is gone", map_kept=False)
            return
        if i.localisation_fault:
            # the pose the targets are flown by is wrong, and nothing tells by how much: land, backing
            # away blind when inspecting (the drone's own velocity control needs no pose)
            self._abort(go, i.localisation_fault, map_kept=False)
            return
        if i.flying_state in (FlyingState.LANDED,) and self.state in FLYING_STATES:
            self.abort_reason = self.abort_reason or "the drone landed by itself"
            go(State.DONE, "the drone reports landed while flying the mission")
            return
        fresh_state = i.state_age <= self.mission.state_timeout
        problem = None
        if not fresh_state:
            problem = f"the drone's flying state is silent ({i.state_age:.1f} s)"
        elif i.pose is None:
            problem = "no pose"
        elif not i.localisation_ok:
            problem = "localisation lost"
        elif not pose_ok:
            problem = "the pose is stale or not finite"
        if self.state is State.HOLD:
            if problem is None:
                self.good_since = i.now if self.good_since is None else self.good_since
                if i.now - self.good_since >= self.mission.hold_recover_time:
                    resume = self.resume_state or State.CLIMB
                    self.resume_state = None
                    go(resume, f"recovered, resuming {resume.value}")
                    if resume is State.DETECT:
                        self.detections, self.detection_pending = [], False
            else:
                self.good_since = None
                self.message = f"holding: {problem}"
                drift = self._drift(i.pose) if pose_ok and self.target is not None else 0.0
                if drift > self._drift_limit(self.resume_state):
                    self._abort(go, f"drifted {drift:.1f} m while holding ({problem})")
                    return
                if i.now - self.entered > self.mission.timeout("HOLD"):
                    self._abort(go, f"held {self.mission.timeout('HOLD'):g} s: {problem}")
            return
        if problem is not None:
            self.resume_state, self.good_since = self.state, None
            go(State.HOLD, f"holding: {problem}")
            return
        if i.battery_percent is not None and i.battery_percent < self.mission.min_battery_percent \
                and self.state is not State.RETURN_HOME:
            self.abort_reason = self.abort_reason or f"low battery ({i.battery_percent:.0f} %)"
            go(State.RETURN_HOME, f"battery at {i.battery_percent:.0f} %: returning home")

    # --- flying states ----------------------------------------------------------------------------

    def _fly(self, i: Inputs, dt: float, go, actions) -> Tuple[Optional[BodyVelocity], Optional[Errors], str]:
        pose = i.pose
        state = self.state
        self.last_yaw = pose.yaw
        if self.home is None:
            ground = self.ground or PoseEstimate((pose.position[0], pose.position[1], pose.position[2] - 1.0),
                                                 pose.yaw, pose.stamp)
            self.home = Target((ground.position[0], ground.position[1],
                                ground.position[2] + self.mission.detection_altitude), ground.yaw,
                               tolerance=self.mission.view_tolerance)
        if state is State.CLIMB:
            self.target = self.home
        if state is State.INSPECT:
            self.target = Target(self.plan[self.index].position, self.plan[self.index].yaw)
        elif state is State.RETURN_HOME:
            homes = [w for w in self.plan if w.kind is WaypointKind.HOME]
            self.target = Target(homes[-1].position, homes[-1].yaw) if homes else self.home
        if self.target is None:
            self.target = self.home
        if not self.wind_preloaded and i.hover_hold is not None:
            # the first take-over from the autopilot's hover: without the wind it was holding against,
            # the integral would take 10-20 s to learn it while the wind carried the drone off
            self.controller.preload_wind(i.hover_hold)
            self.wind_preloaded = True
        drift = self._drift(pose)
        if drift > self._drift_limit(state):
            self._abort(go, f"blown {drift:.1f} m off its course (more wind than the drone can fly against?)")
            return None, None, ""
        saturated = self.wind_load.saturated_for(i.now)
        if state is State.INSPECT and saturated >= self.mission.saturation_time:
            self._abort(go, f"at the tilt limit for {saturated:.1f} s: the wind is stronger than the drone")
            return None, None, ""
        command, phase, errors = self.controller.step(pose, self.target, i.now, dt)
        settled = phase is Phase.SETTLED
        if state is State.DETECT or (state is State.CLIMB and i.now - self.entered >= self.mission.gust_settle_time):
            self.gusts.add(i.now, errors.horizontal_world)

        if state is State.CLIMB and settled:
            if self.plan_given:
                go(State.PLAN, "at the detection altitude, with a given plan")
            else:
                go(State.DETECT, "at the detection altitude")
        elif state is State.DETECT:
            self._detect(i, go, actions)
        elif state is State.SEARCH and settled:
            go(State.DETECT, f"search pose reached ({len(self.search_targets)} left)")
        elif state is State.PLAN:
            if i.plan is not None:
                self.plan, self.index, self.captured, self.viewed = tuple(i.plan), 0, set(), set()
                self.refine_since = self.refine_answer = None
                too_windy = self.wind_load.verdict(self.mission.max_wind_load, self.mission.min_wind_span)
                if not self.plan:
                    self._abort(go, "the planner returned an empty plan")
                elif too_windy:
                    self._abort(go, too_windy)
                else:
                    go(State.INSPECT, f"plan of {len(self.plan)} waypoints")
            elif i.plan_error is not None:
                self._abort(go, i.plan_error)
        elif state is State.INSPECT and self.refine_since is not None:
            self._await_refinement(i.now, go)  # holding at the last view (the target stays)
        elif state is State.INSPECT and settled:
            self.reached = self.index
            waypoint = self.plan[self.index]
            if waypoint.capture and self.index not in self.captured:
                actions.append((Action.CAPTURE, self.index))
                self.captured.add(self.index)
            following = self.index + 1
            if waypoint.kind is WaypointKind.VIEW and self.index not in self.viewed:
                actions.append((Action.CAPTURE_VIEW, self.index))
                self.viewed.add(self.index)
                if following < len(self.plan) and self.plan[following].kind is not WaypointKind.VIEW:
                    actions.append((Action.REFINE_PLAN, following))
                    self.refine_since, self.refine_answer = i.now, None
                    self.message = f"holding at waypoint {self.index} (the last close view): refining the plan"
                    return command, errors, phase.value
            self._next_waypoint(go)
        elif state is State.RETURN_HOME and settled:
            homes = [k for k, w in enumerate(self.plan) if w.kind is WaypointKind.HOME]
            self.reached = homes[-1] if homes else None
            go(State.LAND, "home")
        return command, errors, phase.value

    def _next_waypoint(self, go) -> None:
        self.index += 1
        self.controller.reset()
        if self.index >= len(self.plan):
            go(State.LAND, "inspection complete")
            self.index = len(self.plan) - 1
        elif self.plan[self.index].kind is WaypointKind.HOME:
            go(State.RETURN_HOME, "inspection complete, returning home")
        else:
            self.message = f"waypoint {self.index} of {len(self.plan)} ({self.plan[self.index].kind.name})"

    def _await_refinement(self, now: float, go) -> None:
        """At the last close view: take the refined plan when it keeps every waypoint flown (the
        indices stay valid), else fly on with the plan as it was; `refine_timeout` at most."""
        resume = self.index + 1
        if self.refine_answer is not None:
            refined, error = self.refine_answer
            if refined is not None and self._keeps_flown(refined, resume):
                self.plan = refined
                note = f"plan refined from the close views: {len(refined)} waypoints"
            elif refined is not None:
                note = "refined plan refused (it changes waypoints already flown): flying the plan as it was"
            else:
                note = f"plan not refined ({error}): flying it as it was"
        elif now - self.refine_since > self.mission.refine_timeout:
            note = f"no refined plan within {self.mission.refine_timeout:g} s: flying the plan as it was"
        else:
            return
        self.refine_since = self.refine_answer = None
        self._next_waypoint(go)
        self.message = f"{note}; {self.message}"

    def _keeps_flown(self, refined: Sequence[PlannedWaypoint], resume: int) -> bool:
        if len(refined) <= resume:
            return False
        flown, kept = self.plan[:resume], refined[:resume]
        return all(a.kind is b.kind and a.blade == b.blade and np.allclose(a.position, b.position, atol=1e-6)
                   for a, b in zip(flown, kept))

    def standoff_margin(self) -> float:
        """How much farther off than its standoff the plan should stand (m), from the gusts' swing in the
        climb and at the detection view; the whole `max_gust_standoff` when too little was measured."""
        m = self.mission
        swing = self.gusts.swing()
        if swing is None or swing[1] < m.min_gust_span:
            return m.max_gust_standoff
        return standoff_margin(swing[0], m.gust_standoff_gain, m.gust_standoff_allowance, m.max_gust_standoff)

    def _drift_limit(self, state: Optional[State]) -> float:
        """How far off its leg the drone may be: `max_drift_m` near the turbine, `max_drift_far_m` at
        the detection view and on the way up to it (8-14 m from the hub), where gusts of 0.7 m/s
        swing the drone by 1-1.5 m (random scenario 14 aborted its climb at 1.5 m) and harm nothing.
        Near the turbine the plan's margin for the gusts is allowed on top: the plan stands that much
        farther off, so the clearance left at the limit is the same (random scenario 1 was blown 1.5 m
        off its way home from the last hub waypoint with 3.3 m of clearance, and landed there)."""
        far = state in (State.CLIMB, State.SEARCH, State.DETECT, State.PLAN)
        return self.mission.max_drift_far_m if far else self.mission.max_drift_m + self.plan_margin

    def _drift(self, pose: PoseEstimate) -> float:
        """How far the drone is from the leg it flies (the wind blowing it off, a gust, a hover that
        drifts in HOLD). The waypoint FSM flies a leg as an L: up or down where the drone was when the
        target was set (ALTITUDE), then straight across at the target's height (TRANSLATION)."""
        position = np.asarray(pose.position, dtype=float)
        end = np.asarray(self.target.position, dtype=float)
        if self.leg is None or not np.array_equal(self.leg[1], end):
            self.leg = (position, end)
            return 0.0
        start = self.leg[0]
        corner = np.array([start[0], start[1], end[2]])
        return min(distance_to_segment(position, start, corner), distance_to_segment(position, corner, end))

    def _detect(self, i: Inputs, go, actions) -> None:
        if i.detection is not None:
            self.detection_pending = False
            if i.detection.found:
                self.detections.append(i.detection)
                self.failed_detections = 0
            else:
                self.failed_detections += 1
        if len(self.detections) >= self.mission.detections_needed:
            recent = self.detections[-self.mission.detections_needed:]
            if self._consistent(recent):
                go(State.PLAN, f"{len(recent)} consistent detections")
                return
        if self.failed_detections >= self.mission.failed_detections_before_search:
            self.failed_detections = 0
            if self.search_targets is None:
                self._plan_search()
            if self.search_targets:
                self.target = self.search_targets.pop(0)
                go(State.SEARCH, "the turbine is not in view: searching")
            else:
                self._abort(go, "the turbine was not found within the search limits")
            return
        if not self.detection_pending:
            actions.append((Action.REQUEST_DETECTION, None))
            self.detection_pending = True

    def _consistent(self, detections: Sequence[DetectionResult]) -> bool:
        hubs = np.array([d.hub_uv for d in detections])
        if np.any(np.linalg.norm(hubs - np.median(hubs, axis=0), axis=1) > self.mission.consistency_px):
            return False
        reference = sorted(detections[-1].blade_angles)
        for d in detections:
            if len(d.blade_angles) != len(reference):
                return False
            for a, b in zip(sorted(d.blade_angles), reference):
                if abs(math.degrees((a - b + math.pi) % (2 * math.pi) - math.pi)) > self.mission.consistency_deg:
                    return False
        return True

    def _plan_search(self) -> None:
        """Look left and right, then higher and lower, from the detection view, within the limits."""
        m, home = self.mission, self.home
        yaw = math.radians(m.search_yaw_deg)
        ground_z = home.position[2] - m.detection_altitude
        view = m.view_tolerance
        targets = [Target(home.position, home.yaw + yaw, view), Target(home.position, home.yaw - yaw, view)]
        for dz in (m.search_altitude_step, -m.search_altitude_step, 2 * m.search_altitude_step):
            z = home.position[2] + dz
            if m.search_min_altitude <= z - ground_z <= m.search_max_altitude:
                targets.append(Target((home.position[0], home.position[1], z), home.yaw, view))
        self.search_targets = targets

