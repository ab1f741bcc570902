"""Quadrotor kinematics good enough for control work, driven the way the real driver drives it.

The drone receives TwistCommands and interprets them through its adapter (tilt fractions for the
Parrot drivers, velocities for tum_simulator). Tilt -> acceleration g*tan(tilt) with a first-order
attitude lag and linear drag against the air (so wind pushes it); vertical speed and yaw rate
follow their commands with first-order lags. The autopilot's hover mode (an all-zero Twist, or
the Bebop's 0.2 s cmd_vel timeout) brakes the ground speed to zero and holds altitude and
heading, as the real drones do with their optical-flow position hold.

Flying states: LANDED -> (takeoff) TAKING_OFF (spin-up, climb to about 1 m) -> HOVERING / FLYING
-> (land) LANDING -> LANDED; EMERGENCY cuts the motors (free fall, then LANDED on the ground).
"""

from __future__ import annotations

import dataclasses
import math
from typing import Optional

import numpy as np

from wind_turbine_inspection.drones import DroneAdapter, FlyingState, TwistCommand
from wind_turbine_inspection.drones.commands import GRAVITY, TiltSetpoint, VelocitySetpoint
from wind_turbine_inspection.geometry import Transform
from wind_turbine_inspection.sim.sim_config import AirframeConfig

# bebop_autonomy sends the hover command when every Twist field is below this (its CompareTwists).
_ZERO_TWIST = 1e-3


@dataclasses.dataclass
class QuadrotorState:
    position: np.ndarray  # world, m (base_link origin)
    velocity: np.ndarray  # world, m/s
    yaw: float  # rad
    pitch_forward: float = 0.0  # rad, nose down positive (accelerates forward)
    roll_left: float = 0.0  # rad, positive accelerates to the left
    vertical_speed: float = 0.0
    yaw_rate: float = 0.0
    flying_state: FlyingState = FlyingState.LANDED

    def pose(self) -> Transform:
        """world <- base_link. REP-103 body axes: +roll about x = right side down, +pitch about y = nose down."""
        return Transform.from_xyz_rpy(self.position, (-self.roll_left, self.pitch_forward, self.yaw))

    def level_pose(self) -> Transform:
        """world <- base_link without roll and pitch (what a stabilised camera is mounted on)."""
        return Transform.from_xyz_yaw(self.position, self.yaw)


