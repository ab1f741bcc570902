"""Drone adapters: one vocabulary over bebop_autonomy, ardrone_autonomy and tum_simulator.

    adapter = load_adapter("bebop2")            # config/drones/bebop2.yaml
    twist = adapter.command(BodyVelocity(vx=0.5))
    state = adapter.flying_state(msg)           # FlyingState.HOVERING, ...
"""

from __future__ import annotations

import os
from typing import Mapping, Union

from wind_turbine_inspection.drones.adapter import DroneAdapter
from wind_turbine_inspection.drones.ardrone2 import ArDrone2Adapter
from wind_turbine_inspection.drones.bebop2 import Bebop2Adapter
from wind_turbine_inspection.drones.commands import BodyVelocity, TwistCommand
from wind_turbine_inspection.drones.config import DroneConfig
from wind_turbine_inspection.drones.flying_state import FlyingState
from wind_turbine_inspection.drones.tum_sim import TumSimAdapter
from wind_turbine_inspection.paths import resolve_config_file
from wind_turbine_inspection.schema import ConfigError, from_mapping, load_yaml

ADAPTERS = {cls.adapter_name: cls for cls in (Bebop2Adapter, ArDrone2Adapter, TumSimAdapter)}
DRONE_NAMES = tuple(ADAPTERS)


def adapter_from_config(config: DroneConfig) -> DroneAdapter:
    return ADAPTERS[config.adapter](config)


def adapter_from_mapping(data: Mapping, path: str = "drone") -> DroneAdapter:
    """From a mapping such as the ROS parameters that launch files load from config/drones/*.yaml."""
    return adapter_from_config(from_mapping(DroneConfig, data, path))


def load_adapter(name_or_path: Union[str, os.PathLike]) -> DroneAdapter:
    """`bebop2`, `ardrone2`, `tum_sim` (config/drones/<name>.yaml) or the path of a drone YAML file."""
    path = resolve_config_file(name_or_path, "drones")
    if not path.is_file() and os.fspath(name_or_path) == path.stem:
        raise ConfigError("drone", f"unknown drone {os.fspath(name_or_path)!r} (known: {', '.join(DRONE_NAMES)})")
    return adapter_from_config(load_yaml(DroneConfig, path))


__all__ = ["ADAPTERS", "DRONE_NAMES", "BodyVelocity", "DroneAdapter", "DroneConfig", "FlyingState",
           "TwistCommand", "adapter_from_config", "adapter_from_mapping", "load_adapter"]
