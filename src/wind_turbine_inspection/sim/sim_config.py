"""The schema of config/drones/sim.yaml: the simulated quadrotor's dynamics and sensors."""

from __future__ import annotations

import dataclasses
from typing import Dict, Literal

from wind_turbine_inspection.paths import config_path
from wind_turbine_inspection.schema import load_yaml, require


@dataclasses.dataclass(frozen=True)
class AirframeConfig:
    attitude_time_constant: float = 0.15
    vertical_time_constant: float = 0.3
    yaw_time_constant: float = 0.2
    velocity_time_constant: float = 0.6
    hover_brake_time_constant: float = 0.8
    takeoff_height: float = 1.0
    takeoff_speed: float = 0.7
    landing_speed: float = 0.5
    spin_up_time: float = 0.8

    def validate(self) -> None:
        for field in dataclasses.fields(self):
            require(getattr(self, field.name) > 0, field.name, "must be > 0")


@dataclasses.dataclass(frozen=True)
class BatteryConfig:
    flight_minutes: float = 22.0
    start_percent: float = 100.0

    def validate(self) -> None:
        require(self.flight_minutes > 0, "flight_minutes", "must be > 0")
        require(0.0 <= self.start_percent <= 100.0, "start_percent", "must be within 0..100")


@dataclasses.dataclass(frozen=True)
class InterfaceSensors:
    camera_stabilised: bool
    odometry_rate_hz: float  # 0 = the interface has no odometry

    def validate(self) -> None:
        require(self.odometry_rate_hz >= 0, "odometry_rate_hz", "must be >= 0")


@dataclasses.dataclass(frozen=True)
class SimConfig:
    interface: Literal["bebop2", "ardrone2", "tum_sim"]
    interfaces: Dict[str, InterfaceSensors]
    physics_rate_hz: float = 200.0
    clock_rate_hz: float = 100.0
    ground_truth_rate_hz: float = 100.0
    state_rate_hz: float = 5.0
    airframe: AirframeConfig = AirframeConfig()
    battery: BatteryConfig = BatteryConfig()

    def validate(self) -> None:
        require(self.physics_rate_hz >= 50.0, "physics_rate_hz", "must be >= 50 Hz")
        for name in ("clock_rate_hz", "ground_truth_rate_hz", "state_rate_hz"):
            value = getattr(self, name)
            require(0 < value <= self.physics_rate_hz, name, "must be in (0, physics_rate_hz]")
        for name in ("bebop2", "ardrone2", "tum_sim"):
            require(name in self.interfaces, f"interfaces.{name}", "missing")

    def sensors(self, interface: str) -> InterfaceSensors:
        return self.interfaces[interface]


def load_sim_config(path=None) -> SimConfig:
    return load_yaml(SimConfig, path or config_path("drones", "sim.yaml"))
