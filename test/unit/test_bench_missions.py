"""bench/missions.py's row of docs/benchmarks.md: the figures of the runs, the seeds under the limits
and the commits they flew at, added above the table's marker line and nowhere else."""

import argparse
import importlib.util
import json
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def missions():
    spec = importlib.util.spec_from_file_location("bench_missions", ROOT / "bench" / "missions.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def flown(tmp_path, seed, clearance, success=True, version="abc1234"):
    folder = tmp_path / f"seed_{seed}"
    folder.mkdir()
    (folder / "summary.json").write_text(json.dumps({
        "success": success, "min_clearance_m": clearance, "max_waypoint_error_m": 0.2, "slam_ate_rmse_m": 0.02,
        "duration_sim_s": 400.0, "wall_s": 500.0 + seed, "abort_reason": None if success else "blown off"}))
    (folder / "code_version.txt").write_text(version + "\n")
    return folder


def test_the_row_names_the_seeds_under_the_limits_and_the_failures(missions, tmp_path):
    summaries = [missions.read_summary(flown(tmp_path, 1, 3.1), 1),
                 missions.read_summary(flown(tmp_path, 2, 2.65), 2),
                 missions.read_summary(flown(tmp_path, 3, 1.2, success=False), 3)]
    args = argparse.Namespace(standoff=3.0, clearance_margin=0.3, min_clearance=1.5)
    result = missions.aggregate(summaries, args, 3)
    row = missions.table_row(result, summaries, "bench/missions.py --runs 3 at abc1234")
    cells = [c.strip() for c in row.strip("|").split("|")]
    assert len(cells) == 10  # the table's columns
    assert cells[1] == "`bench/missions.py --runs 3 at abc1234`"
    assert cells[3] == "**2/3** (seed 3: blown off)"
    assert cells[4] == "2 of 3 (seed 2: 2.65 m, seed 3: 1.20 m)"
    assert cells[5] == "1 of 3 (seed 3: 1.20 m)"
    assert cells[7] == "2.65 / 1.20 m"
    assert summaries[0]["code_version"] == "abc1234"


def test_the_row_goes_above_the_marker_and_a_file_without_it_is_left_alone(missions, tmp_path):
    doc = tmp_path / "benchmarks.md"
    doc.write_text(f"| a | b |\n|---|---|\n| 1 | 2 |\n{missions.ROW_MARKER}\n\nText.\n")
    assert missions.add_row(doc, "| 3 | 4 |")
    assert doc.read_text() == f"| a | b |\n|---|---|\n| 1 | 2 |\n| 3 | 4 |\n{missions.ROW_MARKER}\n\nText.\n"
    plain = tmp_path / "plain.md"
    plain.write_text("no marker\n")
    assert not missions.add_row(plain, "| 3 | 4 |")
    assert plain.read_text() == "no marker\n"
