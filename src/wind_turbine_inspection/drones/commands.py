"""What the controllers ask for, and the Twist each drone's driver expects for it.

Controllers speak `BodyVelocity`: a desired velocity in base_link (x forward, y left, z up, m/s)
and a yaw rate (rad/s, counter-clockwise). The drivers differ in what a geometry_msgs/Twist on
their cmd_vel means:

- bebop_autonomy and ardrone_autonomy read it as *fractions in [-1, 1]* of the maximum tilt, the
  maximum vertical speed and the maximum yaw rate configured on the drone (`NormalisedTilt`).
  A tilt is not a velocity: a quadrotor holding altitude at tilt theta accelerates at
  g*tan(theta) and is slowed by drag, so with linear drag k (1/s) it settles at
  v = g*tan(theta)/k. `NormalisedTilt` inverts that steady state: theta = atan(k*v/g). Drag alone
  takes 1/k seconds (2 s for the Bebop) to reach the speed; given the drone's measured velocity it
  closes an inner velocity loop instead, asking for the tilt that reaches the speed with the time
  constant `velocity_time_constant`: g*tan(theta) = (v_wanted - v)/tau + k*v.
- tum_simulator reads it as the velocity itself, in m/s and rad/s (`Velocity`).

Each mapping also interprets a Twist the way its drone does (`interpret`), which the built-in
simulator uses to fly as the real drone would.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Optional, Tuple

GRAVITY = 9.80665  # m/s^2


@dataclasses.dataclass(frozen=True)
class BodyVelocity:
    """A desired motion in base_link: vx forward, vy left, vz up (m/s), yaw_rate CCW (rad/s)."""

    vx: float = 0.0
    vy: float = 0.0
    vz: float = 0.0
    yaw_rate: float = 0.0

    def is_finite(self) -> bool:
        return all(math.isfinite(v) for v in (self.vx, self.vy, self.vz, self.yaw_rate))


@dataclasses.dataclass(frozen=True)
class TwistCommand:
    """The geometry_msgs/Twist fields a driver reads (the others are always zero)."""

    linear_x: float = 0.0
    linear_y: float = 0.0
    linear_z: float = 0.0
    angular_z: float = 0.0

    def is_zero(self) -> bool:
        return self.linear_x == 0.0 and self.linear_y == 0.0 and self.linear_z == 0.0 and self.angular_z == 0.0


@dataclasses.dataclass(frozen=True)
class TiltSetpoint:
    """How a tilt-commanded drone understands a Twist: the attitude and rates it will fly."""

    pitch_forward: float  # rad, nose down = positive = accelerate forward
    roll_left: float  # rad, positive = accelerate to the left
    vertical_speed: float  # m/s, up
    yaw_rate: float  # rad/s, CCW


@dataclasses.dataclass(frozen=True)
class VelocitySetpoint:
    """How a velocity-commanded drone understands a Twist."""

    vx: float
    vy: float
    vz: float
    yaw_rate: float


def _clamp(value: float, limit: float) -> float:
    if not math.isfinite(value):
        return 0.0
    return float(max(-limit, min(limit, value)))


@dataclasses.dataclass(frozen=True)
class NormalisedTilt:
    """Twist = fractions of max tilt / max vertical speed / max yaw rate (bebop_autonomy, ardrone_autonomy)."""

    max_tilt: float  # rad
    max_vertical_speed: float  # m/s
    max_yaw_rate: float  # rad/s
    linear_drag: float  # 1/s, k in dv/dt = g*tan(theta) - k*v
    velocity_time_constant: float = 0.6  # s, of the inner velocity loop when the velocity is measured

    def steady_speed(self, tilt: float) -> float:
        """The horizontal speed a constant tilt settles at."""
        return GRAVITY * math.tan(tilt) / self.linear_drag

    @property
    def max_horizontal_speed(self) -> float:
        return self.steady_speed(self.max_tilt)

    def to_twist(self, cmd: BodyVelocity, measured: Optional[BodyVelocity] = None) -> TwistCommand:
        """`measured`: the drone's body velocity now, for the inner velocity loop (None: steady state)."""
        def tilt_fraction(v: float, now: Optional[float]) -> float:
            wanted = _clamp(v, 1e6)
            if now is None or not math.isfinite(now):
                accel = self.linear_drag * wanted
            else:
                accel = (wanted - now) / self.velocity_time_constant + self.linear_drag * now
            return _clamp(math.atan(accel / GRAVITY) / self.max_tilt, 1.0)

        vx_now, vy_now = (measured.vx, measured.vy) if measured is not None else (None, None)
        return TwistCommand(linear_x=tilt_fraction(cmd.vx, vx_now), linear_y=tilt_fraction(cmd.vy, vy_now),
                            linear_z=_clamp(cmd.vz / self.max_vertical_speed, 1.0),
                            angular_z=_clamp(cmd.yaw_rate / self.max_yaw_rate, 1.0))

    def hold_velocity(self, pitch_forward: float, roll_left: float) -> Tuple[float, float]:
        """The body velocity command that, with the drone at rest (measured velocity 0), flies this
        tilt: what holds it against the present wind when the autopilot's hover holds it there now."""
        def one(tilt: float) -> float:
            limited = _clamp(tilt, self.max_tilt) if math.isfinite(tilt) else 0.0
            return self.velocity_time_constant * GRAVITY * math.tan(limited)
        return one(pitch_forward), one(roll_left)

    def tilt_load(self, pitch_forward: float, roll_left: float) -> float:
        """The share of the tilt limit flown, axis by axis (the drivers clamp each fraction on its own):
        max |tan(tilt)| / tan(max tilt), so 1 is the most horizontal force the drone may use. Hovering
        in a steady wind it is the wind's load; at 1 a stronger gust carries the drone off."""
        return max(abs(math.tan(pitch_forward)), abs(math.tan(roll_left))) / math.tan(self.max_tilt)

    def interpret(self, twist: TwistCommand) -> TiltSetpoint:
        """The drone's side: out-of-range or non-finite fractions are clamped, as the drivers do."""
        return TiltSetpoint(pitch_forward=_clamp(twist.linear_x, 1.0) * self.max_tilt,
                            roll_left=_clamp(twist.linear_y, 1.0) * self.max_tilt,
                            vertical_speed=_clamp(twist.linear_z, 1.0) * self.max_vertical_speed,
                            yaw_rate=_clamp(twist.angular_z, 1.0) * self.max_yaw_rate)


