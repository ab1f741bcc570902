"""The figures of summary.json for a simulated mission, from what the mission wrote (the log, the
photos' sidecars) and the simulator's ground truth (the flown trajectory, the true turbine).

- max_waypoint_error_m: ground truth against the plan at each waypoint the mission reported settled
  (the plan's targets are in `map`: base_link at takeoff for the truth localiser, base_link when it
  initialised for the SLAM, found by `map_in_world`).
- min_clearance_m: the smallest ground-truth distance to the turbine's surfaces over the flight.
- defects_photographed: a defect counts when at least one photo shows it whole (its extent inside
  the image, `margin_px` from the border), on its visible face, at least `min_defect_px` across.
"""

from __future__ import annotations

import dataclasses
import json
import math
import os
from pathlib import Path
from typing import Dict, List, Optional, Sequence

import numpy as np

from wind_turbine_inspection.geometry import PinholeCamera, Transform, TurbineModel
from wind_turbine_inspection.report.mission_log import read_mission_log
from wind_turbine_inspection.sim.detection_truth import detection_truth
from wind_turbine_inspection.sim.scenario import DefectConfig

DEFECT_MIN_PIXELS = 12.0


@dataclasses.dataclass(frozen=True)
class Trajectory:
    """Stamped poses: times (N), positions (N x 3), quaternions xyzw (N x 4)."""

    times: np.ndarray
    positions: np.ndarray
    quaternions: np.ndarray

    def position_at(self, t: float) -> np.ndarray:
        return np.array([np.interp(t, self.times, self.positions[:, k]) for k in range(3)])

    def write_tum(self, path: os.PathLike) -> None:
        with open(path, "w", encoding="utf-8") as stream:
            for t, p, q in zip(self.times, self.positions, self.quaternions):
                stream.write(f"{t:.6f} {p[0]:.6f} {p[1]:.6f} {p[2]:.6f} {q[0]:.7f} {q[1]:.7f} {q[2]:.7f} {q[3]:.7f}\n")


def turbine_from_description(world: dict) -> TurbineModel:
    data = dict(world["turbine"])
    data["base"] = tuple(data["base"])
    return TurbineModel(**data)


def defect_views_in_photo(sidecar: dict, turbine: TurbineModel, camera: PinholeCamera, mount: Transform,
                          defects: Sequence[DefectConfig], stabilised: bool):
    truth_pose = sidecar.get("ground_truth_pose")
    if not truth_pose:
        return []
    body = Transform.from_xyz_quaternion(truth_pose["position"], truth_pose["orientation_xyzw"])
    if stabilised:
        body = Transform.from_xyz_yaw(body.translation, body.yaw)
    return detection_truth(turbine, camera, body @ mount, defects=defects).defects


def evaluate_mission(folder: os.PathLike, truth: Trajectory, world: dict, camera: PinholeCamera, mount: Transform,
                     stabilised: bool, defects: Sequence[DefectConfig], plan_size: Optional[int],
                     min_defect_px: float = DEFECT_MIN_PIXELS, margin_px: float = 2.0,
                     world_from_map: Optional[Transform] = None) -> Dict:
    """`world_from_map`: where the localiser's map lies in the simulator's world; default the takeoff
    pose (the truth localiser's map). A SLAM map starts where SLAM initialised (see map_in_world)."""
    folder = Path(folder)
    events = read_mission_log(folder)
    starts = [k for k, e in enumerate(events) if e["event"] == "start"]
    events = events[starts[-1]:] if starts else events
    if world_from_map is None:
        world_from_map = Transform.from_xyz_yaw(world["takeoff"]["xyz"], world["takeoff"]["yaw"])
    turbine = turbine_from_description(world)

    reached = [e for e in events if e["event"] == "waypoint_reached"]
    errors = [float(np.linalg.norm(truth.position_at(e["t"]) - world_from_map.apply(e["target"]))) for e in reached]
    airborne = truth.positions[:, 2] > world["takeoff"]["xyz"][2] + 0.3
    flown = truth.positions[airborne] if np.any(airborne) else truth.positions
    clearance = float(np.min(turbine.distance(flown))) if len(flown) else math.nan

    photos = [e for e in events if e["event"] == "photo"]
    seen = set()
    for photo in photos:
        sidecar_path = folder / "photos" / photo["file"].replace(".png", ".json")
        if not sidecar_path.is_file():
            continue
        sidecar = json.loads(sidecar_path.read_text())
        for view in defect_views_in_photo(sidecar, turbine, camera, mount, defects, stabilised):
            half = view.pixels_across / 2.0
            inside = (view.visible and math.isfinite(half) and view.pixels_across >= min_defect_px
                      and margin_px + half <= view.uv[0] <= camera.width - 1 - margin_px - half
                      and margin_px + half <= view.uv[1] <= camera.height - 1 - margin_px - half)
            if inside:
                seen.add(view.index)
    ends = [e for e in events if e["event"] == "end"]
    times = [e["t"] for e in events if "t" in e and e["event"] not in ("shutdown",)]
    return {
        "waypoints_total": plan_size,
        "waypoints_reached": len(reached),
        "photos": len(photos),
        "max_waypoint_error_m": max(errors) if errors else None,
        "min_clearance_m": clearance,
        "defects_total": len(defects),
        "defects_photographed": len(seen),
        "duration_sim_s": (max(times) - min(times)) if times else None,
        "final_state": ends[-1]["state"] if ends else None,
        "abort_reason": ends[-1].get("abort_reason") if ends else "the mission did not end",
        "waypoint_errors_m": [round(e, 4) for e in errors],
        "defect_min_pixels": min_defect_px,
    }


def map_in_world(truth: Trajectory, estimate_rows: List[Sequence[float]]) -> Optional[Transform]:
    """world_from_map of a SLAM map: the true body pose at the SLAM's first pose, composed with the
    inverse of that first estimate, both gravity-aligned (position and yaw), as the map is defined
    (DESIGN.md: base_link when SLAM initialised). Later SLAM drift then shows in the errors."""
    if not estimate_rows:
        return None
    t0, x, y, z, qx, qy, qz, qw = estimate_rows[0][:8]
    k = int(np.argmin(np.abs(truth.times - t0)))
    if abs(truth.times[k] - t0) > 0.1:
        return None
    true_yaw = float(Transform.from_xyz_quaternion(truth.positions[k], truth.quaternions[k]).yaw)
    estimated_yaw = float(Transform.from_xyz_quaternion([x, y, z], [qx, qy, qz, qw]).yaw)
    world_from_base = Transform.from_xyz_yaw(truth.positions[k], true_yaw)
    map_from_base = Transform.from_xyz_yaw([x, y, z], estimated_yaw)
    return world_from_base @ map_from_base.inverse()


def trajectory_from_rows(rows: List[Sequence[float]]) -> Trajectory:
    data = np.asarray(rows, dtype=float).reshape(-1, 8)
    return Trajectory(data[:, 0], data[:, 1:4], data[:, 4:8])
