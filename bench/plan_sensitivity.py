"""Benchmark: how the planned hub and waypoints err when D (the takeoff-to-hub distance) is off.

For paper_sim and random scenarios 1..10, the true detection of the simulator (exact hub pixel and
blade angles, from the detection view) is planned with D scaled by 0.8 .. 1.2, and the plan is
compared with the same plan (the same margin for the rotor yaw's doubt) on the true turbine: hub
error, the largest waypoint error, and the smallest clearance to the true turbine (target: standoff
3 m; issue 6).

`--detector N`: the rotor plane from the simulation detector instead (random scenarios 0..N-1, the
detection view rendered and detected): the error of the fitted rotor normal and the planned points'
smallest true clearance, for `fit` and the paper's `perpendicular` plane, and for the true detection.
`--tilt-deg S`: the drone hovers tilted, as in wind (roll and pitch drawn from N(0, S), seeded).

Run: .build/ws/devel/env.sh .build/venv/bin/python bench/plan_sensitivity.py --out .build/bench
     ... bench/plan_sensitivity.py --out .build/bench --detector 40 [--tilt-deg 2]
"""

import argparse
import dataclasses
import json
import math
import sys
import time
from pathlib import Path

import numpy as np

from wind_turbine_inspection.detection import TurbineDetector, load_detector_config
from wind_turbine_inspection.drones import load_adapter
from wind_turbine_inspection.geometry import Transform
from wind_turbine_inspection.planning import Observation, estimate_turbine, load_planning_config, plan_inspection
from wind_turbine_inspection.sim.detection_truth import detection_truth
from wind_turbine_inspection.sim.render import SceneRenderer
from wind_turbine_inspection.sim.scenario import load_scenario, random_scenario
from wind_turbine_inspection.sim.simulator import scenario_camera
from wind_turbine_inspection.sim.trajectories import detection_pose
from wind_turbine_inspection.sim.world import build_world

SCALES = (0.8, 0.9, 1.0, 1.1, 1.2)


def run(scenario_name: str, rotor_plane: str):
    world = build_world(load_scenario(scenario_name))
    adapter = load_adapter("bebop2")
    camera = adapter.default_camera()
    position, yaw = detection_pose(world)
    pose = Transform.from_xyz_yaw(position, yaw) @ adapter.camera_mount()
    truth = detection_truth(world.turbine, camera, pose)
    observation = Observation(tuple(truth.hub_uv), tuple(truth.blade_angles), tuple(truth.blade_lengths_px))
    d = world.scenario.start.distance_to_hub
    base = dataclasses.replace(load_planning_config(), rotor_plane=rotor_plane)
    rows = []
    for scale in SCALES:
        config = dataclasses.replace(base, distance_to_hub=d * scale)
        turbine = estimate_turbine(observation, camera, pose, config, takeoff_xy=world.takeoff.translation[:2])
        plan = plan_inspection(turbine, config, home=position)
        # the ideal: the same pattern, with the same margin for the yaw's doubt, on the true turbine
        ideal = plan_inspection(dataclasses.replace(world.turbine, facing_uncertainty=turbine.facing_uncertainty),
                                dataclasses.replace(base, distance_to_hub=d), home=position)
        points = [[w.position for w in p.waypoints
                   if w.kind.name != "TRANSIT" and (w.blade >= 0 or w.kind.name == "HUB")] for p in (plan, ideal)]
        errors = np.linalg.norm(np.array(points[0]) - np.array(points[1]), axis=1)
        clearance = world.turbine.distance(np.array(points[0]))
        rows.append({"scale": scale, "hub_error_m": float(np.linalg.norm(turbine.hub - world.turbine.hub)),
                     "hub_error_of_d": float(np.linalg.norm(turbine.hub - world.turbine.hub) / d),
                     "max_waypoint_error_m": float(errors.max()), "min_clearance_m": float(clearance.min())})
    return rows


