"""A scripted flight rendered into a time-ordered stream of samples (camera frames, true depth, ground
truth, the driver's odometry, the AR.Drone's navdata with its altimeter, detection truth), ROS-free;
`record_dataset` writes them into a bag.
Deterministic: the same scenario, trajectory and options give the same samples, byte for byte."""

from __future__ import annotations

import dataclasses
from typing import Any, Iterator, Optional

import numpy as np

from wind_turbine_inspection.drones import DroneAdapter
from wind_turbine_inspection.sim.odometry import DriftingOdometry
from wind_turbine_inspection.sim.scenario import Scenario, scenario_as_dict
from wind_turbine_inspection.sim.schedule import RateSchedule
from wind_turbine_inspection.sim.sim_config import SimConfig
from wind_turbine_inspection.sim.simulator import scenario_camera
from wind_turbine_inspection.sim.trajectories import Trajectory
from wind_turbine_inspection.sim.world import build_world

NAVDATA_TYPE = "ardrone_autonomy/Navdata"

# Bag stamps start here rather than at 0, which ROS tools read as "no stamp".
EPOCH = 1.0


@dataclasses.dataclass(frozen=True)
class Sample:
    stamp: float  # s
    kind: str  # static, camera, depth, ground_truth, odometry, navdata, detection_truth
    data: Any


@dataclasses.dataclass(frozen=True)
class DatasetOptions:
    camera_rate_hz: Optional[float] = None  # default: the drone's camera rate
    depth_rate_hz: float = 10.0  # true depth on every camera frame at most; 0 = none
    ground_truth_rate_hz: float = 100.0
    duration: Optional[float] = None  # s, default: the whole trajectory

    def __post_init__(self):
        if self.camera_rate_hz is not None and not self.camera_rate_hz > 0:
            raise ValueError(f"camera rate must be > 0, got {self.camera_rate_hz}")
        if not self.depth_rate_hz >= 0:
            raise ValueError(f"depth rate must be >= 0, got {self.depth_rate_hz}")
        if not self.ground_truth_rate_hz > 0:
            raise ValueError(f"ground truth rate must be > 0, got {self.ground_truth_rate_hz}")
        if self.duration is not None and not self.duration > 0:
            raise ValueError(f"duration must be > 0, got {self.duration}")


def world_description(world) -> dict:
    """The true turbine and scenario as plain data (the /sim/turbine message)."""
    return {"turbine": world.turbine.as_dict(), "hub": world.turbine.hub.tolist(),
            "takeoff": {"xyz": world.takeoff.translation.tolist(), "yaw": world.takeoff.yaw},
            "scenario": scenario_as_dict(world.scenario)}


def dataset_samples(scenario: Scenario, adapter: DroneAdapter, config: SimConfig, trajectory: Trajectory,
                    options: Optional[DatasetOptions] = None, renderer=None) -> Iterator[Sample]:
    """Yield the samples of the flight in stamp order (at equal stamps: camera before depth)."""
    options = options or DatasetOptions()
    from wind_turbine_inspection.sim.detection_truth import detection_truth
    from wind_turbine_inspection.sim.render import SceneRenderer

    world = build_world(scenario)
    camera = scenario_camera(adapter.default_camera(), scenario.camera)
    camera_rate = options.camera_rate_hz or scenario.camera.rate_hz or adapter.config.camera.rate_hz
    sensors = config.sensors(adapter.config.adapter)
    renderer = renderer or SceneRenderer(scenario, camera, world=world)
    mount = adapter.camera_mount()
    odometry = DriftingOdometry(scenario.odometry, scenario.seed, trajectory.body_pose(0.0)) \
        if sensors.odometry_rate_hz > 0 and adapter.topics.odometry else None
    duration = min(trajectory.duration, options.duration or trajectory.duration)

    dt = 1.0 / config.physics_rate_hz
    schedules = {"camera": RateSchedule(camera_rate), "ground_truth": RateSchedule(options.ground_truth_rate_hz)}
    if options.depth_rate_hz > 0:
        schedules["depth"] = RateSchedule(min(options.depth_rate_hz, camera_rate))
    if odometry is not None:
        schedules["odometry"] = RateSchedule(sensors.odometry_rate_hz)
    # the AR.Drone drivers report attitude, velocity and the altimeter in the navdata that carries the
    # flying state (sent at the simulator's state rate, as sim_node does)
    if adapter.config.message_types.get("flying_state") == NAVDATA_TYPE:
        schedules["navdata"] = RateSchedule(config.state_rate_hz)
    ground_z = float(world.takeoff.translation[2])

    yield Sample(EPOCH, "static", {"camera": camera, "world": world_description(world)})
    frame = 0
    steps = int(round(duration / dt))
    for k in range(steps + 1):
        t = k * dt
        stamp = EPOCH + t
        due = {name for name, schedule in schedules.items() if name != "depth" and schedule.due(t)}
        if not due:
            continue
        body = trajectory.body_pose(t)
        velocity = trajectory.velocity(t)
        if "ground_truth" in due:
            yaw_rate = (trajectory.yaw(min(duration, t + 0.01)) - trajectory.yaw(max(0.0, t - 0.01))) / 0.02
            yield Sample(stamp, "ground_truth", (body, body.rotation.inv().apply(velocity), yaw_rate))
        if "odometry" in due:
            yield Sample(stamp, "odometry", odometry.update(t, body, velocity))
        if "navdata" in due:  # (body pose, body velocity, height above the ground, time)
            yield Sample(stamp, "navdata", (body, body.rotation.inv().apply(velocity),
                                            float(body.translation[2]) - ground_z, t))
        if "camera" in due:
            base = trajectory.level_pose(t) if sensors.camera_stabilised else body
            camera_pose = base @ mount
            frame += 1
            yield Sample(stamp, "camera", renderer.render(camera_pose, time_s=t, frame_index=frame))
            yield Sample(stamp, "detection_truth", detection_truth(world.turbine, camera, camera_pose,
                                                                   defects=scenario.turbine.defects))
            # depth only on camera frames, so every depth image has the header of an RGB image
            if "depth" in schedules and schedules["depth"].due(t):
                yield Sample(stamp, "depth", renderer.render_depth(camera_pose).astype(np.float32))
