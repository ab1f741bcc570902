"""The mission executive's parameters (config/mission.yaml): altitudes, detection consistency, the
search pattern and a timeout for every state."""

from __future__ import annotations

import dataclasses
import os
from typing import Dict, Optional, Union

from wind_turbine_inspection.paths import resolve_config_file
from wind_turbine_inspection.schema import load_yaml, require

# Every state that waits on something has a timeout (s); the executive aborts when it runs out.
DEFAULT_TIMEOUTS = {"TAKEOFF": 20.0, "CLIMB": 60.0, "SEARCH": 120.0, "DETECT": 20.0, "PLAN": 10.0,
                    "INSPECT": 900.0, "RETURN_HOME": 120.0, "LAND": 40.0, "HOLD": 15.0, "BACK_OFF": 20.0}


@dataclasses.dataclass(frozen=True)
class MissionConfig:
    detection_altitude: float = 6.0  # m above the takeoff spot where the turbine is detected
    # the detection view (CLIMB, SEARCH) settles within this multiple of the waypoints' thresholds:
    # the planner takes the pose at the image's stamp, so the view need not be precise
    view_tolerance: float = 2.0
    detections_needed: int = 3  # consistent detections before planning
    consistency_px: float = 10.0  # hub pixels of the consistent detections within this of their median
    consistency_deg: float = 4.0  # and blade angles within this
    failed_detections_before_search: int = 3
    search_yaw_deg: float = 25.0  # the search looks this far left and right ...
    search_altitude_step: float = 2.0  # ... and this much higher and lower
    search_max_altitude: float = 20.0
    search_min_altitude: float = 2.0
    pose_timeout: float = 0.5  # s without a fresh pose (or with SLAM lost): HOLD
    # where the driver has odometry: the SLAM's correction to it (map -> odom) moving the drone's
    # position more than this over this window means the pose cannot be trusted: abort and land
    max_odometry_disagreement: float = 2.0  # m, horizontal
    max_odometry_disagreement_z: float = 1.0  # m, vertical
    odometry_window: float = 3.0  # s
    state_timeout: float = 2.0  # s without the drone's flying state while airborne: HOLD
    hold_recover_time: float = 1.0  # s of good pose before leaving HOLD
    land_resend_period: float = 3.0  # s between land commands until the drone reports landed
    min_battery_percent: float = 15.0  # below: return home and land
    max_drift_m: float = 1.5  # farther than this off the leg flown (the wind wins): abort and land
    max_drift_far_m: float = 3.0  # the same at the detection view and on the climb to it, far from the turbine
    # an abort near the turbine (INSPECT, or HOLD from it) first backs away, facing the rotor, then
    # lands: not straight down past the blades. With a good pose it flies to `back_off_distance`
    # behind the waypoint it was flying (the BACK_OFF timeout caps it); without one it flies
    # backwards on the drone's own velocity control for `back_off_time`
    back_off_speed: float = 0.5  # m/s backwards, without a pose
    back_off_time: float = 4.0  # s, without a pose; 0: no BACK_OFF, land where the drone is
    back_off_distance: float = 2.5  # m behind the waypoint (farther from the rotor), with a pose
    # the wind's load (control/wind_load.py: the share of the tilt limit flown)
    wind_window: float = 20.0  # s of load samples the checks look at
    max_wind_load: float = 0.9  # before INSPECT: mean + 2 sd of the load above this: land instead
    min_wind_span: float = 5.0  # s of samples that check needs (fewer: it cannot tell, and passes)
    saturation_load: float = 0.97  # while inspecting, a load at or above this ...
    saturation_time: float = 1.5  # ... for this long: the wind wins, abort (backing away)
    # the gusts (control/gusts.py): the plan stands farther off by gain x the rms swing about the held
    # position in the climb and at the detection view, less the allowance, at most max_gust_standoff
    gust_standoff_gain: float = 3.0
    gust_standoff_allowance: float = 0.15  # m
    max_gust_standoff: float = 1.0  # m
    gust_window: float = 30.0  # s of the hold looked at
    gust_settle_time: float = 3.0  # s into CLIMB before its swing counts (the take-over from the hover)
    min_gust_span: float = 3.0  # s of samples needed; with fewer the margin is max_gust_standoff
    # at the last VIEW waypoint the drone holds while the planner refines the plan from the views, at
    # most this long; then it flies the plan as it was (a segmentation and a re-plan take < 1 s)
    refine_timeout: float = 10.0  # s
    timeouts: Dict[str, float] = dataclasses.field(default_factory=lambda: dict(DEFAULT_TIMEOUTS))

    def validate(self) -> None:
        require(self.detection_altitude > 0.5, "detection_altitude", "must be > 0.5 m")
        require(self.detections_needed >= 1, "detections_needed", "must be >= 1")
        require(1.0 <= self.view_tolerance <= 10.0, "view_tolerance", "must be within 1..10")
        require(self.consistency_px > 0 and self.consistency_deg > 0, "consistency_px", "must be > 0")
        require(self.failed_detections_before_search >= 1, "failed_detections_before_search", "must be >= 1")
        require(self.search_min_altitude < self.search_max_altitude, "search_max_altitude",
                "must be above search_min_altitude")
        for name in ("pose_timeout", "state_timeout", "hold_recover_time", "land_resend_period"):
            require(getattr(self, name) > 0, name, "must be > 0")
        require(self.max_drift_m > 0, "max_drift_m", "must be > 0")
        require(min(self.max_odometry_disagreement, self.max_odometry_disagreement_z, self.odometry_window) > 0,
                "max_odometry_disagreement", "must be > 0 (max_odometry_disagreement_z and odometry_window too)")
        require(self.max_drift_far_m >= self.max_drift_m, "max_drift_far_m", "must be >= max_drift_m")
        require(0.0 < self.back_off_speed <= 2.0, "back_off_speed", "must be within (0, 2] m/s")
        require(0.0 <= self.back_off_time <= 30.0, "back_off_time", "must be within 0..30 s")
        require(0.0 < self.back_off_distance <= 20.0, "back_off_distance", "must be within (0, 20] m")
        require(self.wind_window > 0 and self.min_wind_span >= 0, "wind_window", "must be > 0 (min_wind_span >= 0)")
        require(self.min_wind_span <= self.wind_window, "min_wind_span", "must be within the wind_window")
        require(0.0 < self.max_wind_load <= 2.0, "max_wind_load", "must be within (0, 2]")
        require(0.0 < self.saturation_load <= 1.0, "saturation_load", "must be within (0, 1]")
        require(self.saturation_time > 0, "saturation_time", "must be > 0 s")
        require(0.0 <= self.min_battery_percent < 100.0, "min_battery_percent", "must be within 0..100")
        require(self.gust_standoff_gain >= 0 and self.gust_standoff_allowance >= 0, "gust_standoff_gain",
                "must be >= 0 (gust_standoff_allowance too)")
        require(0.0 <= self.max_gust_standoff <= 5.0, "max_gust_standoff", "must be within 0..5 m")
        require(self.gust_window > 0 and self.gust_settle_time >= 0, "gust_window",
                "must be > 0 (gust_settle_time >= 0)")
        require(0.0 <= self.min_gust_span <= self.gust_window, "min_gust_span", "must be within 0..gust_window")
        require(self.refine_timeout > 0, "refine_timeout", "must be > 0 s")
        for state, seconds in self.timeouts.items():
            require(state in DEFAULT_TIMEOUTS, f"timeouts.{state}",
                    f"not a state with a timeout ({', '.join(DEFAULT_TIMEOUTS)})")
            require(seconds > 0, f"timeouts.{state}", "must be > 0")

    def timeout(self, state: str) -> float:
        return self.timeouts.get(state, DEFAULT_TIMEOUTS[state])


def load_mission_config(name_or_path: Optional[Union[str, os.PathLike]] = None) -> MissionConfig:
    return load_yaml(MissionConfig, resolve_config_file(name_or_path or "mission", ""))
