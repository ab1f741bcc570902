"""The planner's parameters (config/planning.yaml)."""

from __future__ import annotations

import dataclasses
import math
import os
from typing import Literal, Optional, Union

from wind_turbine_inspection.paths import resolve_config_file
from wind_turbine_inspection.schema import load_yaml, require


@dataclasses.dataclass(frozen=True)
class PlanningConfig:
    distance_to_hub: float = 10.0  # m, D: the takeoff-to-hub estimate the hub is back-projected at
    standoff: float = 3.0  # m in front of the rotor plane
    max_standoff_margin: float = 1.5  # m: the most a caller (the mission, for its gusts) may add to it
    points_per_blade: int = 2  # inspection points per blade: 1 = tip, 2 = mid + tip, n = evenly to the tip
    blade_length: float = 0.0  # m; 0 = measure it from the detection
    # perpendicular: the paper's rotor plane, facing the line of sight; fit: the plane's yaw found from
    # the blades' spacing and lengths (estimate.py explains; docs/planning.md says why it is not the
    # default: the detector's lengths are not good enough for it)
    rotor_plane: Literal["perpendicular", "fit"] = "perpendicular"
    max_rotor_yaw_deg: float = 25.0  # the fit searches within +- this
    length_weight: float = 1.0  # weight of the blades' length mismatch against their spacing in the fit
    angle_noise_deg: float = 0.5  # the detector's blade-angle noise, the unit of the fit's spacing residuals
    length_noise: float = 0.03  # the detector's relative blade-length noise, the unit of the length residuals
    fit_min_improvement: float = 1.0  # the fit replaces the paper's plane when it lowers the chi-square this much
    fit_max_length_chi2: float = 6.6  # ... and the lengths agree with its plane (chi-square, 1 dof, 99 %)
    rotor_yaw_prior_deg: float = 10.0  # a Gaussian prior on the yaw from the line of sight
    # the standoff is kept for a rotor yawed this far from the estimated plane: the paper's plane (not
    # fitted: the yaw unknown) and a fitted one; a point r from the hub across the plane moves r sin(it)
    rotor_yaw_margin_deg: float = 15.0
    fitted_yaw_margin_deg: float = 10.0
    include_home: bool = True  # end with a HOME point above the takeoff spot
    back_off_transits: bool = True  # before a leg that ends farther from the rotor, back off first (plan.py)
    ground_z: float = 0.0  # m, the ground's height in the map frame (map = base_link at SLAM start)
    min_altitude: float = 1.0  # m above the ground, for every waypoint and transit
    max_altitude: float = 40.0  # m above the ground
    geofence_radius: float = 60.0  # m, horizontal, around the home position
    min_clearance: float = 1.5  # m from every modelled surface of the turbine, waypoints and transits
    # Nominal proportions of the parts a detection does not measure, relative to the blade length
    # (the simulator's turbine: chord 0.14 L at the root, hub radius 0.1 L, tower radius 0.1 L).
    root_chord_ratio: float = 0.15
    tip_chord_ratio: float = 0.05
    hub_radius_ratio: float = 0.11
    tower_radius_ratio: float = 0.11
    nacelle_length_ratio: float = 0.5

    def validate(self) -> None:
        require(1.0 <= self.distance_to_hub <= 500.0, "distance_to_hub", "must be within 1..500 m")
        require(self.standoff > 0.0, "standoff", "must be > 0")
        require(0.0 <= self.max_standoff_margin <= 10.0, "max_standoff_margin", "must be within 0..10 m")
        require(1 <= self.points_per_blade <= 20, "points_per_blade", "must be within 1..20")
        require(self.blade_length >= 0.0, "blade_length", "must be >= 0 (0 = from the detection)")
        require(0.0 < self.max_rotor_yaw_deg <= 80.0, "max_rotor_yaw_deg", "must be within (0, 80]")
        require(self.length_weight >= 0.0, "length_weight", "must be >= 0")
        require(self.angle_noise_deg > 0.0, "angle_noise_deg", "must be > 0")
        require(self.length_noise > 0.0, "length_noise", "must be > 0")
        require(self.fit_min_improvement >= 0.0, "fit_min_improvement", "must be >= 0")
        require(self.fit_max_length_chi2 > 0.0, "fit_max_length_chi2", "must be > 0")
        require(self.rotor_yaw_prior_deg > 0.0, "rotor_yaw_prior_deg", "must be > 0")
        for name in ("rotor_yaw_margin_deg", "fitted_yaw_margin_deg"):
            require(0.0 <= getattr(self, name) <= 45.0, name, "must be within 0..45 deg")
        require(0.0 <= self.min_altitude < self.max_altitude, "max_altitude", "must be above min_altitude")
        require(self.geofence_radius > 0.0, "geofence_radius", "must be > 0")
        require(0.0 < self.min_clearance < self.standoff, "min_clearance",
                f"must be positive and below the standoff ({self.standoff} m)")
        for name in ("root_chord_ratio", "tip_chord_ratio", "hub_radius_ratio", "tower_radius_ratio",
                     "nacelle_length_ratio"):
            require(0.0 < getattr(self, name) < 1.0, name, "must be within (0, 1)")


def load_planning_config(name_or_path: Optional[Union[str, os.PathLike]] = None) -> PlanningConfig:
    """config/planning.yaml by default, or the given file."""
    path = resolve_config_file(name_or_path or "planning", "")
    return load_yaml(PlanningConfig, path)


def with_standoff_margin(config: PlanningConfig, margin: float) -> PlanningConfig:
    """The configuration with its standoff `margin` m larger (the mission's margin for its gusts),
    the margin capped at `max_standoff_margin`; ValueError for a negative or non-finite margin."""
    margin = float(margin)
    if not math.isfinite(margin) or margin < 0.0:
        raise ValueError(f"the standoff margin must be a finite number of metres >= 0, got {margin!r}")
    margin = min(margin, config.max_standoff_margin)
    if margin == 0.0:
        return config
    return dataclasses.replace(config, standoff=config.standoff + margin)
