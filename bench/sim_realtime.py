"""Benchmark: how much faster than real time the simulator runs (issue 3: >= 10x with no consumers).

Three figures, each over the same simulated flight (take off and hover, paper_sim, Bebop 2):
  core           the ROS-free Simulator.step loop (physics, wind, odometry, schedules)
  node           sim_node at speed 0 on a private master, nobody subscribed (it renders nothing)
  node+camera    the same with a consumer of the camera stream (`rostopic hz`), so every frame is rendered

Run: .build/ws/devel/env.sh .build/venv/bin/python bench/sim_realtime.py --out .build/bench
"""

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from wind_turbine_inspection import PACKAGE_NAME
from wind_turbine_inspection.drones import load_adapter
from wind_turbine_inspection.ros.launch_session import LaunchSession
from wind_turbine_inspection.sim.scenario import load_scenario
from wind_turbine_inspection.sim.sim_config import load_sim_config
from wind_turbine_inspection.sim.simulator import Simulator


def core(seconds: float) -> dict:
    sim = Simulator(load_scenario("paper_sim"), load_adapter("bebop2"), load_sim_config())
    sim.quadrotor.takeoff(0.0)
    started = time.perf_counter()
    while sim.time < seconds:
        sim.step()
    wall = time.perf_counter() - started
    return {"sim_seconds": sim.time, "wall_seconds": wall, "realtime_factor": sim.time / wall}


def node(seconds: float, consume_camera: bool) -> dict:
    with tempfile.TemporaryDirectory() as tmp:
        stats = Path(tmp) / "stats.json"
        args = {"scenario": "paper_sim", "interface": "bebop2", "speed": "0", "duration": str(seconds),
                "auto_takeoff": "true", "stats_file": str(stats)}
        if consume_camera:
            args["wait_for_subscribers"] = "[/bebop/image_raw]"
        with LaunchSession(PACKAGE_NAME, "sim.launch", args, log_path=Path(tmp) / "launch.log") as session:
            consumer = None
            session.wait_for_nodes(["/sim"], timeout=60.0)  # the consumer needs the master up
            if consume_camera:
                consumer = subprocess.Popen(["rostopic", "hz", "/bebop/image_raw"], env=session.env,
                                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
            deadline = time.monotonic() + 30 + seconds * 5
            while session.running() and time.monotonic() < deadline:
                time.sleep(0.5)
            if consumer is not None:
                consumer.terminate()
                consumer.wait(10)
        if not stats.is_file():
            log = (Path(tmp) / "launch.log").read_text()[-2000:]
            raise RuntimeError(f"sim_node wrote no stats; the end of its log:\n{log}")
        result = json.loads(stats.read_text())
    result["realtime_factor"] = result["sim_seconds"] / result["wall_seconds"]
    return result


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--out", required=True, type=Path)
    parser.add_argument("--seconds", type=float, default=60.0, help="simulated seconds per run")
    args = parser.parse_args()
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    results = {}
    for name, run in (("core", lambda: core(args.seconds)), ("node", lambda: node(args.seconds, False)),
                      ("node+camera", lambda: node(args.seconds, True))):
        print(f"sim_realtime: {name} ...", flush=True)
        results[name] = run()
        r = results[name]
        extra = f", {r['frames_rendered']} frames rendered" if "frames_rendered" in r else ""
        print(f"sim_realtime: {name}: {r['sim_seconds']:.1f} simulated s in {r['wall_seconds']:.2f} wall s = "
              f"{r['realtime_factor']:.1f}x real time{extra}", flush=True)
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "sim_realtime.json").write_text(json.dumps(results, indent=2) + "\n")
    print(f"sim_realtime: wrote {args.out / 'sim_realtime.json'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
