"""Benchmark of the simulator's camera renderer on one core: frames/s of SceneRenderer.render and the
time of render_depth, for the tum_sim camera (640x360, ideal) and the Bebop 2 camera (856x480, with
lens distortion), along an orbit of the paper_sim turbine at hub height, facing the hub.

Targets (issue 3): render >= 100 frames/s at 640x360 and >= 60 frames/s at 856x480 (medians); the
exit status is 1 if one is missed. `--images DIR` also writes the documentation frames
(DIR/scenario_<name>.png: the Bebop 2 view from the takeoff spot at hub height of each shipped scenario,
scaled to DOC_WIDTH pixels so a noisy frame stays a small PNG).

    .build/ws/devel/env.sh .build/venv/bin/python bench/sim_render.py --out .build/bench
    .build/ws/devel/env.sh .build/venv/bin/python bench/sim_render.py --out .build/bench --images docs/images
"""

import os

# one core: the numeric libraries read these when they are first imported
for _variable in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_variable, "1")

import argparse  # noqa: E402
import datetime  # noqa: E402
import json  # noqa: E402
import math  # noqa: E402
import platform  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import cv2  # noqa: E402
import numpy as np  # noqa: E402

from wind_turbine_inspection.drones import load_adapter  # noqa: E402
from wind_turbine_inspection.geometry import Transform  # noqa: E402
from wind_turbine_inspection.sim.render import SceneRenderer  # noqa: E402
from wind_turbine_inspection.sim.scenario import load_scenario  # noqa: E402
from wind_turbine_inspection.sim.world import build_world  # noqa: E402

TARGET_FPS = {"tum_sim": 100.0, "bebop2": 60.0}
PROGRESS_EVERY_S = 3.0
DEPTH_FRAMES = 50
DOC_SCENARIOS = ("paper_sim", "paper_real", "random:3")
DOC_WIDTH = 600  # px: the 856-px frame, downscaled (INTER_AREA), keeps the PNG under 400 KB


def orbit(world, mount: Transform, frames: int):
    """Camera poses around the hub at the takeoff distance and hub height, facing the hub, gently bobbing."""
    hub = world.turbine.hub
    radius = world.distance_to_hub
    poses = []
    for i in range(frames):
        angle = 2.0 * math.pi * i / frames
        position = hub + np.array([radius * math.cos(angle), radius * math.sin(angle), 0.5 * math.sin(3.0 * angle)])
        body = Transform.from_xyz_rpy(position,
                                      [0.04 * math.sin(5.0 * angle), 0.03 * math.cos(4.0 * angle), angle + math.pi])
        poses.append(body @ mount)
    return poses


