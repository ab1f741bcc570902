"""Benchmark: the rotor plane measured from close views at the hub waypoint (planning/rotor_plane.py).

For paper_sim and random scenarios 1..N: the simulator's true detection from the detection view
is planned as the mission would (the paper's plane, facing the line of sight); the views of
`rotor_plane_measurement.views` around the plan's hub waypoint are rendered (Bebop 2 camera, the
drone level and facing the planned normal), segmented with the simulation detector's segmentation,
and measured. Printed per scenario and summarised: the planned normal's yaw error, the measured
one's, how many measurements passed their checks (the others leave the plan as it is), and the
worst error among those that passed (what the doubt a measured plane keeps would have to cover).

In flight the views are taken by a drone that tilts in the wind (the Bebop's camera is stabilised,
so the image stays level but the pose the SLAM gives is the camera's, with its errors):
`--tilt-deg S` renders each view with the camera's roll and pitch drawn from N(0, S), and
`--pose-noise-m M --pose-noise-deg A` hands the measurement the camera poses with errors drawn from
N(0, M) per axis and N(0, A) about each axis (seeded). `--standoff-margin M` plans M m farther off,
as the mission does for the gusts it measured (0.1-1 m): the views are taken that much farther
(and spread as much, `spread_views_with_distance`). `--set NAME=VALUE` (repeatable) changes one of
planning.yaml's `rotor_plane_measurement` settings, VALUE in YAML (`--set "views=[[0,0],[0,-1],[0,1]]"`).

Run: .build/ws/devel/env.sh .build/venv/bin/python bench/rotor_plane_closeup.py --out .build/bench [--scenarios 40]
     [--tilt-deg 1 --pose-noise-m 0.02 --pose-noise-deg 0.3]
"""

import argparse
import dataclasses
import json
import math
import sys
import time
from pathlib import Path

import numpy as np
import yaml

from wind_turbine_inspection.detection import load_detector_config
from wind_turbine_inspection.detection.segmentation import segment
from wind_turbine_inspection.drones import load_adapter
from wind_turbine_inspection.geometry import Transform
from wind_turbine_inspection.planning import (
    Observation,
    estimate_turbine,
    load_planning_config,
    plan_inspection,
    with_standoff_margin,
)
from wind_turbine_inspection.planning.rotor_plane import CloseView, heading_change, measure_rotor_plane
from wind_turbine_inspection.schema import ConfigError
from wind_turbine_inspection.sim.detection_truth import detection_truth
from wind_turbine_inspection.sim.render import SceneRenderer
from wind_turbine_inspection.sim.scenario import load_scenario, random_scenario
from wind_turbine_inspection.sim.simulator import scenario_camera
from wind_turbine_inspection.sim.trajectories import detection_pose
from wind_turbine_inspection.sim.world import build_world


def yaw_between(a: np.ndarray, b: np.ndarray) -> float:
    """Degrees from horizontal direction a to b, counter-clockwise."""
    return math.degrees(heading_change(a, b))


def perturbed(pose: Transform, rng: np.random.Generator, metres: float, degrees: float) -> Transform:
    """The pose moved by N(0, metres) per axis and turned by N(0, degrees) about each axis."""
    error = Transform.from_xyz_rpy(rng.normal(0.0, metres, 3), np.radians(rng.normal(0.0, degrees, 3)))
    return pose @ error


def planning_config(settings: dict):
    """planning.yaml with `settings` of its rotor_plane_measurement replaced; ValueError naming what
    is wrong."""
    config = load_planning_config()
    names = {f.name for f in dataclasses.fields(config.rotor_plane_measurement)}
    unknown = sorted(set(settings) - names)
    if unknown:
        raise ValueError(f"no rotor_plane_measurement setting {', '.join(unknown)} "
                         f"(there are: {', '.join(sorted(names))})")
    if "views" in settings:
        settings = {**settings, "views": tuple(tuple(float(v) for v in view) for view in settings["views"])}
    measurement = dataclasses.replace(config.rotor_plane_measurement, **settings)
    try:
        measurement.validate()
    except (ConfigError, TypeError) as err:  # a value out of bounds, or of the wrong type
        raise ValueError(str(err)) from err
    return dataclasses.replace(config, rotor_plane_measurement=measurement)


