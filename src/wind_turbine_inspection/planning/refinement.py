"""The plan refined in flight from the close views at its VIEW waypoints: the rotor plane measured
(rotor_plane.py), the model turned to face it with the measurement's doubt, the blades re-planned
from the next waypoint on (plan.py: continued_plan) and checked from where the drone is. Anything
refused leaves the plan flown as it was: the first plan's wider doubt already keeps its standoff
for the rotors it could not tell apart."""

from __future__ import annotations

import dataclasses
import math
from typing import Optional, Sequence

from wind_turbine_inspection.geometry import PinholeCamera
from wind_turbine_inspection.planning.config import PlanningConfig
from wind_turbine_inspection.planning.plan import Plan, continued_plan
from wind_turbine_inspection.planning.rotor_plane import CloseView, RotorPlaneMeasurement, facing, measure_rotor_plane
from wind_turbine_inspection.planning.safety import PlanRejected, check_plan


@dataclasses.dataclass(frozen=True)
class Refinement:
    ok: bool
    message: str  # what was measured and planned, or why the plan stays
    measurement: Optional[RotorPlaneMeasurement] = None
    plan: Optional[Plan] = None  # the refined plan, when ok


def refine_plan(plan: Plan, config: PlanningConfig, home: Sequence[float], camera: PinholeCamera,
                views: Sequence[CloseView], resume: int, start: Sequence[float]) -> Refinement:
    """`plan` was planned with `config` (its standoff margin included); `resume` is the index of the
    next waypoint to fly, `start` where the drone is now (map)."""
    if not 0 < resume <= len(plan.waypoints):
        return Refinement(False, f"resume index {resume} is outside the plan's 1..{len(plan.waypoints)}")
    settings = config.rotor_plane_measurement
    measurement = measure_rotor_plane(plan.turbine, camera, views, settings)
    if not measurement.ok:
        return Refinement(False, f"rotor plane not measured: {measurement.reason}", measurement)
    doubt = settings.measured_yaw_margin_deg if len(measurement.blades) > 1 else settings.single_axis_yaw_margin_deg
    turbine = facing(plan.turbine, measurement.normal, math.radians(doubt))
    refined = continued_plan(plan, turbine, config, home, resume)
    remaining = dataclasses.replace(refined, waypoints=refined.waypoints[resume:])
    try:
        check_plan(remaining, config, home=home, start=start)
    except PlanRejected as err:
        where = f"waypoint {err.waypoint + resume}" if err.waypoint >= 0 else "plan"
        return Refinement(False, f"rotor plane measured ({measurement.reason}) but the re-planned {where} is "
                                 f"refused: {err.reason}", measurement)
    return Refinement(True, f"rotor plane measured: {measurement.reason}; {len(refined.waypoints) - resume} "
                            f"waypoints re-planned from waypoint {resume}, doubt {doubt:g} deg", measurement,
                     refined)
