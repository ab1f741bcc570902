"""The paper's per-waypoint state machine: ALTITUDE (P on z) -> ROTATION (PI on yaw) -> TRANSLATION
(PI on the horizontal position), iterating until the three errors are inside their thresholds
together for the settle time (SETTLED). "Inside for the settle time" is judged on the errors'
means over that time and on the present errors (so the photo taken on settling is taken inside the
threshold), with the drone having moved less than a threshold over that time (it is not passing
through): a gust that lifts a single sample past 15 cm does not restart the wait, which in gusty
wind never ended. A waypoint
not settled after `patience` s of TRANSLATION has its thresholds widened, linearly up to twice
themselves at twice that time (`tolerance`, logged with each waypoint reached). A target may
settle within a multiple of the altitude and horizontal thresholds (`Target.tolerance`: the
detection view, which needs no photo's precision).

On a leg the horizontal PI sees the along-track error limited to what saturates the cruise and the
cross-track error whole, so a cross wind is corrected as the drone cruises (`_track_error`).

The horizontal integral is the controller's estimate of the wind, so it lives across phases and
waypoints (it was reset at each, and a drone that began a leg in a wind stronger than its cruise
command drifted away for ever); it also grows while a cruise makes no headway for `_STALL_S`.
It starts from the command that holds the drone as the autopilot's hover did (`preload_wind`, the
executive's first take-over): learnt from zero, a 2.8 m/s wind carried a Bebop 1.4 m off first.

Improvements on the paper, kept small: the altitude P keeps running in the later phases (so a
rotation or a translation does not drift the height), the yaw PI keeps running during
TRANSLATION, the horizontal PI holds the drone where the waypoint began during ALTITUDE and
ROTATION (a tilt-commanded drone drifts with the wind otherwise), and a phase falls back to an
earlier one when that error grows past `fallback_factor` times its threshold (a gust), resetting
the integrators it re-enters.
"""

from __future__ import annotations

import collections
import dataclasses
import enum
import math
from typing import Deque, Optional, Tuple

import numpy as np

from wind_turbine_inspection.control.controllers import PIState, VectorPIState, p_control, pi_control, pi_control_2d
from wind_turbine_inspection.control.gains import ControlConfig
from wind_turbine_inspection.drones.commands import BodyVelocity
from wind_turbine_inspection.geometry import rotate_xy, wrap_angle

_HEADWAY_M = 0.1  # progress below this is none (the pose's noise)
_STALL_S = 2.0  # s without headway: the integral may grow while cruising


class Phase(enum.Enum):
    ALTITUDE = "ALTITUDE"
    ROTATION = "ROTATION"
    TRANSLATION = "TRANSLATION"
    SETTLED = "SETTLED"


@dataclasses.dataclass(frozen=True)
class PoseEstimate:
    position: Tuple[float, float, float]  # base_link in the map frame
    yaw: float
    stamp: float  # s

    def is_finite(self) -> bool:
        return all(math.isfinite(v) for v in (*self.position, self.yaw, self.stamp))


@dataclasses.dataclass(frozen=True)
class Target:
    position: Tuple[float, float, float]
    yaw: float
    # the multiple of the altitude and horizontal thresholds this target settles within: 1 for the
    # photos; a view (the detection's) may be looser, since the planner takes the camera's pose at
    # the image's stamp, and in gusts of 0.7 m/s the drone swings +-0.4-0.7 m (random scenario 14's
    # climb never settled within 0.3 m)
    tolerance: float = 1.0


@dataclasses.dataclass(frozen=True)
class Errors:
    z: float  # target - current, m
    yaw: float  # target - current, wrapped, rad
    horizontal: float  # m
    horizontal_world: Tuple[float, float]  # target - current in the map frame

    @classmethod
    def between(cls, pose: PoseEstimate, target: Target) -> Errors:
        d = np.asarray(target.position, dtype=float) - np.asarray(pose.position, dtype=float)
        return cls(float(d[2]), wrap_angle(target.yaw - pose.yaw), float(np.hypot(d[0], d[1])),
                   (float(d[0]), float(d[1])))


