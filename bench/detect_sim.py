"""Benchmark of the simulation detector against the simulator's ground truth: random scenarios
(`random_scenario(seed)`: any blade phase, rotor yaw, lighting, noise) seen from around the detection
pose, for the tum_sim (640x360) and Bebop 2 (856x480) cameras; negatives look away from the turbine.

Targets (issue 4): detection >= 99 % of views with the whole rotor in view, hub median <= 2 px and
p95 <= 5 px, blade angle median <= 0.5 deg, false detections <= 1 %, <= 5 ms per frame (median, one
core: the issue asks it of a 640 x 360 frame, so the Bebop 2's 856 x 480 views are held to more; a
miss says the frames' size). The exit status is 1 if a target is missed.

    .build/ws/devel/env.sh .build/venv/bin/python bench/detect_sim.py --scenarios 40 --out .build/bench
    ... bench/detect_sim.py --scenarios 10 --overlays .build/bench/sim   (overlays of the misses)
    ... bench/detect_sim.py --noise 8   (every view with 8 grey levels of extra sensor noise)
"""

import os

for _variable in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_variable, "1")

import argparse  # noqa: E402
import csv  # noqa: E402
import datetime  # noqa: E402
import functools  # noqa: E402
import hashlib  # noqa: E402
import json  # noqa: E402
import math  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402
from typing import Optional  # noqa: E402

import cv2  # noqa: E402
import numpy as np  # noqa: E402

from wind_turbine_inspection.detection import TurbineDetector, load_detector_config  # noqa: E402
from wind_turbine_inspection.drones import load_adapter  # noqa: E402
from wind_turbine_inspection.evaluation.detection_scoring import Label, score_detection, summarise  # noqa: E402
from wind_turbine_inspection.geometry import Transform  # noqa: E402
from wind_turbine_inspection.sim.detection_truth import detection_truth  # noqa: E402
from wind_turbine_inspection.sim.render import SceneRenderer  # noqa: E402
from wind_turbine_inspection.sim.scenario import load_scenario, random_scenario  # noqa: E402
from wind_turbine_inspection.sim.simulator import scenario_camera  # noqa: E402
from wind_turbine_inspection.sim.trajectories import detection_pose  # noqa: E402
from wind_turbine_inspection.sim.world import build_world  # noqa: E402

cv2.setNumThreads(1)
TARGETS = {"detection_rate": (">=", 0.99), "hub_median_px": ("<=", 2.0), "hub_p95_px": ("<=", 5.0),
           "angle_median_deg": ("<=", 0.5), "false_positive_rate": ("<=", 0.01), "ms_median": ("<=", 5.0)}
PROGRESS_EVERY_S = 3.0


def views(world, mount: Transform, rng: np.random.Generator, count: int):
    """Camera poses near the detection pose (the drone at the detection altitude, facing the hub,
    with lateral, vertical and heading errors), and one looking away (a negative)."""
    position, yaw = detection_pose(world)
    poses = []
    for _ in range(count):
        offset = np.array([rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0), rng.uniform(-0.6, 0.6)])
        body = Transform.from_xyz_rpy(position + offset, [rng.normal(0, 0.03), rng.normal(0, 0.03),
                                                          yaw + math.radians(rng.uniform(-8.0, 8.0))])
        poses.append((body @ mount, True))
    away = Transform.from_xyz_rpy(position, [0.0, 0.0, yaw + math.pi + rng.uniform(-0.5, 0.5)])
    poses.append((away @ mount, False))
    return poses


def view_file_name(drone: str, scenario: str, k: int, pose: Transform) -> str:
    """A cached view's file name; it carries a digest of the camera pose, since the views drawn for a
    scenario depend on the other options (--drones, --views, --scenarios draw from one generator)."""
    numbers = np.concatenate([pose.translation, pose.quaternion_xyzw])
    digest = hashlib.sha1(np.round(numbers, 6).tobytes()).hexdigest()[:10]
    return f"{drone}_{scenario.replace(':', '')}_{k}_{digest}.png"


def rendered_view(renderer, pose: Transform, k: int, cached: Optional[Path] = None) -> np.ndarray:
    """The view rendered (`renderer()` gives the scene's SceneRenderer), or read from `cached` where an
    earlier run wrote it (PNG, lossless)."""
    if cached is not None and cached.exists():
        image = cv2.imread(str(cached), cv2.IMREAD_COLOR)
        if image is not None:
            return cv2.cvtColor(image, cv2.COLOR_BGR2RGB)
    image = renderer().render(pose, time_s=0.1 * k, frame_index=k)
    if cached is not None:
        cached.parent.mkdir(parents=True, exist_ok=True)
        cv2.imwrite(str(cached), cv2.cvtColor(image, cv2.COLOR_RGB2BGR))
    return image


def write_overlay(path: Path, detector, image, detection, hub_uv) -> None:
    """The detector's debug image with the true hub ringed in magenta (misses are what to look at)."""
    overlay = detector.debug_image(image, detection)
    if hub_uv is not None:
        cv2.circle(overlay, (int(round(hub_uv[0])), int(round(hub_uv[1]))), 6, (255, 0, 255), 1, cv2.LINE_AA)
    path.parent.mkdir(parents=True, exist_ok=True)
    cv2.imwrite(str(path), cv2.cvtColor(overlay, cv2.COLOR_RGB2BGR))


def write_per_view(path: Path, rows) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "w", newline="") as stream:
        writer = csv.writer(stream)
        writer.writerow(["drone", "view", "positive", "detected", "hub_error_px", "max_angle_error_deg", "blades",
                         "ms"])
        for drone, view, positive, found, hub_error, angle_error, blades, ms in rows:
            writer.writerow([drone, view, positive, found, f"{hub_error:.3f}", f"{angle_error:.3f}", blades,
                             f"{ms:.2f}"])


