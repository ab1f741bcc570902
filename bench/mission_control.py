"""Benchmark: the waypoint state machine flying the paper_sim inspection plan on the simulated
quadrotor, for the Bebop 2, AR.Drone 2 and tum_sim interfaces (issue 7): the settle time per
waypoint and the tracking error along the plan (distance from the straight line between
consecutive waypoints), with paper_sim's wind, the true pose fed back (no SLAM).

Run: .build/ws/devel/env.sh .build/venv/bin/python bench/mission_control.py --out .build/bench
"""

import argparse
import json
import sys
from pathlib import Path

import numpy as np

from wind_turbine_inspection.control.gains import load_control_config
from wind_turbine_inspection.control.waypoint_controller import Phase, PoseEstimate, Target, WaypointController
from wind_turbine_inspection.drones import BodyVelocity, FlyingState, load_adapter
from wind_turbine_inspection.geometry import Transform
from wind_turbine_inspection.planning import Observation, estimate_turbine, load_planning_config, plan_inspection
from wind_turbine_inspection.sim.detection_truth import detection_truth
from wind_turbine_inspection.sim.quadrotor import Quadrotor
from wind_turbine_inspection.sim.scenario import load_scenario
from wind_turbine_inspection.sim.sim_config import load_sim_config
from wind_turbine_inspection.sim.trajectories import detection_pose
from wind_turbine_inspection.sim.wind import Wind
from wind_turbine_inspection.sim.world import build_world

DT = 0.005


def segment_distance(p, a, b):
    ab = b - a
    t = np.clip((p - a) @ ab / max(ab @ ab, 1e-12), 0.0, 1.0)
    return float(np.linalg.norm(p - (a + t * ab)))


def fly(interface: str):
    scenario = load_scenario("paper_sim")
    world = build_world(scenario)
    adapter = load_adapter(interface)
    control = load_control_config()
    # the plan from the true detection at the detection view
    position, yaw = detection_pose(world)
    camera = adapter.default_camera()
    camera_pose = Transform.from_xyz_yaw(position, yaw) @ adapter.camera_mount()
    truth = detection_truth(world.turbine, camera, camera_pose)
    config = load_planning_config()
    turbine = estimate_turbine(Observation(tuple(truth.hub_uv), tuple(truth.blade_angles),
                                           tuple(truth.blade_lengths_px)), camera, camera_pose, config,
                               takeoff_xy=world.takeoff.translation[:2])
    plan = plan_inspection(turbine, config, home=position)

    ground = world.takeoff.translation
    quad = Quadrotor(adapter, load_sim_config().airframe, Transform.from_xyz_yaw(ground, yaw))
    quad.state.position = np.asarray(position, dtype=float).copy()  # start in the air at the detection view
    quad.state.flying_state = FlyingState.HOVERING
    wind = Wind(scenario.wind, scenario.seed)
    controller = WaypointController(control)
    period = 1.0 / control.rate_hz
    t, next_control, previous = 0.0, 0.0, np.asarray(position, dtype=float)
    settle_times, errors = [], []
    for waypoint in plan.waypoints:
        target = Target(waypoint.position, waypoint.yaw)
        goal = np.asarray(waypoint.position)
        controller.reset()
        started = t
        while t - started < 120.0:
            if t >= next_control - 1e-9:
                s = quad.state
                command, phase, _ = controller.step(PoseEstimate(tuple(s.position), s.yaw, t), target, t, period)
                body = s.level_pose().rotation.inv().apply(s.velocity)
                quad.receive(adapter.command(command, BodyVelocity(vx=body[0], vy=body[1])), t)
                next_control += period
                errors.append(segment_distance(s.position, previous, goal))
                if phase is Phase.SETTLED:
                    break
            t += DT
            quad.step(DT, t, wind.step(DT))
        settle_times.append(t - started)
        previous = goal
    return {"interface": interface, "waypoints": len(plan.waypoints),
            "settle_time_s": {"median": float(np.median(settle_times)), "max": float(np.max(settle_times)),
                              "all": [round(v, 2) for v in settle_times]},
            "tracking_error_m": {"median": float(np.median(errors)), "p95": float(np.percentile(errors, 95)),
                                 "max": float(np.max(errors))},
            "flight_time_s": t}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--out", required=True, type=Path)
    args = parser.parse_args()
    results = []
    for interface in ("bebop2", "ardrone2", "tum_sim"):
        r = fly(interface)
        results.append(r)
        print(f"mission_control: {interface}: {r['waypoints']} waypoints in {r['flight_time_s']:.0f} s; settle time "
              f"median {r['settle_time_s']['median']:.1f} s, max {r['settle_time_s']['max']:.1f} s; tracking error "
              f"median {r['tracking_error_m']['median']:.3f} m, p95 {r['tracking_error_m']['p95']:.3f} m, "
              f"max {r['tracking_error_m']['max']:.3f} m", flush=True)
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "mission_control.json").write_text(json.dumps(results, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
