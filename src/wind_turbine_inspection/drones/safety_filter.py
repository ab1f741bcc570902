"""Limits enforced in the adapter layer, whatever the controller asks (issue 9): maximum speeds and
yaw rate, an altitude band and a geofence around home. The last check before a command reaches the
driver, and independent of the mission's own reasoning, so a bug upstream cannot fly the drone out
of its box.

At the geofence and the altitude limits only the component that would carry the drone further out
is removed (with a margin where it starts to fade), so the drone can always fly back in.

The speed limit is on the ground speed. In wind a velocity command is partly an air speed (the
controller's integral holds the drone against the wind), so capping the command at the ground speed
limit would leave the drone unable to hold its position in a wind above it. With the measured
velocity at hand the command may reach `max_horizontal_command`, and any push along the motion is
removed while the drone moves faster than `max_horizontal_speed`; without it, the command itself is
capped at `max_horizontal_speed`.
"""

from __future__ import annotations

import dataclasses
import math
import os
from typing import Optional, Sequence, Tuple, Union

import numpy as np

from wind_turbine_inspection.drones.commands import BodyVelocity
from wind_turbine_inspection.geometry import rotate_xy
from wind_turbine_inspection.paths import resolve_config_file
from wind_turbine_inspection.schema import load_yaml, require


@dataclasses.dataclass(frozen=True)
class SafetyLimits:
    max_horizontal_speed: float = 1.0  # m/s over the ground
    max_horizontal_command: float = 2.5  # m/s, the most a command asks (against the wind) when the speed is measured
    max_vertical_speed: float = 0.7  # m/s
    max_yaw_rate_deg: float = 45.0  # deg/s
    geofence_radius: float = 60.0  # m, horizontal, around home
    max_altitude: float = 40.0  # m above the ground (the takeoff spot)
    min_altitude: float = 0.5  # m above the ground while flying (takeoff and landing are the driver's)
    margin: float = 2.0  # m inside the limits where the outward speed starts to be cut

    def validate(self) -> None:
        for name in ("max_horizontal_speed", "max_vertical_speed", "max_yaw_rate_deg", "geofence_radius",
                     "max_altitude", "margin"):
            require(getattr(self, name) > 0, name, "must be > 0")
        require(0 <= self.min_altitude < self.max_altitude, "min_altitude", "must be within 0..max_altitude")
        require(self.max_horizontal_command >= self.max_horizontal_speed, "max_horizontal_command",
                "must be >= max_horizontal_speed")


def load_safety_limits(name_or_path: Optional[Union[str, os.PathLike]] = None) -> SafetyLimits:
    return load_yaml(SafetyLimits, resolve_config_file(name_or_path or "safety", ""))


class SafetyFilter:
    def __init__(self, limits: SafetyLimits, home_xy: Sequence[float], ground_z: float):
        self.limits = limits
        self.home = np.asarray(home_xy, dtype=float)[:2]
        self.ground_z = float(ground_z)

    def filter(self, cmd: BodyVelocity, position: Optional[Sequence[float]] = None, yaw: Optional[float] = None,
               measured: Optional[BodyVelocity] = None) -> Tuple[BodyVelocity, Optional[str]]:
        """The command within the limits, and why it was changed (None when it was not).
        `measured`: the drone's velocity over the ground now, in the body frame."""
        limits, reasons = self.limits, []
        if not cmd.is_finite():
            return BodyVelocity(), "non-finite command: hover"
        v = np.array([cmd.vx, cmd.vy])
        cap = limits.max_horizontal_speed
        if measured is not None and measured.is_finite():
            cap = limits.max_horizontal_command
            ground = np.array([measured.vx, measured.vy])
            ground_speed = float(np.linalg.norm(ground))
            if ground_speed > limits.max_horizontal_speed:
                direction = ground / ground_speed
                along = float(v @ direction)
                if along > 0:
                    v -= direction * along
                    reasons.append(f"ground speed {ground_speed:.2f} m/s over {limits.max_horizontal_speed:g}: "
                                   "no push along the motion")
        speed = float(np.linalg.norm(v))
        if speed > cap:
            v *= cap / speed
            reasons.append(f"horizontal speed {speed:.2f} m/s capped at {cap:g}")
        vz = max(-limits.max_vertical_speed, min(limits.max_vertical_speed, cmd.vz))
        if vz != cmd.vz:
            reasons.append(f"vertical speed {cmd.vz:.2f} m/s capped")
        yaw_limit = math.radians(limits.max_yaw_rate_deg)
        yaw_rate = max(-yaw_limit, min(yaw_limit, cmd.yaw_rate))
        if yaw_rate != cmd.yaw_rate:
            reasons.append("yaw rate capped")
        if position is not None and yaw is not None and all(math.isfinite(p) for p in (*position, yaw)):
            world = np.array(rotate_xy(v[0], v[1], yaw))
            offset = np.asarray(position[:2], dtype=float) - self.home
            distance = float(np.linalg.norm(offset))
            if distance > limits.geofence_radius - limits.margin and distance > 1e-6:
                outward_dir = offset / distance
                outward = float(world @ outward_dir)
                if outward > 0:
                    keep = max(0.0, (limits.geofence_radius - distance) / limits.margin)
                    world -= outward_dir * outward * (1.0 - keep)
                    reasons.append(f"{distance:.1f} m from home: outward speed cut at the geofence")
            v = np.array(rotate_xy(float(world[0]), float(world[1]), -yaw))
            altitude = float(position[2]) - self.ground_z
            if vz > 0 and altitude > limits.max_altitude - limits.margin:
                vz *= max(0.0, (limits.max_altitude - altitude) / limits.margin)
                reasons.append(f"at {altitude:.1f} m: climb cut at the ceiling")
            if vz < 0 and altitude < limits.min_altitude + limits.margin / 4:
                vz *= max(0.0, (altitude - limits.min_altitude) / (limits.margin / 4))
                reasons.append(f"at {altitude:.1f} m: descent cut at the floor")
        out = BodyVelocity(vx=float(v[0]), vy=float(v[1]), vz=float(vz), yaw_rate=float(yaw_rate))
        return out, ("; ".join(reasons) or None)
