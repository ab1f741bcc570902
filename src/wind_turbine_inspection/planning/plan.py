"""The paper's inspection pattern on an (estimated) turbine: the hub, then for each blade the points
along it out to the tip and back to the hub, facing the rotor so the camera looks perpendicular to
the blade surface; a HOME point at the end. Each point is `standoff` in front of the surface it
inspects (the modelled hub sphere, or the blade as a rod as thick as its chord): the standoff is
the clearance kept, not a distance from the blade's axis; a point r across the rotor from the hub
stands r sin(facing_uncertainty) farther off, so the standoff holds for a rotor that faces up to the
estimate's uncertainty away from the estimate (a yaw turns the plane about the hub's vertical).

With `rotor_plane_measurement.fly` the close views follow the first HUB point (VIEW points, no
photo); the mission measures the rotor plane from them and `continued_plan` re-plans the blades on
the turned model, keeping what was flown (planning/rotor_plane.py)."""

from __future__ import annotations

import dataclasses
import enum
import math
from typing import List, Optional, Sequence, Tuple

import numpy as np

from wind_turbine_inspection.geometry import TurbineModel
from wind_turbine_inspection.planning.config import PlanningConfig


class WaypointKind(enum.IntEnum):
    """The same values as the Waypoint message's constants."""

    HUB = 0
    BLADE_MID = 1
    BLADE_TIP = 2
    TRANSIT = 3
    HOME = 4
    VIEW = 5  # a close view at the hub waypoint, to measure the rotor plane (rotor_plane.py)


@dataclasses.dataclass(frozen=True)
class PlannedWaypoint:
    position: Tuple[float, float, float]  # base_link target, map frame
    yaw: float  # rad
    kind: WaypointKind
    blade: int = -1
    capture: bool = False


@dataclasses.dataclass(frozen=True)
class Plan:
    turbine: TurbineModel
    standoff: float
    distance_to_hub: float
    waypoints: Tuple[PlannedWaypoint, ...]

    @property
    def positions(self) -> np.ndarray:
        return np.array([w.position for w in self.waypoints])


def blade_fractions(points_per_blade: int) -> Sequence[float]:
    """Where along the blade the inspection points are: evenly out to the tip (2 -> mid, tip)."""
    return [(k + 1) / points_per_blade for k in range(points_per_blade)]


def with_back_off_transits(waypoints: List[PlannedWaypoint], normal: np.ndarray,
                           min_step: float = 0.05) -> List[PlannedWaypoint]:
    """A TRANSIT point before every leg that ends farther out from the rotor than it starts.

    Each waypoint keeps the standoff from its own surface (a thin tip lets the drone nearer the
    rotor plane than the spinner does). The paper's waypoint machine flies altitude first, then
    translation, so the vertical leg from a tip back to the hub would pass the spinner at the tip's
    depth, a few tenths of a metre inside the standoff. Backing off to the next point's depth
    first keeps every leg at the larger depth of its two ends.
    """
    out = [waypoints[0]] if waypoints else []
    for previous, target in zip(waypoints, waypoints[1:]):
        outward = float(np.dot(np.asarray(target.position) - np.asarray(previous.position), normal))
        if outward > min_step:
            p = np.asarray(previous.position, dtype=float) + normal * outward
            out.append(PlannedWaypoint((float(p[0]), float(p[1]), float(p[2])), previous.yaw, WaypointKind.TRANSIT,
                                       previous.blade, False))
        out.append(target)
    return out


def plan_inspection(turbine: TurbineModel, config: PlanningConfig,
                    home: Optional[Sequence[float]] = None) -> Plan:
    normal = turbine.normal
    facing = math.atan2(-normal[1], -normal[0])

    doubt = math.sin(turbine.facing_uncertainty)

    def front(point, surface: float) -> Tuple[float, float, float]:
        across = abs(float((np.asarray(point, dtype=float) - turbine.hub) @ turbine.right))
        p = np.asarray(point, dtype=float) + normal * (config.standoff + surface + across * doubt)
        return (float(p[0]), float(p[1]), float(p[2]))

    hub = front(turbine.hub, turbine.hub_radius)
    waypoints = [PlannedWaypoint(hub, facing, WaypointKind.HUB, -1, True)]
    if config.rotor_plane_measurement.fly:
        for right, up in config.rotor_plane_measurement.views:
            p = np.asarray(hub) + turbine.right * right + np.array([0.0, 0.0, up])
            waypoints.append(PlannedWaypoint((float(p[0]), float(p[1]), float(p[2])), facing, WaypointKind.VIEW))
    for i in range(turbine.n_blades):
        for fraction in blade_fractions(config.points_per_blade):
            kind = WaypointKind.BLADE_TIP if fraction >= 1.0 else WaypointKind.BLADE_MID
            surface = float(turbine.blade_chord(fraction)) / 2.0
            waypoints.append(PlannedWaypoint(front(turbine.blade_point(i, fraction), surface), facing, kind, i, True))
        waypoints.append(PlannedWaypoint(hub, facing, WaypointKind.HUB, i, False))  # back to the hub
    if config.back_off_transits:
        waypoints = with_back_off_transits(waypoints, normal)
    if config.include_home and home is not None:
        waypoints.append(PlannedWaypoint(tuple(float(v) for v in home), facing, WaypointKind.HOME, -1, False))
    return Plan(turbine=turbine, standoff=config.standoff, distance_to_hub=config.distance_to_hub,
                waypoints=tuple(waypoints))


def continued_plan(flown: Plan, turbine: TurbineModel, config: PlanningConfig, home: Optional[Sequence[float]],
                   resume: int) -> Plan:
    """The plan refined at `resume` (the index of the next waypoint to fly): the first `resume`
    waypoints of `flown` as they were (the executive has flown them, and its indices stay valid),
    then the pattern on `turbine` from its first blade point on, with a back-off transit where the
    leg from the last flown point ends farther out from the rotor."""
    if not 0 < resume <= len(flown.waypoints):
        raise ValueError(f"resume index {resume} outside the flown plan's 1..{len(flown.waypoints)}")
    pattern = dataclasses.replace(config, back_off_transits=False, rotor_plane_measurement=dataclasses.replace(
        config.rotor_plane_measurement, fly=False))
    rest = list(plan_inspection(turbine, pattern, home=home).waypoints[1:])  # its hub: flown already
    if config.back_off_transits:
        rest = with_back_off_transits([flown.waypoints[resume - 1]] + rest, turbine.normal)[1:]
    return Plan(turbine=turbine, standoff=flown.standoff, distance_to_hub=flown.distance_to_hub,
                waypoints=tuple(flown.waypoints[:resume]) + tuple(rest))
