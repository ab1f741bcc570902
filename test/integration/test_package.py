"""The built package through ROS's own tools: rospack finds it, rosmsg shows its messages, rosrun
finds its nodes, and the demo runs and writes its summary."""

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[2]
MESSAGES = {
    "TurbineDetection": ["bool found", "float64 hub_u", "float64[] blade_angles", "float64[] blade_lengths_px",
                         "float64 confidence", "string method", "LineSegment[] segments"],
    "Waypoint": ["uint8 HUB=0", "uint8 BLADE_MID=1", "uint8 BLADE_TIP=2", "uint8 TRANSIT=3", "uint8 HOME=4",
                 "uint8 VIEW=5", "geometry_msgs/Pose pose", "uint8 kind", "int32 blade", "bool capture"],
    "InspectionPlan": ["geometry_msgs/Point hub", "geometry_msgs/Vector3 rotor_normal", "float64 blade_length",
                       "float64 standoff", "Waypoint[] waypoints"],
    "MissionState": ["string state", "string substate", "uint32 waypoint_index", "float64 error_yaw"],
    "LineSegment": ["float64 u1", "int32 blade"],
}


def run(*cmd, timeout=60):
    if "ROS_PACKAGE_PATH" not in os.environ:
        pytest.fail("integration tests need the built environment: run them through make test "
                    "(.build/ws/devel/env.sh sets ROS_PACKAGE_PATH)")
    return subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)


def test_rospack_finds_the_package():
    result = run("rospack", "find", "wind_turbine_inspection")
    assert result.returncode == 0, result.stderr
    found = Path(result.stdout.strip())
    assert (found / "package.xml").resolve() == ROOT / "package.xml"  # the workspace's link to this repository


@pytest.mark.parametrize("name", sorted(MESSAGES))
def test_rosmsg_shows_the_message(name):
    result = run("rosmsg", "show", "--raw", f"wind_turbine_inspection/{name}")
    assert result.returncode == 0, result.stderr
    for line in MESSAGES[name]:
        assert line in result.stdout, f"{name} lacks {line!r}"


def test_generated_python_messages_import():
    from wind_turbine_inspection.msg import InspectionPlan, TurbineDetection, Waypoint

    plan = InspectionPlan(waypoints=[Waypoint(kind=Waypoint.BLADE_TIP, blade=2, capture=True)])
    assert plan.waypoints[0].kind == 2
    assert TurbineDetection()._has_header


def test_rosrun_finds_the_nodes_through_relays_with_our_interpreter():
    for node in ("run_demo", "mission_recorder"):
        result = run("rosrun", "--prefix", "echo", "wind_turbine_inspection", node)
        assert result.returncode == 0, result.stderr
        relay = Path(result.stdout.split()[-1])
        first_line = relay.read_text().splitlines()[0]
        assert first_line == f"#!{sys.executable}", f"{relay} runs {first_line}, not the venv's python"


def test_env_sh_passes_a_tools_own_help_option_to_the_tool():
    """`.build/ws/devel/env.sh rosrun PKG TOOL --help` shows the tool's usage (catkin's env.sh handed
    --help to its own setup script, which sourced catkin's usage text and ran nothing)."""
    env_sh = Path(os.environ.get("WTI_WS", ROOT / ".build" / "ws")) / "devel" / "env.sh"
    assert env_sh.is_file(), f"no {env_sh}: build with make build"
    result = run(str(env_sh), "rosrun", "wind_turbine_inspection", "run_mission", "--help")
    assert result.returncode == 0, result.stdout + result.stderr
    assert result.stdout.startswith("usage: run_mission"), result.stdout[:300]
    assert "not found" not in result.stderr, result.stderr


@pytest.mark.timeout(960)  # the whole mission in simulated time takes a few minutes on two cores
def test_demo_flies_the_paper_sim_inspection_and_writes_its_report(tmp_path):
    """make demo's command end to end: the closed-loop mission in the simulator (issue 8)."""
    result = run("rosrun", "wind_turbine_inspection", "run_demo", "--out", str(tmp_path), timeout=900)
    latest = tmp_path / "latest"
    assert result.returncode == 0, result.stdout[-3000:] + result.stderr[-2000:]
    summary = json.loads((latest / "summary.json").read_text())
    assert summary["success"] is True and summary["abort_reason"] is None
    assert summary["waypoints_total"] >= 10 and summary["waypoints_reached"] == summary["waypoints_total"]
    plan = yaml.safe_load((latest / "plan.yaml").read_text())
    assert summary["photos"] == sum(1 for w in plan["waypoints"] if w["capture"]) == 7  # hub, mid and tip x 3
    # Safety, not the targets (standoff - 0.3 m, 0.3 m, SLAM ATE 0.05 m): those are measured
    # and reported in docs/benchmarks.md; a run on a loaded machine may miss them and still be safe.
    assert summary["min_clearance_m"] >= 1.5  # the planner's min_clearance
    assert summary["max_waypoint_error_m"] <= 1.0
    assert summary["localisation"].startswith("slam") and summary["slam_ate_rmse_m"] is not None
    assert summary["demo"]["components"]["run_mission"]["built"]
    assert (latest / "report.html").is_file() and (latest / "mission_log.jsonl").is_file()
    assert len(list((latest / "photos").glob("*.png"))) == summary["photos"]


def test_demo_refuses_an_unwritable_output_folder(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("")
    result = run("rosrun", "wind_turbine_inspection", "run_demo", "--out", str(blocker / "sub"))
    assert result.returncode == 2
    assert result.stderr.count("\n") == 1 and "cannot create the output folder" in result.stderr
