"""Controller gains and thresholds (config/control.yaml), validated: a negative or missing gain is
rejected with its name rather than flying a drone the wrong way."""

from __future__ import annotations

import dataclasses
import os
from typing import Optional, Union

from wind_turbine_inspection.paths import resolve_config_file
from wind_turbine_inspection.schema import load_yaml, require


@dataclasses.dataclass(frozen=True)
class PGains:
    kp: float  # output per unit of error
    limit: float  # output saturation (absolute)

    def validate(self) -> None:
        require(self.kp > 0.0, "kp", f"must be > 0, got {self.kp}")
        require(self.limit > 0.0, "limit", f"must be > 0, got {self.limit}")


@dataclasses.dataclass(frozen=True)
class PIGains:
    kp: float
    ki: float  # output per unit of error-second
    limit: float  # output saturation
    integral_limit: float  # |ki * integral| never exceeds this (anti-windup)
    # |kp * error| is saturated here first (a cruise speed), so the integral can still push past it
    # against a steady disturbance (wind) up to `limit`; 0 = limit
    proportional_limit: float = 0.0

    def validate(self) -> None:
        require(self.kp > 0.0, "kp", f"must be > 0, got {self.kp}")
        require(self.ki >= 0.0, "ki", f"must be >= 0, got {self.ki}")
        require(self.limit > 0.0, "limit", f"must be > 0, got {self.limit}")
        require(0.0 <= self.integral_limit <= self.limit, "integral_limit", "must be within 0..limit")
        require(0.0 <= self.proportional_limit <= self.limit, "proportional_limit", "must be within 0..limit")

    @property
    def p_limit(self) -> float:
        return self.proportional_limit or self.limit


@dataclasses.dataclass(frozen=True)
class Thresholds:
    altitude: float  # m, |dz| that counts as reached
    yaw_deg: float  # deg
    horizontal: float  # m
    settle_time: float  # s all three must hold together before the waypoint counts as reached
    # s of TRANSLATION without settling after which the thresholds widen, linearly up to twice
    # themselves after twice this time (gusts the drone cannot hold 15 cm in); 0: never
    patience: float = 20.0

    def validate(self) -> None:
        for name in ("altitude", "yaw_deg", "horizontal"):
            require(getattr(self, name) > 0.0, name, "must be > 0")
        require(self.settle_time >= 0.0, "settle_time", "must be >= 0")
        require(self.patience >= 0.0, "patience", "must be >= 0")


@dataclasses.dataclass(frozen=True)
class ControlConfig:
    altitude: PGains  # vertical speed (m/s) from the altitude error (the paper's ALTITUDE P)
    yaw: PIGains  # yaw rate (rad/s) from the yaw error (ROTATION PI)
    horizontal: PIGains  # horizontal speed (m/s) from the position error (TRANSLATION PI)
    thresholds: Thresholds
    rate_hz: float = 20.0  # control loop and command rate (the Bebop hovers after 0.2 s without one)
    # A phase falls back to an earlier one when that error grows past this multiple of its threshold.
    fallback_factor: float = 3.0

    def validate(self) -> None:
        require(self.rate_hz >= 10.0, "rate_hz", "must be >= 10 Hz (the Bebop's 0.2 s timeout needs two per window)")
        require(self.fallback_factor > 1.0, "fallback_factor", "must be > 1")


def load_control_config(name_or_path: Optional[Union[str, os.PathLike]] = None) -> ControlConfig:
    """config/control.yaml by default, or the given file."""
    return load_yaml(ControlConfig, resolve_config_file(name_or_path or "control", ""))