def measure(scenario, world, drone: str, frames: int) -> dict:
    adapter = load_adapter(drone)
    camera = adapter.default_camera()
    started = time.perf_counter()
    renderer = SceneRenderer(scenario, camera, world)
    setup_s = time.perf_counter() - started
    print(f"  {drone}: renderer built in {setup_s:.2f} s (textures, lens map)", flush=True)
    poses = orbit(world, adapter.camera_mount(), frames)
    renderer.render(poses[0])  # warm-up
    times = []
    last_report = time.monotonic()
    for i, pose in enumerate(poses):
        t0 = time.perf_counter()
        renderer.render(pose, time_s=i / 30.0, frame_index=i)
        times.append(time.perf_counter() - t0)
        if time.monotonic() - last_report >= PROGRESS_EVERY_S:
            print(f"  {drone}: {i + 1}/{frames} frames, median so far {1000.0 * np.median(times):.2f} ms", flush=True)
            last_report = time.monotonic()
    depth_times = []
    for pose in poses[:: max(1, frames // DEPTH_FRAMES)][:DEPTH_FRAMES]:
        t0 = time.perf_counter()
        renderer.render_depth(pose)
        depth_times.append(time.perf_counter() - t0)
    ms = 1000.0 * np.asarray(times)
    median = float(np.median(ms))
    return {"camera": drone, "width": camera.width, "height": camera.height, "distorted": camera.is_distorted,
            "canvas": list(renderer.lens.canvas_size), "frames": frames, "setup_s": round(setup_s, 3),
            "render_median_ms": round(median, 3), "render_p95_ms": round(float(np.percentile(ms, 95)), 3),
            "render_fps_median": round(1000.0 / median, 1), "target_fps": TARGET_FPS[drone],
            "meets_target": bool(1000.0 / median >= TARGET_FPS[drone]),
            "depth_median_ms": round(1000.0 * float(np.median(depth_times)), 3)}


def write_images(folder: Path) -> None:
    """The documentation frames: what the Bebop 2 publishes after climbing to hub height at the takeoff spot."""
    folder.mkdir(parents=True, exist_ok=True)
    adapter = load_adapter("bebop2")
    for name in DOC_SCENARIOS:
        scenario = load_scenario(name)
        world = build_world(scenario)
        renderer = SceneRenderer(scenario, adapter.default_camera(), world)
        pose = world.takeoff @ Transform.from_xyz_rpy([0.0, 0.0, world.turbine.hub_height], [0.0, 0.0, 0.0]) \
            @ adapter.camera_mount()
        image = renderer.render(pose, time_s=0.0, frame_index=0)
        height = int(round(image.shape[0] * DOC_WIDTH / image.shape[1]))
        image = cv2.resize(image, (DOC_WIDTH, height), interpolation=cv2.INTER_AREA)
        path = folder / f"scenario_{name.replace(':', '_')}.png"
        cv2.imwrite(str(path), cv2.cvtColor(image, cv2.COLOR_RGB2BGR), [cv2.IMWRITE_PNG_COMPRESSION, 9])
        print(f"wrote {path} ({path.stat().st_size // 1024} KB)")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--out", required=True, type=Path, help="folder for sim_render.json")
    parser.add_argument("--frames", type=int, default=300, help="frames per camera (default 300)")
    parser.add_argument("--scenario", default="paper_sim", help="scenario name or file (default paper_sim)")
    parser.add_argument("--images", type=Path, help="also write the documentation frames into this folder")
    args = parser.parse_args()
    if args.frames < 10:
        parser.error("--frames must be at least 10")
    cv2.setNumThreads(1)
    scenario = load_scenario(args.scenario)
    world = build_world(scenario)
    print(f"sim_render: {args.frames} frames per camera of {scenario.name}, one core "
          f"(cv2 threads {cv2.getNumThreads()}, OMP_NUM_THREADS={os.environ.get('OMP_NUM_THREADS')})", flush=True)
    results = []
    for drone in ("tum_sim", "bebop2"):
        result = measure(scenario, world, drone, args.frames)
        results.append(result)
        print(f"{drone} {result['width']}x{result['height']}: render median {result['render_median_ms']:.2f} ms, "
              f"p95 {result['render_p95_ms']:.2f} ms, {result['render_fps_median']:.1f} frames/s "
              f"(target {result['target_fps']:.0f}: {'met' if result['meets_target'] else 'MISSED'}); "
              f"render_depth median {result['depth_median_ms']:.2f} ms", flush=True)
    report = {"benchmark": "sim_render", "date": datetime.datetime.now().isoformat(timespec="seconds"),
              "command": " ".join([Path(sys.executable).name] + sys.argv), "scenario": scenario.name,
              "machine": {"platform": platform.platform(), "processor": platform.processor() or platform.machine(),
                          "cpus": os.cpu_count()},
              "threads": 1, "opencv": cv2.__version__, "numpy": np.__version__, "results": results}
    args.out.mkdir(parents=True, exist_ok=True)
    path = args.out / "sim_render.json"
    path.write_text(json.dumps(report, indent=2) + "\n")
    print(f"wrote {path}")
    if args.images is not None:
        write_images(args.images)
    return 0 if all(r["meets_target"] for r in results) else 1


if __name__ == "__main__":
    sys.exit(main())