@dataclasses.dataclass(frozen=True)
class Velocity:
    """Twist = velocity in m/s and rad/s, limited (tum_simulator)."""

    max_horizontal_speed: float  # m/s, per axis
    max_vertical_speed: float  # m/s
    max_yaw_rate: float  # rad/s

    def to_twist(self, cmd: BodyVelocity, measured: Optional[BodyVelocity] = None) -> TwistCommand:
        """`measured` is ignored: the simulator's own controller holds the velocity."""
        return TwistCommand(linear_x=_clamp(cmd.vx, self.max_horizontal_speed),
                            linear_y=_clamp(cmd.vy, self.max_horizontal_speed),
                            linear_z=_clamp(cmd.vz, self.max_vertical_speed),
                            angular_z=_clamp(cmd.yaw_rate, self.max_yaw_rate))

    def hold_velocity(self, pitch_forward: float, roll_left: float) -> Tuple[float, float]:
        """A velocity-commanded drone's own loop holds it against the wind at a zero command."""
        return 0.0, 0.0

    def interpret(self, twist: TwistCommand) -> VelocitySetpoint:
        return VelocitySetpoint(vx=_clamp(twist.linear_x, self.max_horizontal_speed),
                                vy=_clamp(twist.linear_y, self.max_horizontal_speed),
                                vz=_clamp(twist.linear_z, self.max_vertical_speed),
                                yaw_rate=_clamp(twist.angular_z, self.max_yaw_rate))
