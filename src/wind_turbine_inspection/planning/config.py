"""The planner's parameters (config/planning.yaml)."""

from __future__ import annotations

import dataclasses
import math
import os
from typing import Literal, Optional, Tuple, Union

from wind_turbine_inspection.paths import resolve_config_file
from wind_turbine_inspection.schema import load_yaml, require


@dataclasses.dataclass(frozen=True)
class RotorPlaneMeasurementConfig:
    """How the rotor plane is measured from close views at the hub waypoint (planning/rotor_plane.py)."""

    # fly the views: the plan gets VIEW waypoints after its first HUB, and the mission re-plans the
    # blades from them (false: the paper's pattern, the first plan flown as it is)
    fly: bool = True

    # where the views are taken, (right, up) m from the hub waypoint as the drone faces the rotor:
    # at it, below and above it. What tells the yaw is how a blade's depth changes across the rotor,
    # which a blade shows the more the more horizontal it is, and those see the most parallax from a
    # vertical step; a blade pointing up runs out of the lower view's frame within a few cross-
    # sections (the hub sits high in it), a blade pointing down out of the upper one's, so each is
    # triangulated from the views it shows in (bench/rotor_plane_closeup.py: views at -0.6 and +0.6
    # only, 13 of 41 measured; these three, 30: docs/benchmarks.md)
    views: Tuple[Tuple[float, float], ...] = ((0.0, 0.0), (0.0, -0.8), (0.0, 0.8))
    # the views as given are for the standoff; a plan that stands farther off for the gusts
    # (with_standoff_margin) spreads them in proportion, so that each axis is seen from planes as far
    # apart: their angle shrinks with the distance and an axis's error grows as 1 / its sine
    # (bench/rotor_plane_closeup.py, the views 1 m farther off: 8.85 deg worst as given, 2.71 spread;
    # docs/benchmarks.md)
    spread_views_with_distance: bool = True
    close_px: int = 5  # the mask's holes closed before the cross-sections
    step_px: float = 4.0  # between cross-sections
    min_samples: int = 20  # cross-sections that must show the blade
    width_tolerance: float = 1.3  # a run is the blade within this factor of the model's chord either way
    max_line_rms_px: float = 3.0  # a blade's middles this far off a straight line: something else merged
    # axes triangulated. Two or more are checked against each other (coplanar); one alone fixes the
    # vertical plane through it, checked only against its predicted direction, so it must be well
    # conditioned: the yaw's error is the line's over sin(its lean from vertical) x sin(its planes'
    # angle), which must reach `single_axis_min_strength`, and it keeps a wider doubt
    # (bench/rotor_plane_closeup.py with the SLAM's pose errors: one axis of strength 0.08 measured
    # 10 deg off, those of 0.15 or more 3.9 deg at most; docs/benchmarks.md). Two by default: in
    # random seed 10's flight the better of two discordant axes (strength 0.29) alone would have
    # measured 14 deg off (its views stood 0.6-1 m farther off for the gusts, not yet spread; the
    # bench's rendering at the flight's view poses fails the same way: docs/benchmarks.md)
    min_blades: int = 2
    single_axis_min_strength: float = 0.15
    # an axis counts when its views' planes meet at this angle or more (a blade along the step shows
    # no parallax; its axis's error goes as 1 / sin of it; near-vertical blades tell no yaw anyway)
    min_plane_angle_deg: float = 6.0
    max_residual_deg: float = 3.0  # every axis within this of the fitted plane
    max_in_plane_error_deg: float = 8.0  # ... and of its predicted direction within the plane
    max_yaw_change_deg: float = 30.0  # more than the start's geometry allows: something else was measured
    tower_exclusion_deg: float = 8.0  # blades this near the tower's image direction are not measured
    # a camera tilted more than this from level (roll or pitch) when a view was taken: the view is not
    # used (bench/rotor_plane_closeup.py --tilt-deg 2: tilted views alone measured within 2.2 deg, but
    # their lines agree less, and with the pose errors added three of 31 were taken 3-9.5 deg off;
    # the Bebop's stabilised camera stays level, the AR.Drone's tilts with the body)
    max_view_tilt_deg: float = 1.5
    # the doubt a measured plane keeps (facing_uncertainty of the re-planned pattern): the worst used
    # measurement on 101 scenarios was 2.87 deg off, 3.34 with the SLAM's pose errors added; with the
    # views 0.5-1 m farther off for the gusts (spread), 3.72 and 4.15 with pose errors of the flights'
    # size (bench/rotor_plane_closeup.py; with larger pose errors 1-2 of 70-81 a run went 5.0-6.2 deg
    # off: docs/benchmarks.md)
    measured_yaw_margin_deg: float = 5.0
    single_axis_yaw_margin_deg: float = 6.0  # ... and one measured from a single axis

    def validate(self) -> None:
        require(len(self.views) >= 2, "views", "needs at least two views")
        require(all(abs(r) <= 2.0 and abs(u) <= 2.0 for r, u in self.views), "views",
                "each view within 2 m of the hub waypoint each way")
        spread = max(math.hypot(a[0] - b[0], a[1] - b[1]) for a in self.views for b in self.views)
        require(spread >= 0.3, "views", "views under 0.3 m apart give no parallax")
        require(self.close_px >= 0 and self.step_px > 0 and self.min_samples >= 2, "step_px",
                "must be > 0 (close_px >= 0, min_samples >= 2)")
        require(self.width_tolerance > 1.0, "width_tolerance", "must be > 1")
        require(self.max_line_rms_px > 0.0, "max_line_rms_px", "must be > 0")
        require(self.min_blades >= 1, "min_blades", "must be >= 1")
        require(0.0 <= self.single_axis_min_strength <= 1.0, "single_axis_min_strength", "must be within 0..1")
        for name in ("min_plane_angle_deg", "max_residual_deg", "max_in_plane_error_deg", "max_yaw_change_deg",
                     "tower_exclusion_deg", "max_view_tilt_deg"):
            require(0.0 <= getattr(self, name) < 90.0, name, "must be within 0..90 deg")
        for name in ("measured_yaw_margin_deg", "single_axis_yaw_margin_deg"):
            require(0.0 <= getattr(self, name) <= 45.0, name, "must be within 0..45 deg")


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
    # the rotor plane measured from close views at the hub waypoint (rotor_plane.py)
    rotor_plane_measurement: RotorPlaneMeasurementConfig = dataclasses.field(
        default_factory=RotorPlaneMeasurementConfig)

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
    the margin capped at `max_standoff_margin`, and the close views spread as much farther apart
    (`spread_views_with_distance`); ValueError for a negative or non-finite margin."""
    margin = float(margin)
    if not math.isfinite(margin) or margin < 0.0:
        raise ValueError(f"the standoff margin must be a finite number of metres >= 0, got {margin!r}")
    margin = min(margin, config.max_standoff_margin)
    if margin == 0.0:
        return config
    measurement = config.rotor_plane_measurement
    if measurement.spread_views_with_distance:
        scale = (config.standoff + margin) / config.standoff
        views = tuple((right * scale, up * scale) for right, up in measurement.views)
        measurement = dataclasses.replace(measurement, views=views)
    return dataclasses.replace(config, standoff=config.standoff + margin, rotor_plane_measurement=measurement)
