"""Benchmark: the SLAM (issue 5) on simulator flights, every depth source, scored with evaluate_slam.

Parts (all by default; --parts to choose):
  paper     paper_sim inspection flight, 60 s at 30 Hz, tum_sim 640 x 360, its navdata's altd the
            altimeter and rotX / rotY the attitude: true depth, constant, init_only and scene, and
            variants of scene (no altimeter, the ground truth standing in for the altimeter and IMU,
            the turbine at D, bf 40, the core's th_depth 20) and of the others (bf 400)
  bebop     the same flight as bebop2, 856 x 480 with distortion, its odometry's z the altimeter and
            its odometry the tracker's motion prior: true depth, constant, init_only, scene (the best
            mode), scene without the odometry prior, without the altimeter (and the prior), with the
            takeoff height 5 % off, threaded mapping
  blackout  the bebop2 flight with 1 s of black frames at 30 s (slam_offline injects them): scene, and
            scene with th_depth 20
  random    the ten random scenarios (seeds 1..10, --seeds to choose), inspection flight, 60 s at 30 Hz, bebop2: scene
  long      a 10-minute flight at 10 Hz (climb, then four orbits of the tower at the takeoff distance),
            bebop2: scene; resident memory and the map's size at the end

Targets (issue 5): ATE SE(3) <= 0.05 m with synthetic depth and <= 0.02 m with true depth on paper_sim,
scale error <= 1 %, no frame lost; every random scenario <= 0.10 m; tracking <= 8 ms at 640 x 360
and <= 12 ms at 856 x 480; the runner >= 2x real time; < 1 GB over 10 minutes; LOST during a 1 s
blackout, OK within 1 s after it, within 0.1 m of the truth.

Run: .build/ws/devel/env.sh .build/venv/bin/python bench/slam.py --out .build/bench
Writes DIR/slam.json (and the plots and trajectories beside it in DIR/slam/). Bags go to --work
(default: a temporary folder) and are deleted unless --keep-bags.
"""

import argparse
import json
import math
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

PARTS = ("paper", "bebop", "random", "blackout", "long")


def log(text):
    print(f"slam bench: {text}", flush=True)


def run(command, prefix):
    """Run a command, passing its progress lines through; return its exit status."""
    started = time.monotonic()
    process = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, bufsize=1)
    for line in process.stdout:
        line = line.rstrip()
        if line:
            print(f"  [{prefix} {time.monotonic() - started:5.0f} s] {line}", flush=True)
    return process.wait()


def record(bag, scenario, trajectory, interface, duration, rate, depth_rate, seed=None):
    if bag.exists():
        log(f"reusing {bag}")
        return True
    command = ["rosrun", "wind_turbine_inspection", "record_dataset", "--scenario", scenario, "--trajectory",
               trajectory, "--interface", interface, "--out", str(bag), "--duration", str(duration),
               "--camera-rate", str(rate), "--depth-rate", str(depth_rate)]
    if seed is not None:
        command += ["--seed", str(seed)]
    return run(command, f"record {bag.stem}") == 0


def evaluate(bag, name, out_dir, work, options):
    out = out_dir / f"{name}.json"
    command = ["rosrun", "wind_turbine_inspection", "evaluate_slam", "--bag", str(bag), "--out", str(out),
               "--tmp-dir", str(work)] + options
    load_before = os.getloadavg()[0]
    status = run(command, name)
    if status != 0 and not out.exists():
        return {"name": name, "options": options, "error": f"evaluate_slam exit {status}"}
    with open(out, encoding="utf-8") as stream:
        r = json.load(stream)
    figures = {"name": name, "bag": bag.name, "options": options, "exit": status, "error": r.get("error"),
               "load_average": [round(load_before, 2), round(os.getloadavg()[0], 2)]}
    for key in ("depth_mode", "ate_se3_rmse_m", "ate_sim3_rmse_m", "scale", "scale_error", "lost_frames",
                "frames", "frames_not_initialised", "resets", "keyframes", "map_points", "realtime_factor",
                "max_rss_mb", "wall_s", "sequence_s", "image_width", "image_height", "mapping", "core_depth",
                "recovery", "lost_frames_outside_blackout", "recovered_after_blackout_s", "plot", "trajectory"):
        figures[key] = r.get(key)
    for key in ("tracking_ms", "mapping_ms", "total_ms"):
        figures[key] = r.get(key)
    for key in ("rpe_frame", "rpe_1s", "ate_se3_m", "synthetic_depth"):
        figures[key] = r.get(key)
    if figures["ate_se3_rmse_m"] is not None:
        t = (r.get("tracking_ms") or {}).get("mean")
        log(f"{name}: ATE SE(3) {figures['ate_se3_rmse_m']:.4f} m, Sim(3) {figures['ate_sim3_rmse_m']:.4f} m, "
            f"scale {figures['scale']:.4f}, lost {figures['lost_frames']}, tracking {t:.2f} ms/frame, "
            f"{figures['realtime_factor']:.2f}x real time, {figures['max_rss_mb']:.0f} MB")
    else:
        log(f"{name}: {figures['error']}")
    return figures


