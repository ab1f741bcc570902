"""The figures of summary.json for a simulated mission, from what the mission wrote (the log, the
photos' sidecars) and the simulator's ground truth (the flown trajectory, the true turbine).

- max_waypoint_error_m: ground truth against the plan at each waypoint the mission reported settled
  (the plan's targets are in `map`; map = base_link at takeoff in the simulator's `world`).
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
                     min_defect_px: float = DEFECT_MIN_PIXELS, margin_px: float = 2.0) -> Dict:
    folder = Path(folder)
    events = read_mission_log(folder)
    starts = [k for k, e in enumerate(events) if e["event"] == "start"]
    events = events[starts[-1]:] if starts else events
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


def trajectory_from_rows(rows: List[Sequence[float]]) -> Trajectory:
    data = np.asarray(rows, dtype=float).reshape(-1, 8)
    return Trajectory(data[:, 0], data[:, 1:4], data[:, 4:8])
