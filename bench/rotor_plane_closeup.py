"""Benchmark: the rotor plane measured from close views at the hub waypoint (planning/rotor_plane.py).

For paper_sim and random scenarios 1..N: the simulator's true detection from the detection view
is planned as the mission would (the paper's plane, facing the line of sight); the views of
`rotor_plane_measurement.views` around the plan's hub waypoint are rendered (Bebop 2 camera, the
drone level and facing the planned normal), segmented with the simulation detector's segmentation,
and measured. Printed per scenario and summarised: the planned normal's yaw error, the measured
one's, how many measurements passed their checks (the others leave the plan as it is), and the
worst error among those that passed (what the doubt a measured plane keeps would have to cover).

Run: .build/ws/devel/env.sh .build/venv/bin/python bench/rotor_plane_closeup.py --out .build/bench [--scenarios 40]
"""

import argparse
import dataclasses
import json
import math
import sys
import time
from pathlib import Path

import numpy as np

from wind_turbine_inspection.detection import load_detector_config
from wind_turbine_inspection.detection.segmentation import segment
from wind_turbine_inspection.drones import load_adapter
from wind_turbine_inspection.geometry import Transform
from wind_turbine_inspection.planning import Observation, estimate_turbine, load_planning_config, plan_inspection
from wind_turbine_inspection.planning.rotor_plane import CloseView, measure_rotor_plane
from wind_turbine_inspection.sim.detection_truth import detection_truth
from wind_turbine_inspection.sim.render import SceneRenderer
from wind_turbine_inspection.sim.scenario import load_scenario, random_scenario
from wind_turbine_inspection.sim.simulator import scenario_camera
from wind_turbine_inspection.sim.trajectories import detection_pose
from wind_turbine_inspection.sim.world import build_world


def yaw_between(a: np.ndarray, b: np.ndarray) -> float:
    """Degrees from horizontal direction a to b, counter-clockwise."""
    return math.degrees(math.atan2(float(np.cross(a, b)[2]), float(a @ b)))


def measure(scenario, adapter, segmentation) -> dict:
    world = build_world(scenario)
    camera = scenario_camera(adapter.default_camera(), scenario.camera)
    position, yaw = detection_pose(world)
    pose = Transform.from_xyz_yaw(position, yaw) @ adapter.camera_mount()
    truth = detection_truth(world.turbine, camera, pose)
    observation = Observation(tuple(truth.hub_uv), tuple(truth.blade_angles), tuple(truth.blade_lengths_px))
    config = dataclasses.replace(load_planning_config(), distance_to_hub=scenario.start.distance_to_hub)
    turbine = estimate_turbine(observation, camera, pose, config, takeoff_xy=world.takeoff.translation[:2])
    hub_waypoint = plan_inspection(turbine, config, home=position).waypoints[0]
    settings = config.rotor_plane_measurement
    renderer = SceneRenderer(scenario, camera, world)
    views = []
    for right, up in settings.views:
        body = Transform.from_xyz_yaw(np.asarray(hub_waypoint.position) + turbine.right * right + [0.0, 0.0, up],
                                      hub_waypoint.yaw)
        camera_pose = body @ adapter.camera_mount()
        views.append(CloseView(camera_pose, segment(renderer.render(camera_pose, time_s=0.0, frame_index=0),
                                                    segmentation)))
    result = measure_rotor_plane(turbine, camera, views, settings)
    return {"scenario": scenario.name, "planned_error_deg": yaw_between(turbine.normal, world.turbine.normal),
            "ok": result.ok, "reason": result.reason, "blades": list(result.blades),
            "measured_error_deg": None if result.normal is None else yaw_between(result.normal, world.turbine.normal)}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--out", required=True, type=Path)
    parser.add_argument("--scenarios", type=int, default=40, help="random scenarios 1..N (and paper_sim)")
    args = parser.parse_args()
    if args.scenarios < 0:
        print("rotor_plane_closeup: --scenarios must be >= 0", file=sys.stderr)
        return 2
    adapter = load_adapter("bebop2")
    segmentation = load_detector_config("sim").segmentation
    scenarios = [load_scenario("paper_sim")] + [random_scenario(seed) for seed in range(1, args.scenarios + 1)]
    rows, started = [], time.monotonic()
    for k, scenario in enumerate(scenarios):
        row = measure(scenario, adapter, segmentation)
        rows.append(row)
        after = "--" if row["measured_error_deg"] is None else f"{row['measured_error_deg']:+.2f}"
        print(f"  [{k + 1}/{len(scenarios)}, {time.monotonic() - started:.0f} s] {row['scenario']:10s} planned "
              f"{row['planned_error_deg']:+6.1f} deg -> {after} ({'used' if row['ok'] else 'not used'}: "
              f"{row['reason']})", flush=True)
    used = [r for r in rows if r["ok"]]
    errors = np.abs([r["measured_error_deg"] for r in used]) if used else np.array([math.nan])
    planned = np.abs([r["planned_error_deg"] for r in rows])
    summary = {"scenarios": len(rows), "used": len(used),
               "planned_error_deg": {"median": float(np.median(planned)), "max": float(planned.max())},
               "measured_error_deg": {"median": float(np.median(errors)), "p90": float(np.percentile(errors, 90)),
                                      "max": float(errors.max())}}
    print(f"rotor_plane_closeup: {len(used)} of {len(rows)} measurements used; planned normal's error median "
          f"{summary['planned_error_deg']['median']:.1f} / max {summary['planned_error_deg']['max']:.1f} deg; "
          f"measured (used ones) median {summary['measured_error_deg']['median']:.2f} / p90 "
          f"{summary['measured_error_deg']['p90']:.2f} / max {summary['measured_error_deg']['max']:.2f} deg")
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "rotor_plane_closeup.json").write_text(json.dumps({"summary": summary, "rows": rows}, indent=2) + "\n")
    print(f"rotor_plane_closeup: wrote {args.out / 'rotor_plane_closeup.json'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
