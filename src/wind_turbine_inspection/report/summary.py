"""summary.json: the machine-readable result of one run. Its keys are a contract other tools read
(issue 8): never rename or drop one; add new ones freely."""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any, Dict, Optional

from wind_turbine_inspection.report.run_folder import json_safe, write_json_atomic

SUMMARY_KEYS = (
    "success",  # bool: the mission did what it was for
    "scenario",  # scenario name
    "seed",  # int
    "waypoints_total",
    "waypoints_reached",
    "photos",
    "slam_ate_rmse_m",
    "max_waypoint_error_m",  # ground truth vs plan, at each settled waypoint
    "min_clearance_m",  # ground-truth distance to the turbine's surfaces over the whole flight
    "defects_total",
    "defects_photographed",
    "duration_sim_s",
    "wall_s",
    "abort_reason",  # null on success
)


def new_summary(scenario: str, seed: int) -> Dict[str, Any]:
    """A summary with every contract key present; unmeasured figures are None (null), never invented."""
    summary: Dict[str, Any] = {key: None for key in SUMMARY_KEYS}
    summary.update(success=False, scenario=scenario, seed=seed)
    return summary


def write_summary(folder: os.PathLike, summary: Dict[str, Any]) -> Path:
    missing = [key for key in SUMMARY_KEYS if key not in summary]
    if missing:
        raise ValueError(f"summary lacks contract keys: {', '.join(missing)}")
    clean = {key: json_safe(value) for key, value in summary.items()}
    path = Path(folder) / "summary.json"
    write_json_atomic(path, clean)
    return path


def read_summary(folder: os.PathLike) -> Optional[Dict[str, Any]]:
    path = Path(folder) / "summary.json"
    if not path.is_file():
        return None
    with open(path, encoding="utf-8") as stream:
        return json.load(stream)