def measure(scenario, adapter, segmentation, rng=None, tilt_deg=0.0, noise_m=0.0, noise_deg=0.0,
            standoff_margin=0.0, planning=None) -> dict:
    """One scenario measured; `planning`: the planner's configuration (planning.yaml by default)."""
    world = build_world(scenario)
    camera = scenario_camera(adapter.default_camera(), scenario.camera)
    position, yaw = detection_pose(world)
    pose = Transform.from_xyz_yaw(position, yaw) @ adapter.camera_mount()
    truth = detection_truth(world.turbine, camera, pose)
    observation = Observation(tuple(truth.hub_uv), tuple(truth.blade_angles), tuple(truth.blade_lengths_px))
    config = dataclasses.replace(with_standoff_margin(planning or load_planning_config(), standoff_margin),
                                 distance_to_hub=scenario.start.distance_to_hub)
    turbine = estimate_turbine(observation, camera, pose, config, takeoff_xy=world.takeoff.translation[:2])
    hub_waypoint = plan_inspection(turbine, config, home=position).waypoints[0]
    settings = config.rotor_plane_measurement
    renderer = SceneRenderer(scenario, camera, world)
    views = []
    rng = rng or np.random.default_rng(0)
    for right, up in settings.views:
        body = Transform.from_xyz_yaw(np.asarray(hub_waypoint.position) + turbine.right * right + [0.0, 0.0, up],
                                      hub_waypoint.yaw)
        camera_pose = body @ adapter.camera_mount()
        if tilt_deg > 0.0:  # roll and pitch of the camera: about its optical axis and its x axis
            roll, pitch = np.radians(rng.normal(0.0, tilt_deg, 2))
            camera_pose = camera_pose @ Transform.from_xyz_rpy([0.0, 0.0, 0.0], [pitch, 0.0, roll])
        mask = segment(renderer.render(camera_pose, time_s=0.0, frame_index=0), segmentation)
        seen_from = perturbed(camera_pose, rng, noise_m, noise_deg) if noise_m > 0 or noise_deg > 0 else camera_pose
        views.append(CloseView(seen_from, mask))
    result = measure_rotor_plane(turbine, camera, views, settings)
    return {"scenario": scenario.name, "planned_error_deg": yaw_between(turbine.normal, world.turbine.normal),
            "ok": result.ok, "reason": result.reason, "blades": list(result.blades),
            "strength": None if math.isnan(result.strength) else round(result.strength, 3),
            "measured_error_deg": None if result.normal is None else yaw_between(result.normal, world.turbine.normal)}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--out", required=True, type=Path)
    parser.add_argument("--scenarios", type=int, default=40, help="random scenarios 1..N (and paper_sim)")
    parser.add_argument("--tilt-deg", type=float, default=0.0, help="the views' roll and pitch, N(0, S) deg")
    parser.add_argument("--pose-noise-m", type=float, default=0.0, help="the poses' position error, N(0, M) m")
    parser.add_argument("--pose-noise-deg", type=float, default=0.0, help="the poses' rotation error, N(0, A) deg")
    parser.add_argument("--standoff-margin", type=float, default=0.0,
                        help="plan M m farther off, as the mission does for its gusts (the views farther too)")
    parser.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                        help="a rotor_plane_measurement setting, VALUE in YAML (repeatable)")
    args = parser.parse_args()
    settings = {}
    for item in args.set:
        name, equals, value = item.partition("=")
        try:
            if not equals:
                raise ValueError("expected NAME=VALUE")
            settings[name.strip()] = yaml.safe_load(value)
        except (ValueError, yaml.YAMLError) as err:
            print(f"rotor_plane_closeup: --set {item!r}: {err}", file=sys.stderr)
            return 2
    try:
        planning = planning_config(settings)
    except (ValueError, TypeError) as err:
        print(f"rotor_plane_closeup: --set: {err}", file=sys.stderr)
        return 2
    if args.scenarios < 0 or min(args.tilt_deg, args.pose_noise_m, args.pose_noise_deg, args.standoff_margin) < 0:
        print("rotor_plane_closeup: --scenarios, --tilt-deg, the pose noise and the margin must be >= 0",
              file=sys.stderr)
        return 2
    rng = np.random.default_rng(0)
    adapter = load_adapter("bebop2")
    segmentation = load_detector_config("sim").segmentation
    scenarios = [load_scenario("paper_sim")] + [random_scenario(seed) for seed in range(1, args.scenarios + 1)]
    rows, started = [], time.monotonic()
    for k, scenario in enumerate(scenarios):
        row = measure(scenario, adapter, segmentation, rng, args.tilt_deg, args.pose_noise_m, args.pose_noise_deg,
                      args.standoff_margin, planning)
        rows.append(row)
        after = "--" if row["measured_error_deg"] is None else f"{row['measured_error_deg']:+.2f}"
        print(f"  [{k + 1}/{len(scenarios)}, {time.monotonic() - started:.0f} s] {row['scenario']:10s} planned "
              f"{row['planned_error_deg']:+6.1f} deg -> {after} ({'used' if row['ok'] else 'not used'}: "
              f"{row['reason']})", flush=True)
    used = [r for r in rows if r["ok"]]
    planned = np.abs([r["planned_error_deg"] for r in rows])

    def spread(chosen):
        errors = np.abs([r["measured_error_deg"] for r in chosen]) if chosen else np.array([math.nan])
        return {"count": len(chosen), "median": float(np.median(errors)), "p90": float(np.percentile(errors, 90)),
                "max": float(errors.max())}

    beyond = [r for r in rows if abs(r["planned_error_deg"]) > 15.0]
    summary = {"scenarios": len(rows), "used": len(used), "tilt_deg": args.tilt_deg,
               "standoff_margin_m": args.standoff_margin, "settings": settings,
               "pose_noise_m": args.pose_noise_m, "pose_noise_deg": args.pose_noise_deg,
               "planned_error_deg": {"median": float(np.median(planned)), "max": float(planned.max())},
               "measured_error_deg": spread(used),
               # the two doubts the re-planned pattern keeps (planning.yaml): one axis, two or more
               "single_axis_error_deg": spread([r for r in used if len(r["blades"]) == 1]),
               "several_axes_error_deg": spread([r for r in used if len(r["blades"]) > 1]),
               "beyond_15_deg": {"scenarios": len(beyond), "used": sum(r["ok"] for r in beyond)}}
    print(f"rotor_plane_closeup: {len(used)} of {len(rows)} measurements used; planned normal's error median "
          f"{summary['planned_error_deg']['median']:.1f} / max {summary['planned_error_deg']['max']:.1f} deg; "
          f"measured (used ones) median {summary['measured_error_deg']['median']:.2f} / p90 "
          f"{summary['measured_error_deg']['p90']:.2f} / max {summary['measured_error_deg']['max']:.2f} deg")
    for key, name in (("single_axis_error_deg", "one axis"), ("several_axes_error_deg", "two or more")):
        part = summary[key]
        print(f"  {name}: {part['count']} used, median {part['median']:.2f} / p90 {part['p90']:.2f} / max "
              f"{part['max']:.2f} deg")
    print(f"  planned normal beyond 15 deg: {summary['beyond_15_deg']['used']} of "
          f"{summary['beyond_15_deg']['scenarios']} measured")
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "rotor_plane_closeup.json").write_text(json.dumps({"summary": summary, "rows": rows}, indent=2) + "\n")
    print(f"rotor_plane_closeup: wrote {args.out / 'rotor_plane_closeup.json'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
