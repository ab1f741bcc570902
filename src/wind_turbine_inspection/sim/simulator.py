"""The simulator's core, ROS-free: the world of a scenario, the quadrotor speaking one driver's
conventions, wind, the driver's odometry, the battery, and the camera. `step()` advances the
physics by one tick and says which output streams are due; the node publishes them.
"""

from __future__ import annotations

import dataclasses
from typing import Optional, Set

import numpy as np

from wind_turbine_inspection.drones import DroneAdapter
from wind_turbine_inspection.geometry import PinholeCamera, Transform
from wind_turbine_inspection.sim.odometry import DriftingOdometry
from wind_turbine_inspection.sim.quadrotor import Quadrotor
from wind_turbine_inspection.sim.scenario import CameraConfig, Scenario
from wind_turbine_inspection.sim.schedule import RateSchedule
from wind_turbine_inspection.sim.sim_config import SimConfig
from wind_turbine_inspection.sim.wind import Wind
from wind_turbine_inspection.sim.world import build_world

STREAMS = ("clock", "camera", "ground_truth", "odometry", "state")


def scenario_camera(default: PinholeCamera, override: CameraConfig) -> PinholeCamera:
    """The impersonated drone's camera with the scenario's overrides applied."""
    camera = default
    if override.width is not None or override.height is not None:
        camera = camera.scaled(override.width or camera.width, override.height or camera.height)
    keys = ("fx", "fy", "cx", "cy", "distortion")
    changes = {k: getattr(override, k) for k in keys if getattr(override, k) is not None}
    return dataclasses.replace(camera, **changes) if changes else camera


class Simulator:
    def __init__(self, scenario: Scenario, adapter: DroneAdapter, config: SimConfig, interface: Optional[str] = None):
        self.scenario = scenario
        self.adapter = adapter
        self.config = config
        self.sensors = config.sensors(interface or adapter.config.adapter)
        self.world = build_world(scenario)
        self.camera = scenario_camera(adapter.default_camera(), scenario.camera)
        self.camera_rate_hz = scenario.camera.rate_hz or adapter.config.camera.rate_hz
        self.camera_mount = adapter.camera_mount()
        self.quadrotor = Quadrotor(adapter, config.airframe, self.world.takeoff)
        self.wind = Wind(scenario.wind, scenario.seed)
        self.wind_now = self.wind.mean.copy()
        self.odometry = (DriftingOdometry(scenario.odometry, scenario.seed, self.world.takeoff)
                         if self.sensors.odometry_rate_hz > 0 else None)
        self.battery_percent = config.battery.start_percent
        self.dt = 1.0 / config.physics_rate_hz
        self.time = 0.0
        self.frame_index = 0
        self._schedules = {"clock": RateSchedule(config.clock_rate_hz),
                           "camera": RateSchedule(self.camera_rate_hz),
                           "ground_truth": RateSchedule(config.ground_truth_rate_hz),
                           "state": RateSchedule(config.state_rate_hz)}
        if self.odometry is not None:
            self._schedules["odometry"] = RateSchedule(self.sensors.odometry_rate_hz)
        self._renderer = None

    # --- time -------------------------------------------------------------------------------------

    def step(self) -> Set[str]:
        """Advance one physics tick; the names of the streams due at the new time."""
        self.time += self.dt
        self.wind_now = self.wind.step(self.dt)
        self.quadrotor.step(self.dt, self.time, self.wind_now)
        if self.quadrotor.state.flying_state.airborne or self.quadrotor.state.flying_state.value == "taking_off":
            drain = 100.0 / (self.config.battery.flight_minutes * 60.0)
            self.battery_percent = max(0.0, self.battery_percent - drain * self.dt)
        due = {name for name, schedule in self._schedules.items() if schedule.due(self.time)}
        if "camera" in due:
            self.frame_index += 1
        return due

    # --- what the sensors see ---------------------------------------------------------------------

    @property
    def state(self):
        return self.quadrotor.state

    def body_pose(self) -> Transform:
        """world <- base_link (ground truth)."""
        return self.quadrotor.state.pose()

    def camera_pose(self) -> Transform:
        """world <- camera optical frame; a stabilised camera keeps the horizon level."""
        state = self.quadrotor.state
        base = state.level_pose() if self.sensors.camera_stabilised else state.pose()
        return base @ self.camera_mount

    def odometry_reading(self):
        """(odom <- base_link, body velocity) as the driver reports it, or None without odometry."""
        if self.odometry is None:
            return None
        return self.odometry.update(self.time, self.body_pose(), self.quadrotor.state.velocity)

    @property
    def renderer(self):
        if self._renderer is None:
            from wind_turbine_inspection.sim.render import SceneRenderer  # heavy: textures are built once, on demand

            self._renderer = SceneRenderer(self.scenario, self.camera, world=self.world)
        return self._renderer

    def render(self) -> np.ndarray:
        return self.renderer.render(self.camera_pose(), time_s=self.time, frame_index=self.frame_index)

    def render_depth(self) -> np.ndarray:
        return self.renderer.render_depth(self.camera_pose())

    def detection_truth(self):
        from wind_turbine_inspection.sim.detection_truth import detection_truth

        return detection_truth(self.world.turbine, self.camera, self.camera_pose(),
                               defects=self.scenario.turbine.defects)