def rotor_plane_from_the_detector(count: int, tilt_deg: float = 0.0):
    """Per random scenario: (true yaw, {source/mode: (normal error deg, smallest true clearance m)})."""
    detector = TurbineDetector(load_detector_config("sim"))
    adapter = load_adapter("bebop2")
    base = load_planning_config()
    rows, last_report = [], time.monotonic()
    tilts = np.random.default_rng(0).normal(0.0, math.radians(tilt_deg), (count, 2))
    for seed in range(count):
        scenario = random_scenario(seed)
        world = build_world(scenario)
        camera = scenario_camera(adapter.default_camera(), scenario.camera)
        position, yaw = detection_pose(world)
        pose = Transform.from_xyz_rpy(position, (*tilts[seed], yaw)) @ adapter.camera_mount()
        image = SceneRenderer(scenario, camera, world).render(pose, time_s=0.0, frame_index=0)
        detection = detector.detect(image)
        truth = detection_truth(world.turbine, camera, pose)
        if time.monotonic() - last_report > 3.0:
            print(f"  plan_sensitivity --detector: {seed + 1}/{count} scenarios", flush=True)
            last_report = time.monotonic()
        if not detection.found or len(detection.blade_angles) != 3 or not truth.rotor_in_view:
            continue
        sources = {"detector": Observation(tuple(detection.hub_uv), tuple(detection.blade_angles),
                                           tuple(detection.blade_lengths_px)),
                   "truth": Observation(tuple(truth.hub_uv), tuple(truth.blade_angles), tuple(truth.blade_lengths_px))}
        row = {"seed": seed, "rotor_yaw_deg": scenario.turbine.rotor_yaw_deg}
        for source, observation in sources.items():
            for mode in ("fit", "perpendicular"):
                config = dataclasses.replace(base, rotor_plane=mode, distance_to_hub=scenario.start.distance_to_hub)
                turbine = estimate_turbine(observation, camera, pose, config, takeoff_xy=world.takeoff.translation[:2])
                plan = plan_inspection(turbine, config, home=position)
                error = (turbine.facing_yaw - world.turbine.facing_yaw + math.pi) % (2 * math.pi) - math.pi
                row[f"{source}/{mode}"] = (math.degrees(error), float(world.turbine.distance(plan.positions).min()))
        rows.append(row)
    return rows


def print_rotor_plane_table(rows, count: int) -> None:
    print(f"plan_sensitivity --detector: {len(rows)} of {count} random detection views detected "
          "with three blades (Bebop 2 camera)")
    print("   plane                | normal error median / p90 / max (deg) | clearance median / min (m)")
    for key in ("detector/fit", "detector/perpendicular", "truth/fit", "truth/perpendicular"):
        errors = np.abs([r[key][0] for r in rows])
        clearance = np.array([r[key][1] for r in rows])
        print(f"   {key:20s} | {np.median(errors):5.1f} / {np.percentile(errors, 90):5.1f} / {errors.max():5.1f}"
              f"{'':15s} | {np.median(clearance):.2f} / {clearance.min():.2f}")


def write_json(folder: Path, name: str, data) -> None:
    folder.mkdir(parents=True, exist_ok=True)
    (folder / name).write_text(json.dumps(data, indent=2) + "\n")
    print(f"plan_sensitivity: wrote {folder / name}")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--out", required=True, type=Path)
    parser.add_argument("--detector", type=int, default=0, metavar="N",
                        help="the rotor plane from the simulation detector on random scenarios 0..N-1")
    parser.add_argument("--tilt-deg", type=float, default=0.0, metavar="S",
                        help="with --detector: the drone's roll and pitch drawn from N(0, S) deg, as in wind")
    args = parser.parse_args()
    if args.detector < 0 or not 0.0 <= args.tilt_deg <= 20.0:
        print("plan_sensitivity: --detector must be >= 0 and --tilt-deg within 0..20", file=sys.stderr)
        return 2
    if args.detector:
        rows = rotor_plane_from_the_detector(args.detector, args.tilt_deg)
        print_rotor_plane_table(rows, args.detector)
        write_json(args.out, "plan_rotor_plane.json", rows)
        return 0
    scenarios = ["paper_sim"] + [f"random:{s}" for s in range(1, 11)]
    results = {}
    for rotor_plane in ("fit", "perpendicular"):
        table = {name: run(name, rotor_plane) for name in scenarios}
        results[rotor_plane] = table
        print(f"plan_sensitivity: rotor_plane {rotor_plane}, medians over {len(scenarios)} scenarios "
              "(paper_sim and random 1-10):")
        print("   D scale | hub error (m) | hub error / D | max waypoint error (m) | min clearance (m)")
        for k, scale in enumerate(SCALES):
            column = [table[n][k] for n in scenarios]
            med = {key: float(np.median([r[key] for r in column])) for key in column[0] if key != "scale"}
            worst_clearance = min(r["min_clearance_m"] for r in column)
            print(f"   {scale:7.1f} | {med['hub_error_m']:13.3f} | {100 * med['hub_error_of_d']:11.2f} % | "
                  f"{med['max_waypoint_error_m']:22.3f} | {med['min_clearance_m']:.3f} (worst {worst_clearance:.3f})")
    write_json(args.out, "plan_sensitivity.json", results)
    return 0


if __name__ == "__main__":
    sys.exit(main())