def long_flight_csv(path, minutes, speed=0.5):
    """Takeoff spot 1 m up, climb to the hub's height, then orbits of the tower facing it."""
    import numpy as np

    from wind_turbine_inspection.sim.scenario import load_scenario
    from wind_turbine_inspection.sim.world import build_world

    world = build_world(load_scenario("paper_sim"))
    start = world.takeoff.translation
    hub_z = float(world.turbine.hub[2])
    radius = float(np.hypot(start[0], start[1]))
    angle0 = math.atan2(start[1], start[0])
    rows = []
    omega = speed / radius
    ground = float(start[2])
    for t in np.arange(0.0, minutes * 60.0 + 1e-9, 0.05):
        z, a = ground + 1.0, angle0
        if 2.0 <= t < 14.0:  # climb to the hub's height (smooth step)
            s = (t - 2.0) / 12.0
            z = ground + 1.0 + (hub_z - ground - 1.0) * (3 * s * s - 2 * s ** 3)
        elif t >= 14.0:  # orbit, the angular speed ramping up over 4 s
            tau = t - 14.0
            z = hub_z
            a = angle0 + omega * (tau * tau / 8.0 if tau < 4.0 else tau - 2.0)
        rows.append((t, radius * math.cos(a), radius * math.sin(a), z, a + math.pi))
    with open(path, "w", encoding="utf-8") as stream:
        stream.write("t,x,y,z,yaw\n")
        for row in rows:
            stream.write(",".join(f"{v:.6f}" for v in row) + "\n")
    return radius


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--out", required=True, type=Path)
    parser.add_argument("--parts", default=",".join(PARTS), help=f"comma-separated, of {', '.join(PARTS)}")
    parser.add_argument("--work", type=Path, help="folder for the bags (default: a temporary one)")
    parser.add_argument("--keep-bags", action="store_true")
    parser.add_argument("--duration", type=float, default=60.0, help="s of the 60 s flights")
    parser.add_argument("--long-minutes", type=float, default=10.0)
    parser.add_argument("--seeds", default="1-10", help="random scenarios of the random part: 1-10, or 4,5,9")
    args = parser.parse_args()
    parts = [p for p in args.parts.split(",") if p]
    unknown = set(parts) - set(PARTS)
    if unknown:
        print(f"slam bench: unknown parts {', '.join(sorted(unknown))}", file=sys.stderr)
        return 2
    try:
        seeds = parse_seeds(args.seeds)
    except ValueError:
        print(f"slam bench: --seeds {args.seeds!r} is not a list like 1-10 or 4,5,9", file=sys.stderr)
        return 2
    args.out.mkdir(parents=True, exist_ok=True)
    detail = args.out / "slam"
    detail.mkdir(exist_ok=True)
    work = args.work or Path(tempfile.mkdtemp(prefix="slam_bench_"))
    work.mkdir(parents=True, exist_ok=True)
    results = {"date": time.strftime("%Y-%m-%d %H:%M"), "machine": {"cpus": os.cpu_count(),
               "load_average_start": [round(v, 2) for v in os.getloadavg()]}, "parts": parts, "runs": []}
    out_json = args.out / "slam.json"

    def save():
        results["machine"]["load_average_end"] = [round(v, 2) for v in os.getloadavg()]
        with open(out_json, "w", encoding="utf-8") as stream:
            json.dump(results, stream, indent=2)

    started = time.monotonic()
    bf400 = write_bf400(work)
    turbine = work / "turbine.yaml"
    with open(turbine, "w", encoding="utf-8") as stream:
        stream.write("synthetic_depth:\n  turbine_depth: true\n")
    th20 = work / "scene_th20.yaml"  # the scene profile with the "true" one's th_depth (before 2026-12-12 22:00)
    with open(th20, "w", encoding="utf-8") as stream:
        stream.write("slam_node:\n  depth_profiles:\n    scene: {depth: {bf: 400.0, th_depth: 20.0}}\n")
    try:
        if "paper" in parts:
            tum = work / "paper_sim_inspection_tum_sim.bag"
            log("paper_sim inspection flight, tum_sim 640 x 360, 30 Hz, true depth at 30 Hz, navdata (altimeter) 5 Hz")
            if not record(tum, "paper_sim", "inspection", "tum_sim", args.duration, 30, 30):
                raise RuntimeError("recording the paper_sim flight failed")
            for name, options in [
                ("paper_true", ["--depth", "true"]),
                ("paper_constant", ["--depth", "constant", "--distance", "10"]),
                ("paper_init_only", ["--depth", "init_only", "--distance", "10"]),
                ("paper_scene", ["--depth", "scene"]),
                ("paper_scene_no_altimeter", ["--depth", "scene", "--height-source", "takeoff", "--attitude", "level"]),
                ("paper_scene_th20", ["--depth", "scene", "--depth-config", str(th20)]),
                ("paper_scene_gt_altimeter_imu", ["--depth", "scene", "--height-source", "ground_truth",
                                                  "--attitude", "ground_truth"]),
                ("paper_scene_turbine", ["--depth", "scene", "--depth-config", str(turbine)]),
                ("paper_scene_bf40", ["--depth", "scene", "--no-profile"]),
                ("paper_constant_bf400", ["--depth", "constant", "--distance", "10", "--config", str(bf400)]),
                ("paper_init_only_bf400", ["--depth", "init_only", "--distance", "10", "--config", str(bf400)]),
            ]:
                results["runs"].append({"part": "paper", **evaluate(tum, name, detail, work, options)})
                save()
            if not args.keep_bags:
                tum.unlink(missing_ok=True)
        bebop = work / "paper_sim_inspection_bebop2.bag"
        if "bebop" in parts or "blackout" in parts:
            log("paper_sim inspection flight, bebop2 856 x 480, 30 Hz, true depth at 30 Hz, odometry (altimeter) 5 Hz")
            if not record(bebop, "paper_sim", "inspection", "bebop2", args.duration, 30, 30):
                raise RuntimeError("recording the bebop2 flight failed")
        if "bebop" in parts:
            for name, options in [
                ("bebop_true", ["--depth", "true"]),
                ("bebop_constant", ["--depth", "constant", "--distance", "10"]),
                ("bebop_init_only", ["--depth", "init_only", "--distance", "10"]),
                ("bebop_scene", ["--depth", "scene"]),
                ("bebop_scene_no_odometry", ["--depth", "scene", "--odometry-prior", "off"]),
                ("bebop_scene_no_altimeter", ["--depth", "scene", "--height-source", "takeoff",
                                              "--odometry-prior", "off"]),
                ("bebop_scene_height_plus5", ["--depth", "scene", "--camera-height", "1.05"]),
                ("bebop_scene_height_minus5", ["--depth", "scene", "--camera-height", "0.95"]),
                ("bebop_scene_threaded", ["--depth", "scene", "--threaded"]),
                ("bebop_scene_th20", ["--depth", "scene", "--depth-config", str(th20)]),
            ]:
                results["runs"].append({"part": "bebop", **evaluate(bebop, name, detail, work, options)})
                save()
        if "blackout" in parts:
            for name, options in [("blackout_scene", ["--depth", "scene", "--blackout", "30:1"]),
                                  ("blackout_scene_th20", ["--depth", "scene", "--blackout", "30:1",
                                                           "--depth-config", str(th20)])]:
                results["runs"].append({"part": "blackout", **evaluate(bebop, name, detail, work, options)})
                save()
        if not args.keep_bags and ("bebop" in parts or "blackout" in parts):
            bebop.unlink(missing_ok=True)
        if "random" in parts:
            from wind_turbine_inspection.sim.scenario import random_scenario

            for seed in seeds:
                bag = work / f"random_{seed}_inspection_bebop2.bag"
                scenario = random_scenario(seed)
                log(f"random:{seed} ({scenario.environment.ground}, D {scenario.start.distance_to_hub:.2f} m, "
                    f"rotor yaw {scenario.turbine.rotor_yaw_deg:.0f} deg), bebop2, 30 Hz")
                if not record(bag, "random", "inspection", "bebop2", args.duration, 30, 0, seed=seed):
                    results["runs"].append({"part": "random", "name": f"random_{seed}", "error": "recording failed"})
                    continue
                run_result = evaluate(bag, f"random_{seed}_scene", detail, work,
                                      ["--depth", "scene", "--distance", f"{scenario.start.distance_to_hub:.3f}"])
                run_result["scenario"] = {"seed": seed, "ground": scenario.environment.ground,
                                          "distance_to_hub": scenario.start.distance_to_hub,
                                          "rotor_yaw_deg": scenario.turbine.rotor_yaw_deg}
                results["runs"].append({"part": "random", **run_result})
                save()
                if not args.keep_bags:
                    bag.unlink(missing_ok=True)
        if "long" in parts:
            csv = work / "long_orbits.csv"
            radius = long_flight_csv(csv, args.long_minutes)
            bag = work / "long_orbits_bebop2.bag"
            log(f"{args.long_minutes:g}-minute flight: climb, then orbits of radius {radius:.1f} m at 0.5 m/s, "
                "bebop2 at 10 Hz")
            if record(bag, "paper_sim", str(csv), "bebop2", args.long_minutes * 60.0, 10, 0):
                results["runs"].append({"part": "long", **evaluate(bag, "long_scene", detail, work,
                                                                   ["--depth", "scene"])})
                save()
            if not args.keep_bags:
                bag.unlink(missing_ok=True)
    finally:
        if not args.keep_bags and args.work is None:
            shutil.rmtree(work, ignore_errors=True)
        results["wall_s"] = time.monotonic() - started
        save()
    summary(results)
    log(f"wrote {out_json}")
    return 0


