"""Checks a plan must pass before anyone flies it: finite numbers, altitude limits, the geofence, and the
clearance from the modelled turbine (blades, hub, nacelle, tower) at every waypoint and along every
straight transit between consecutive waypoints, from the drone's position at planning time."""

from __future__ import annotations

import math
from typing import Optional, Sequence

import numpy as np

from wind_turbine_inspection.planning.config import PlanningConfig
from wind_turbine_inspection.planning.plan import Plan


class PlanRejected(ValueError):
    """The plan is unsafe; `waypoint` is the index of the first offending waypoint (-1: the plan as a whole)."""

    def __init__(self, waypoint: int, reason: str):
        self.waypoint = waypoint
        self.reason = reason
        where = f"waypoint {waypoint}" if waypoint >= 0 else "plan"
        super().__init__(f"{where}: {reason}")


def check_plan(plan: Plan, config: PlanningConfig, home: Sequence[float],
               start: Optional[Sequence[float]] = None) -> None:
    """Raise PlanRejected naming the first waypoint that breaks a rule; `start` is where the drone is now."""
    if not plan.waypoints:
        raise PlanRejected(-1, "no waypoints")
    home = np.asarray(home, dtype=float)
    positions = plan.positions
    turbine = plan.turbine
    for i, waypoint in enumerate(plan.waypoints):
        p = positions[i]
        if not (np.all(np.isfinite(p)) and math.isfinite(waypoint.yaw)):
            raise PlanRejected(i, "non-finite position or yaw")
        altitude = p[2] - config.ground_z
        if altitude < config.min_altitude:
            raise PlanRejected(i, f"{altitude:.2f} m above the ground, below the {config.min_altitude:g} m minimum")
        if altitude > config.max_altitude:
            raise PlanRejected(i, f"{altitude:.2f} m above the ground, above the {config.max_altitude:g} m maximum")
        horizontal = float(np.hypot(*(p[:2] - home[:2])))
        if horizontal > config.geofence_radius:
            raise PlanRejected(i, f"{horizontal:.1f} m from home, outside the {config.geofence_radius:g} m geofence")
        part, clearance = turbine.nearest_part(p)
        if clearance < config.min_clearance:
            raise PlanRejected(i, f"{clearance:.2f} m from the {part}, less than the {config.min_clearance:g} m "
                                  "clearance")
    previous = np.asarray(start, dtype=float) if start is not None else None
    for i in range(len(positions)):
        if previous is not None:
            clearance = turbine.segment_clearance(previous, positions[i])
            if clearance < config.min_clearance:
                raise PlanRejected(i, f"the transit to it passes {clearance:.2f} m from the turbine, less than "
                                      f"the {config.min_clearance:g} m clearance")
        previous = positions[i]
