"""bench/rotor_plane_from_run.py on a run folder written as a mission writes it: paper_sim's views
rendered around a hub point planned 6 deg off the true rotor; the tool rebuilds the plan's model,
measures again and says the yaw, and refuses a folder it cannot use with one line and exit 2."""

import json
import math
import subprocess
import sys
from pathlib import Path

import cv2
import numpy as np
import yaml

from wind_turbine_inspection.drones import load_adapter
from wind_turbine_inspection.geometry import Transform
from wind_turbine_inspection.planning import load_planning_config
from wind_turbine_inspection.planning.rotor_plane import facing
from wind_turbine_inspection.report.mission_log import MissionLog
from wind_turbine_inspection.sim.render import SceneRenderer
from wind_turbine_inspection.sim.scenario import load_scenario
from wind_turbine_inspection.sim.world import build_world

ROOT = Path(__file__).resolve().parents[2]
TOOL = ROOT / "bench" / "rotor_plane_from_run.py"


def run_folder(folder: Path) -> Path:
    adapter = load_adapter("bebop2")
    camera, mount = adapter.default_camera(), adapter.camera_mount()
    scenario = load_scenario("paper_sim")
    world = build_world(scenario)
    turned = world.turbine.normal @ np.array([[math.cos(math.radians(6)), math.sin(math.radians(6)), 0],
                                               [-math.sin(math.radians(6)), math.cos(math.radians(6)), 0],
                                               [0, 0, 1]])
    planned = facing(world.turbine, turned, 0.0)  # 6 deg off the true rotor, about its hub
    (folder / "views").mkdir(parents=True)
    plan = {"frame_id": "map", "hub": planned.hub.tolist(), "rotor_normal": planned.normal.tolist(),
            "blade_angles_deg": [math.degrees(a) for a in planned.blade_angles],
            "blade_length": planned.blade_length, "standoff": 3.0, "waypoints": []}
    (folder / "plan.yaml").write_text(yaml.safe_dump(plan))
    renderer = SceneRenderer(scenario, camera, world)
    log = MissionLog(folder)
    point = planned.hub + planned.normal * 3.6
    yaw = math.atan2(-planned.normal[1], -planned.normal[0])
    for k, (right, up) in enumerate(load_planning_config().rotor_plane_measurement.views):
        pose = Transform.from_xyz_yaw(point + planned.right * right + np.array([0.0, 0.0, up]), yaw) @ mount
        name = f"{k:03d}_view.png"
        cv2.imwrite(str(folder / "views" / name), cv2.cvtColor(renderer.render(pose, time_s=0.0, frame_index=0),
                                                               cv2.COLOR_RGB2BGR))
        sidecar = {"camera_pose": {"position": pose.translation.tolist(),
                                   "orientation_xyzw": pose.quaternion_xyzw.tolist()},
                   "camera_info": {"width": camera.width, "height": camera.height,
                                   "K": camera.K.flatten().tolist(), "D": list(camera.distortion),
                                   "distortion_model": camera.distortion_model}}
        (folder / "views" / name).with_suffix(".json").write_text(json.dumps(sidecar))
        log.append("view", waypoint=k + 1, file=name, camera_pose=sidecar["camera_pose"])
    log.append("refinement", success=False, message="not asked", yaw_change_deg=None)
    log.close()
    return folder


def tool(*args):
    return subprocess.run([sys.executable, str(TOOL), *map(str, args)], capture_output=True, text=True, timeout=120)


def test_the_views_of_a_run_are_measured_again(tmp_path):
    folder = run_folder(tmp_path / "run")
    result = tool(folder, "--out", tmp_path / "drawn")
    assert result.returncode == 0, result.stderr
    verdict = [line for line in result.stdout.splitlines() if line.startswith("rotor_plane_from_run: used:")]
    assert verdict, result.stdout
    yaw = float(verdict[0].split("yaw ")[1].split(" deg")[0])
    assert abs(yaw + 6.0) < 1.0, verdict  # the plan turned +6 deg: the measurement turns it back
    assert len(list((tmp_path / "drawn").glob("view_*.png"))) == 3
    assert "blade 0" in result.stdout and "planes" in result.stdout


def test_a_folder_without_a_plan_or_views_is_refused_in_one_line(tmp_path):
    result = tool(tmp_path)
    assert result.returncode == 2 and result.stderr.strip().count("\n") == 0 and "plan.yaml" in result.stderr
    (tmp_path / "plan.yaml").write_text(yaml.safe_dump({"frame_id": "map", "waypoints": []}))
    result = tool(tmp_path)
    assert result.returncode == 2 and "has no rotor" in result.stderr