def parse_seeds(text):
    """'1-10' or '4,5,9' (or both, '1-3,7') -> a list of ints; ValueError otherwise."""
    seeds = []
    for item in text.split(","):
        first, _, last = item.strip().partition("-")
        seeds += list(range(int(first), int(last or first) + 1))
    if not seeds:
        raise ValueError(text)
    return seeds


def write_bf400(work):
    path = work / "bf400.yaml"
    with open(path, "w", encoding="utf-8") as stream:
        stream.write("depth: {bf: 400.0, th_depth: 20.0}\n")
    return path


def summary(results):
    print("\n| run | ATE SE(3) m | Sim(3) m | scale | lost | tracking ms mean / median / p95 | real time | MB |")
    print("|---|---|---|---|---|---|---|---|")
    for r in results["runs"]:
        if r.get("ate_se3_rmse_m") is None:
            print(f"| {r['name']} | {r.get('error')} |||||||")
            continue
        t = r.get("tracking_ms") or {}
        print(f"| {r['name']} | {r['ate_se3_rmse_m']:.3f} | {r['ate_sim3_rmse_m']:.3f} | {r['scale']:.3f} | "
              f"{r['lost_frames']} | {t.get('mean', 0):.1f} / {t.get('median', 0):.1f} / {t.get('p95', 0):.1f} | "
              f"{r['realtime_factor']:.1f}x | {r['max_rss_mb']:.0f} |")


if __name__ == "__main__":
    sys.exit(main())