def with_noise(image: np.ndarray, sigma: float, key: str) -> np.ndarray:
    """The view with Gaussian noise added the way the simulator's image_noise fault adds it, drawn
    from a generator seeded by the view's name (every detector under study sees the same noise)."""
    seed = int.from_bytes(hashlib.sha256(key.encode()).digest()[:8], "little")
    noisy = image.astype(np.float32) + np.random.default_rng(seed).normal(0.0, sigma, image.shape).astype(np.float32)
    return np.clip(noisy, 0, 255).astype(np.uint8)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--config", default="sim")
    parser.add_argument("--scenarios", type=int, default=40, help="random scenarios per camera (plus paper_sim)")
    parser.add_argument("--views", type=int, default=3, help="views per scenario")
    parser.add_argument("--drones", default="tum_sim,bebop2")
    parser.add_argument("--out", type=Path)
    parser.add_argument("--overlays", type=Path, help="write the debug overlay of each miss and false detection here")
    parser.add_argument("--frames", type=Path,
                        help="a folder of rendered views: read from it where it has them, written to it where not "
                             "(the same views for every detector under study; rendering is most of a run)")
    parser.add_argument("--noise", type=float, default=0.0,
                        help="extra Gaussian noise on every view, sigma in grey levels (as sim/faults.py's "
                             "image_noise)")
    parser.add_argument("--per-view", type=Path,
                        help="write every view's score here (CSV: drone,view,positive,detected,hub_error_px,"
                             "max_angle_error_deg,blades,ms), to list the misses or compare two detectors")
    args = parser.parse_args(argv)
    if args.scenarios < 0 or args.views < 1 or not 0.0 <= args.noise <= 100.0:
        print("detect_sim: --scenarios must be >= 0, --views >= 1 and --noise within 0..100", file=sys.stderr)
        return 2
    detector = TurbineDetector(load_detector_config(args.config))
    rng = np.random.default_rng(4)
    results, failures, rows = {}, [], []
    for drone in args.drones.split(","):
        adapter = load_adapter(drone)
        scores, skipped, sizes = [], 0, set()
        last_report = time.monotonic()
        names = ["paper_sim"] + [f"random:{seed}" for seed in range(args.scenarios)]
        for n, name in enumerate(names):
            scenario = load_scenario(name) if name == "paper_sim" else random_scenario(int(name.split(":")[1]))
            world = build_world(scenario)
            camera = scenario_camera(adapter.default_camera(), scenario.camera)
            sizes.add(f"{camera.width}x{camera.height}")
            # built only for a view the --frames folder lacks: building it is most of a cached run
            renderer = functools.cache(functools.partial(SceneRenderer, scenario, camera, world))
            for k, (pose, positive) in enumerate(views(world, adapter.camera_mount(), rng, args.views)):
                truth = detection_truth(world.turbine, camera, pose)
                if positive and not truth.rotor_in_view:
                    skipped += 1  # a partial view is not a miss of the whole-rotor target
                    continue
                if not positive and truth.hub_in_view:
                    continue
                cached = args.frames / view_file_name(drone, name, k, pose) if args.frames else None
                image = rendered_view(renderer, pose, k, cached)
                if args.noise > 0:
                    image = with_noise(image, args.noise, f"{drone}/{name}/{k}")
                detection = detector.detect(image)
                label = Label(f"{name}#{k}", tuple(truth.hub_uv) if positive else None,
                              tuple(math.degrees(a) for a in truth.blade_angles) if positive else ())
                score = score_detection(label, detection.found, detection.hub_uv, detection.blade_angles_deg,
                                        detection.elapsed_ms)
                scores.append(score)
                rows.append((drone, label.image, int(positive), int(detection.found), score.hub_error_px,
                             max(score.angle_errors_deg, default=math.nan), score.blades_detected, score.ms))
                if args.overlays and (detection.found != positive or (positive and score.hub_error_px > 5.0)):
                    write_overlay(args.overlays / f"{drone}_{name.replace(':', '')}_{k}.png", detector, image,
                                  detection, truth.hub_uv if positive else None)
            if time.monotonic() - last_report >= PROGRESS_EVERY_S:
                print(f"  {drone}: {n + 1}/{len(names)} scenarios", flush=True)
                last_report = time.monotonic()
        summary = summarise(scores)
        summary["partial_views_skipped"] = skipped
        summary["frame_sizes"] = sorted(sizes)
        results[drone] = summary
        print(f"detect_sim {drone}: {summary['positives']} views, {summary['negatives']} negatives: detected "
              f"{100 * summary['detection_rate']:.1f} %, hub median {summary['hub_median_px']:.2f} px, p95 "
              f"{summary['hub_p95_px']:.2f} px, angle median {summary['angle_median_deg']:.2f} deg, false "
              f"{100 * summary['false_positive_rate']:.1f} %, {summary['ms_median']:.2f} ms median", flush=True)
        for key, (sense, bound) in TARGETS.items():
            value = summary[key]
            if not (math.isfinite(value) and (value >= bound if sense == ">=" else value <= bound)):
                at = f", {' and '.join(summary['frame_sizes'])} frames" if key == "ms_median" else ""
                failures.append(f"{drone}: {key} {value:.3f} (target {sense} {bound}{at})")
    if args.out:
        args.out.mkdir(parents=True, exist_ok=True)
        (args.out / "detect_sim.json").write_text(json.dumps(
            {"date": datetime.date.today().isoformat(), "config": args.config, "results": results,
             "failures": failures}, indent=2))
    if args.per_view:
        write_per_view(args.per_view, rows)
    for failure in failures:
        print(f"detect_sim: MISSED {failure}")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
