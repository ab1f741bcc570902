"""Reading the nodes' configuration from the ROS parameter server, with clear errors."""

from __future__ import annotations

import rospy

from wind_turbine_inspection.drones import DroneAdapter, adapter_from_mapping
from wind_turbine_inspection.schema import ConfigError


def drone_adapter_from_params(param: str = "/drone") -> DroneAdapter:
    """The adapter for the drone configuration that inspection.launch loads into `param`."""
    if not rospy.has_param(param):
        raise ConfigError(param, "no drone configuration on the parameter server "
                                 "(inspection.launch loads config/drones/<drone>.yaml there)")
    return adapter_from_mapping(rospy.get_param(param), path=param)
