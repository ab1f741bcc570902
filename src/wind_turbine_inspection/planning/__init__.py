"""Inspection planning, ROS-free: from one detection to a safe, visible, flyable set of waypoints.

    turbine = estimate_turbine(observation, camera, map_from_camera, config)   # back-projection at D
    plan = plan_inspection(turbine, config, home)                                # the paper's pattern
    check_plan(plan, turbine, config)                                           # raises PlanRejected
"""

from wind_turbine_inspection.planning.config import PlanningConfig, load_planning_config, with_standoff_margin
from wind_turbine_inspection.planning.estimate import Observation, estimate_turbine
from wind_turbine_inspection.planning.plan import Plan, PlannedWaypoint, WaypointKind, plan_inspection
from wind_turbine_inspection.planning.safety import PlanRejected, check_plan

__all__ = ["Observation", "Plan", "PlanRejected", "PlannedWaypoint", "PlanningConfig", "WaypointKind",
           "check_plan", "estimate_turbine", "load_planning_config", "plan_inspection", "with_standoff_margin"]