class WaypointController:
    """Holds the phase and the integrators of the waypoint being flown; `step` is called at the control rate."""

    def __init__(self, config: ControlConfig):
        self.config = config
        self._xy_state = VectorPIState()  # the wind estimate: kept by reset()
        self.reset()

    def reset(self) -> None:
        self.phase = Phase.ALTITUDE
        self._yaw_state = PIState()
        self._progress: Optional[Tuple[float, float]] = None  # (the least horizontal error so far, when)
        # (t, |dz|, |dyaw|, dxy, dz, dx, dy) over the last settle time
        self._window: Deque[Tuple[float, ...]] = collections.deque()
        self._window_start: Optional[float] = None
        self._translation_since: Optional[float] = None
        self.tolerance = 1.0  # the thresholds' present widening (1: as configured)
        self._station: Optional[np.ndarray] = None  # where the waypoint began: held until TRANSLATION

    @property
    def wind_command(self) -> np.ndarray:
        """The integral's share of the horizontal command (world frame, m/s): the wind estimate."""
        return self.config.horizontal.ki * self._xy_state.integral

    def preload_wind(self, command_world: Tuple[float, float]) -> None:
        """Start the wind estimate (the horizontal integral) at the command that holds the drone now
        (world frame, m/s), as when taking over from the autopilot's hover in a steady wind."""
        gains = self.config.horizontal
        if gains.ki <= 0.0 or not all(math.isfinite(v) for v in command_world):
            return
        integral = np.asarray(command_world, dtype=float) / gains.ki
        bound = gains.integral_limit / gains.ki
        norm = float(np.linalg.norm(integral))
        self._xy_state = VectorPIState(integral * (bound / norm) if norm > bound else integral)

    def _enter(self, phase: Phase) -> None:
        """Move to an earlier or the next phase: the yaw integrator restarts on ROTATION, the settle
        window and the headway watch on any phase; the horizontal integral (the wind) is kept."""
        if phase is Phase.ROTATION:
            self._yaw_state = PIState()
        self._window.clear()
        self._window_start = None
        self._translation_since = None
        self._progress = None  # the error changes meaning (station, then target)
        self.phase = phase

    def _track_error(self, error: np.ndarray, target_xy: np.ndarray) -> Tuple[np.ndarray, Optional[np.ndarray]]:
        """The horizontal error the PI sees on a leg, and its part across the leg (station to
        target): along the leg limited to what saturates the cruise, across it whole. With the
        error as it is, a cruise towards a target 10 m away corrects a 1 m cross-track error by
        0.05 m/s, so a cross wind carries the drone off the leg; this way the correction gets its
        share of the cruise, and the across part is integrated while cruising."""
        leg = target_xy - self._station
        length = float(np.hypot(*leg))
        gains = self.config.horizontal
        if length < 1e-6 or gains.kp <= 0:
            return error, None
        along_unit = leg / length
        along = float(error @ along_unit)
        across = error - along * along_unit
        limit = gains.p_limit / gains.kp
        return max(-limit, min(limit, along)) * along_unit + across, across

    def _stalled(self, distance: float, now: float) -> bool:
        """No headway: the horizontal error has not shrunk by `_HEADWAY_M` for `_STALL_S`."""
        if self._progress is None or distance < self._progress[0] - _HEADWAY_M:
            self._progress = (distance, now)
        return now - self._progress[1] > _STALL_S

    def _inside_on_average(self, e: Errors, now: float, thresholds: Tuple[float, float, float]) -> bool:
        """The three errors inside their thresholds (altitude m, yaw rad, horizontal m, before the
        patience's widening) on average over the last settle time and now, and the drone not moving
        on (it moved less than a threshold)."""
        t = self.config.thresholds
        if self._window_start is None:
            self._window_start = now
        if self._translation_since is None:
            self._translation_since = now
        waited = now - self._translation_since
        self.tolerance = 1.0 if t.patience <= 0 else 1.0 + min(1.0, max(0.0, waited / t.patience - 1.0))
        altitude, yaw, horizontal = (self.tolerance * x for x in thresholds)
        self._window.append((now, abs(e.z), abs(e.yaw), e.horizontal, e.z, *e.horizontal_world))
        while now - self._window[0][0] > t.settle_time:
            self._window.popleft()
        if abs(e.z) >= altitude or abs(e.yaw) >= yaw or e.horizontal >= horizontal:
            return False
        if now - self._window_start < t.settle_time:
            return False
        window = np.array(self._window)
        mean = np.mean(window[:, 1:4], axis=0)
        # and not passing through: over the window the drone moved less than a threshold
        moved = window[-1, 4:] - window[0, 4:]
        still = abs(moved[0]) < altitude and math.hypot(moved[1], moved[2]) < horizontal
        return bool(still and mean[0] < altitude and mean[1] < yaw and mean[2] < horizontal)

    def fly_direct(self, pose: PoseEstimate, target: Target, dt: float) -> Tuple[BodyVelocity, Errors]:
        """Straight at the target with no phases and no cruise limit: the horizontal PI up to its full
        limit (the wind estimate kept), the altitude P and the yaw PI together. For BACK_OFF, where
        getting away from the rotor in a gust beats a smooth cruise; not for the inspection itself."""
        e = Errors.between(pose, target)
        cruise = self.config.horizontal
        gains = dataclasses.replace(cruise, proportional_limit=0.0)  # 0: the full limit
        near = cruise.kp * e.horizontal < cruise.p_limit  # the wind is learnt near the target only, as in step
        world, self._xy_state = pi_control_2d(np.array(e.horizontal_world), self._xy_state, gains, dt, learn=near)
        yaw_rate, self._yaw_state = pi_control(e.yaw, self._yaw_state, self.config.yaw, dt)
        vx, vy = rotate_xy(float(world[0]), float(world[1]), -pose.yaw)
        return BodyVelocity(vx=float(vx), vy=float(vy), vz=float(p_control(e.z, self.config.altitude)),
                            yaw_rate=float(yaw_rate)), e

    def step(self, pose: PoseEstimate, target: Target, now: float, dt: float) -> Tuple[BodyVelocity, Phase, Errors]:
        t = self.config.thresholds
        e = Errors.between(pose, target)
        if self._station is None:
            self._station = np.asarray(pose.position[:2], dtype=float)
        yaw_threshold = math.radians(t.yaw_deg)
        fall = self.config.fallback_factor
        altitude, horizontal = target.tolerance * t.altitude, target.tolerance * t.horizontal
        z_ok, yaw_ok = abs(e.z) < altitude, abs(e.yaw) < yaw_threshold

        # transitions (at most one step back, or forward one phase per tick)
        if self.phase is Phase.ALTITUDE:
            if z_ok:
                self._enter(Phase.ROTATION)
        elif abs(e.z) > fall * altitude:
            self._enter(Phase.ALTITUDE)
        elif self.phase is Phase.ROTATION:
            if yaw_ok:
                self._enter(Phase.TRANSLATION)
        elif abs(e.yaw) > fall * yaw_threshold:
            self._enter(Phase.ROTATION)
        elif self.phase in (Phase.TRANSLATION, Phase.SETTLED):
            if self._inside_on_average(e, now, (altitude, yaw_threshold, horizontal)):
                self.phase = Phase.SETTLED
            elif self.phase is Phase.SETTLED and e.horizontal > fall * horizontal:
                self.phase = Phase.TRANSLATION

        # outputs
        vz = p_control(e.z, self.config.altitude)
        yaw_rate = 0.0
        if self.phase is not Phase.ALTITUDE:
            yaw_rate, self._yaw_state = pi_control(e.yaw, self._yaw_state, self.config.yaw, dt)
        if self.phase in (Phase.TRANSLATION, Phase.SETTLED):
            distance = e.horizontal
            horizontal, across = self._track_error(np.array(e.horizontal_world),
                                                   np.asarray(target.position[:2], dtype=float))
        else:  # station keeping until the translation
            horizontal = self._station - np.asarray(pose.position[:2], dtype=float)
            distance, across = float(np.hypot(*horizontal)), None
        world, self._xy_state = pi_control_2d(horizontal, self._xy_state, self.config.horizontal, dt,
                                              stalled=self._stalled(distance, now), across=across)
        vx, vy = rotate_xy(float(world[0]), float(world[1]), -pose.yaw)  # into the body frame
        return BodyVelocity(vx=float(vx), vy=float(vy), vz=float(vz), yaw_rate=float(yaw_rate)), self.phase, e
