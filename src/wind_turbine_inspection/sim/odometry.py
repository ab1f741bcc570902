"""The driver's odometry: the true velocity integrated with noise and a wandering bias, and a slow
yaw drift, as bebop_autonomy's odom (integrated from the firmware's speed estimate) behaves."""

from __future__ import annotations

import math

import numpy as np

from wind_turbine_inspection.geometry import Transform
from wind_turbine_inspection.sim.scenario import OdometryConfig


class DriftingOdometry:
    """odom <- base_link, starting at the identity where the drone is when the driver starts."""

    def __init__(self, config: OdometryConfig, seed: int, start: Transform):
        self.config = config
        self._rng = np.random.default_rng(seed + 104729)
        self._start_inverse = start.inverse()
        self._start_yaw = start.yaw
        self.position = np.zeros(3)
        self.yaw_error = 0.0
        self.bias = np.zeros(3)
        self._last_time = None

    def update(self, now: float, true_pose: Transform, true_velocity_world: np.ndarray):
        """Integrate to `now`; returns (odom <- base_link, velocity in base_link) as the driver reports them."""
        dt = 0.0 if self._last_time is None else max(0.0, now - self._last_time)
        self._last_time = now
        c = self.config
        if dt > 0.0:
            self.bias += self._rng.normal(0.0, c.velocity_bias * math.sqrt(dt / 10.0), 3)
            self.bias[2] *= 0.5  # the baro/sonar keeps the vertical honest
            self.yaw_error += math.radians(c.yaw_drift_deg_per_min) / 60.0 * dt
        start_frame_velocity = self._start_inverse.rotation.apply(true_velocity_world)
        measured = start_frame_velocity + self.bias + self._rng.normal(0.0, c.velocity_noise, 3)
        drift = Transform.from_xyz_yaw([0.0, 0.0, 0.0], self.yaw_error)
        self.position += drift.rotation.apply(measured) * dt
        true_in_start = self._start_inverse @ true_pose
        pose = Transform(drift.rotation * true_in_start.rotation, self.position.copy())
        pose.translation[2] = true_in_start.translation[2]  # altitude from the drone's height sensor
        body_velocity = true_pose.rotation.inv().apply(true_velocity_world)
        return pose, body_velocity