class Quadrotor:
    def __init__(self, adapter: DroneAdapter, airframe: AirframeConfig, takeoff_pose: Transform):
        self.adapter = adapter
        self.params = airframe
        command = adapter.config.command
        self.linear_drag = command.linear_drag if command.linear_drag is not None else 0.5
        self.max_tilt = math.radians(command.max_tilt_deg if command.max_tilt_deg is not None else 20.0)
        self.state = QuadrotorState(position=np.array(takeoff_pose.translation, dtype=float), velocity=np.zeros(3),
                                    yaw=takeoff_pose.yaw)
        self.ground_z = float(takeoff_pose.translation[2])
        self._twist = TwistCommand()
        self._twist_time: Optional[float] = None
        self._phase_started = 0.0

    # --- inputs -----------------------------------------------------------------------------------

    def receive(self, twist: TwistCommand, now: float) -> None:
        self._twist = twist
        self._twist_time = now

    def takeoff(self, now: float) -> bool:
        if self.state.flying_state is not FlyingState.LANDED:
            return False
        self._set_state(FlyingState.TAKING_OFF, now)
        return True

    def land(self, now: float) -> bool:
        if not (self.state.flying_state.airborne or self.state.flying_state is FlyingState.TAKING_OFF):
            return False
        self._set_state(FlyingState.LANDING, now)
        return True

    def emergency(self, now: float) -> None:
        if self.state.flying_state is not FlyingState.LANDED:
            self._set_state(FlyingState.EMERGENCY, now)

    def _set_state(self, state: FlyingState, now: float) -> None:
        self.state.flying_state = state
        self._phase_started = now

    # --- the autopilot's view of the command ------------------------------------------------------

    def hover_mode(self, now: float) -> bool:
        """True when the drone's own autopilot holds position instead of flying our command."""
        command = self.adapter.config.command
        if self._twist_time is None:
            return True
        if command.timeout is not None and now - self._twist_time > command.timeout:
            return True  # bebop_autonomy: no cmd_vel for ~cmd_vel_timeout
        if command.semantics == "normalised_tilt":
            t = self._twist
            zero = max(abs(t.linear_x), abs(t.linear_y), abs(t.linear_z), abs(t.angular_z)) < _ZERO_TWIST
            return zero  # both Parrot drivers switch to hover on an all-zero Twist
        return False

    # --- dynamics ---------------------------------------------------------------------------------

    def step(self, dt: float, now: float, wind: np.ndarray) -> None:
        s, p = self.state, self.params
        if s.flying_state is FlyingState.LANDED:
            s.velocity[:] = 0.0
            s.pitch_forward = s.roll_left = s.vertical_speed = s.yaw_rate = 0.0
            s.position[2] = self.ground_z
            return
        if s.flying_state is FlyingState.EMERGENCY:
            s.velocity[2] -= GRAVITY * dt
            s.position += s.velocity * dt
            if s.position[2] <= self.ground_z:
                s.position[2] = self.ground_z
                self._set_state(FlyingState.LANDED, now)
                s.velocity[:] = 0.0
            return

        target_vz, target_yaw_rate = 0.0, 0.0
        hovering = True
        if s.flying_state is FlyingState.TAKING_OFF:
            to_go = p.takeoff_height - (s.position[2] - self.ground_z)
            if now - self._phase_started >= p.spin_up_time:
                # climb, slowing down on the way so the climb ends at the takeoff height
                target_vz = min(p.takeoff_speed, max(0.0, to_go) / (2.0 * p.vertical_time_constant))
            if to_go < 0.02:
                target_vz = 0.0
                self._set_state(FlyingState.HOVERING, now)
            tilt_target = self._hover_tilt(wind)
        elif s.flying_state is FlyingState.LANDING:
            target_vz = -p.landing_speed
            tilt_target = self._hover_tilt(wind)
        else:
            hovering = self.hover_mode(now)
            if hovering:
                tilt_target = self._hover_tilt(wind)
            else:
                setpoint = self.adapter.interpret(self._twist)
                target_vz, target_yaw_rate = setpoint.vertical_speed if isinstance(setpoint, TiltSetpoint) \
                    else setpoint.vz, setpoint.yaw_rate
                tilt_target = self._tilt_for(setpoint, wind)

        # attitude, vertical speed, yaw rate: first-order responses
        a = min(1.0, dt / p.attitude_time_constant)
        s.pitch_forward += (tilt_target[0] - s.pitch_forward) * a
        s.roll_left += (tilt_target[1] - s.roll_left) * a
        s.vertical_speed += (target_vz - s.vertical_speed) * min(1.0, dt / p.vertical_time_constant)
        s.yaw_rate += (target_yaw_rate - s.yaw_rate) * min(1.0, dt / p.yaw_time_constant)

        # horizontal: tilt accelerates, drag acts on the speed through the air
        c, si = math.cos(s.yaw), math.sin(s.yaw)
        ax_body, ay_body = GRAVITY * math.tan(s.pitch_forward), GRAVITY * math.tan(s.roll_left)
        accel = np.array([c * ax_body - si * ay_body, si * ax_body + c * ay_body])
        air = s.velocity[:2] - wind[:2]
        accel -= self.linear_drag * air
        s.velocity[:2] += accel * dt
        s.velocity[2] = s.vertical_speed
        s.position += s.velocity * dt
        s.yaw = (s.yaw + s.yaw_rate * dt + math.pi) % (2 * math.pi) - math.pi

        if s.position[2] <= self.ground_z:
            s.position[2] = self.ground_z
            s.velocity[2] = max(0.0, s.velocity[2])
            s.vertical_speed = max(0.0, s.vertical_speed)
            if s.flying_state is FlyingState.LANDING:
                self._set_state(FlyingState.LANDED, now)
                s.velocity[:] = 0.0
                return
        if s.flying_state.airborne:  # the drivers report hovering while the autopilot holds position
            s.flying_state = FlyingState.HOVERING if hovering else FlyingState.FLYING

    def _tilt_for(self, setpoint, wind: np.ndarray):
        """(pitch_forward, roll_left) the drone flies for a setpoint."""
        if isinstance(setpoint, TiltSetpoint):
            return setpoint.pitch_forward, setpoint.roll_left
        assert isinstance(setpoint, VelocitySetpoint)
        # tum_simulator's controller: reach the velocity (heading frame) with a first-order response
        s = self.state
        c, si = math.cos(s.yaw), math.sin(s.yaw)
        target = np.array([c * setpoint.vx - si * setpoint.vy, si * setpoint.vx + c * setpoint.vy])
        accel = (target - s.velocity[:2]) / self.params.velocity_time_constant
        return self._tilt_for_accel(accel, wind)

    def _hover_tilt(self, wind: np.ndarray):
        """The autopilot's position hold: brake the ground speed to zero against the wind."""
        accel = -self.state.velocity[:2] / self.params.hover_brake_time_constant
        return self._tilt_for_accel(accel, wind)

    def _tilt_for_accel(self, accel_world: np.ndarray, wind: np.ndarray):
        s = self.state
        need = accel_world + self.linear_drag * (s.velocity[:2] - wind[:2])
        c, si = math.cos(s.yaw), math.sin(s.yaw)
        forward, left = c * need[0] + si * need[1], -si * need[0] + c * need[1]
        limit = self.max_tilt
        return (max(-limit, min(limit, math.atan(forward / GRAVITY))),
                max(-limit, min(limit, math.atan(left / GRAVITY))))
