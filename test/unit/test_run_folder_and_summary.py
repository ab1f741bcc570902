"""The run folder (output/<timestamp>/ with output/latest) and summary.json's contract keys."""

import datetime
import json
import math
import os

import pytest

from wind_turbine_inspection.report.run_folder import create_run_folder, write_json_atomic
from wind_turbine_inspection.report.summary import SUMMARY_KEYS, new_summary, read_summary, write_summary

NOW = datetime.datetime(2026, 12, 12, 5, 30, 0)


def test_run_folders_are_unique_and_latest_follows(tmp_path):
    first = create_run_folder(tmp_path, now=NOW)
    second = create_run_folder(tmp_path, now=NOW)
    assert first.name == "20261212-053000" and second.name == "20261212-053000-2"
    latest = tmp_path / "latest"
    assert latest.is_symlink() and os.readlink(latest) == second.name
    assert latest.resolve() == second.resolve()


def test_atomic_json_leaves_no_temporary_files(tmp_path):
    path = tmp_path / "x.json"
    write_json_atomic(path, {"a": 1})
    write_json_atomic(path, {"a": 2})
    assert json.loads(path.read_text()) == {"a": 2}
    assert sorted(p.name for p in tmp_path.iterdir()) == ["x.json"]
    with pytest.raises(ValueError):
        write_json_atomic(path, {"a": math.nan})  # NaN is not JSON
    assert json.loads(path.read_text()) == {"a": 2}  # the old file survives a failed write


def test_summary_contract_keys(tmp_path):
    assert SUMMARY_KEYS == ("success", "scenario", "seed", "waypoints_total", "waypoints_reached", "photos",
                            "slam_ate_rmse_m", "max_waypoint_error_m", "min_clearance_m", "defects_total",
                            "defects_photographed", "duration_sim_s", "wall_s", "abort_reason")
    summary = new_summary("paper_sim", 3)
    summary["slam_ate_rmse_m"] = math.nan  # unmeasurable: reported as null, not as a number
    summary["extra"] = {"nested": [1.0, math.inf]}
    write_summary(tmp_path, summary)
    back = read_summary(tmp_path)
    assert list(back)[: len(SUMMARY_KEYS)] == list(SUMMARY_KEYS)
    assert back["success"] is False and back["scenario"] == "paper_sim" and back["seed"] == 3
    assert back["slam_ate_rmse_m"] is None and back["extra"] == {"nested": [1.0, None]}
    del summary["photos"]
    with pytest.raises(ValueError, match="photos"):
        write_summary(tmp_path, summary)
