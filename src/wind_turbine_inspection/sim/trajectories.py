"""Scripted flights for datasets: `hover` at the detection view, `inspection` along the ideal plan
of the scenario's true turbine, `orbit` around it, or a CSV file of poses.

A trajectory is sampled densely (base_link position and yaw in the world frame) and interpolated.
The body's roll and pitch are those a quadrotor needs for the flown acceleration against drag, so a
camera that is not stabilised tilts as it would in flight.
"""

from __future__ import annotations

import csv
import dataclasses
import math
import os
from typing import List, Sequence, Tuple

import numpy as np

from wind_turbine_inspection.drones.commands import GRAVITY
from wind_turbine_inspection.geometry import Transform
from wind_turbine_inspection.sim.world import World

TRAJECTORY_NAMES = ("hover", "inspection", "orbit")


class TrajectoryError(ValueError):
    pass


@dataclasses.dataclass(frozen=True)
class Trajectory:
    name: str
    times: np.ndarray  # s, increasing, from 0
    positions: np.ndarray  # N x 3, world
    yaws: np.ndarray  # N, rad (unwrapped)
    linear_drag: float = 0.5

    @property
    def duration(self) -> float:
        return float(self.times[-1])

    def position(self, t: float) -> np.ndarray:
        return np.array([np.interp(t, self.times, self.positions[:, k]) for k in range(3)])

    def yaw(self, t: float) -> float:
        return float(np.interp(t, self.times, self.yaws))

    def velocity(self, t: float, h: float = 0.01) -> np.ndarray:
        a, b = max(0.0, t - h), min(self.duration, t + h)
        return (self.position(b) - self.position(a)) / max(b - a, 1e-9)

    def acceleration(self, t: float, h: float = 0.05) -> np.ndarray:
        a, b = max(0.0, t - h), min(self.duration, t + h)
        return (self.velocity(b) - self.velocity(a)) / max(b - a, 1e-9)

    def body_pose(self, t: float) -> Transform:
        """world <- base_link, tilted as the flown acceleration (plus drag) requires."""
        yaw = self.yaw(t)
        need = self.acceleration(t)[:2] + self.linear_drag * self.velocity(t)[:2]
        c, s = math.cos(yaw), math.sin(yaw)
        forward, left = c * need[0] + s * need[1], -s * need[0] + c * need[1]
        pitch, roll_left = math.atan(forward / GRAVITY), math.atan(left / GRAVITY)
        return Transform.from_xyz_rpy(self.position(t), (-roll_left, pitch, yaw))

    def level_pose(self, t: float) -> Transform:
        return Transform.from_xyz_yaw(self.position(t), self.yaw(t))


def _segment(a: np.ndarray, b: np.ndarray, yaw_a: float, yaw_b: float, speed: float, yaw_rate: float,
             rate_hz: float) -> Tuple[np.ndarray, np.ndarray]:
    """A rest-to-rest move with a minimum-jerk profile (peak speed 1.875 x mean), yaw alongside."""
    distance = float(np.linalg.norm(b - a))
    turn = abs(yaw_b - yaw_a)
    duration = max(distance * 1.875 / speed, turn * 1.875 / yaw_rate, 1.0 / rate_hz)
    s = np.linspace(0.0, 1.0, max(2, int(math.ceil(duration * rate_hz)) + 1))[1:]
    shape = 10 * s ** 3 - 15 * s ** 4 + 6 * s ** 5
    return a + (b - a) * shape[:, None], yaw_a + (yaw_b - yaw_a) * shape


def from_waypoints(name: str, waypoints: Sequence[Tuple[np.ndarray, float, float]], speed: float = 0.5,
                   yaw_rate: float = 0.5, rate_hz: float = 200.0, linear_drag: float = 0.5) -> Trajectory:
    """Through (position, yaw, dwell seconds) waypoints, stopping at each."""
    positions: List[np.ndarray] = [np.asarray(waypoints[0][0], dtype=float)[None, :]]
    yaws: List[np.ndarray] = [np.array([waypoints[0][1]])]

    def dwell(seconds):
        n = int(round(seconds * rate_hz))
        if n:
            positions.append(np.repeat(positions[-1][-1:], n, axis=0))
            yaws.append(np.repeat(yaws[-1][-1:], n))

    dwell(waypoints[0][2])
    for position, yaw, wait in waypoints[1:]:
        here, here_yaw = positions[-1][-1], yaws[-1][-1]
        target_yaw = here_yaw + (yaw - here_yaw + math.pi) % (2 * math.pi) - math.pi  # the short way round
        p, y = _segment(here, np.asarray(position, dtype=float), here_yaw, target_yaw, speed, yaw_rate, rate_hz)
        positions.append(p)
        yaws.append(y)
        dwell(wait)
    all_positions = np.vstack(positions)
    return Trajectory(name, np.arange(len(all_positions)) / rate_hz, all_positions, np.concatenate(yaws),
                      linear_drag)


def detection_pose(world: World) -> Tuple[np.ndarray, float]:
    """Above the takeoff spot at the hub's height, facing the hub: where the mission detects."""
    position = world.takeoff.translation.copy()
    position[2] = world.turbine.hub[2]
    to_hub = world.turbine.hub[:2] - position[:2]
    return position, math.atan2(to_hub[1], to_hub[0])


def hover(world: World, duration: float = 10.0, rate_hz: float = 200.0, seed: int = 0) -> Trajectory:
    """Hovering at the detection pose, with the few centimetres of wander a real hover has."""
    position, yaw = detection_pose(world)
    times = np.arange(int(duration * rate_hz) + 1) / rate_hz
    rng = np.random.default_rng(seed + 31)
    wander = np.zeros((len(times), 4))
    for k, (amplitude, period) in enumerate(((0.03, 7.0), (0.03, 9.0), (0.02, 5.0), (0.01, 11.0))):
        phase = rng.uniform(0, 2 * math.pi)
        wander[:, k] = amplitude * np.sin(2 * math.pi * times / period + phase)
    positions = position[None, :] + wander[:, :3]
    return Trajectory("hover", times, positions, yaw + wander[:, 3])


def ideal_inspection_waypoints(world: World, standoff: float) -> List[Tuple[np.ndarray, float, float]]:
    """The paper's pattern on the true turbine: hub, then per blade mid-blade, tip and back to the hub,
    each `standoff` metres in front of the rotor plane with the camera perpendicular to it."""
    turbine = world.turbine
    facing = math.atan2(-turbine.normal[1], -turbine.normal[0])

    def front(point):
        return point + turbine.normal * standoff

    start, start_yaw = detection_pose(world)
    ground = world.takeoff.translation
    points = [(ground + np.array([0.0, 0.0, 1.0]), world.takeoff.yaw, 1.0), (start, start_yaw, 2.0),
              (front(turbine.hub), facing, 2.0)]
    for i in range(turbine.n_blades):
        points += [(front(turbine.blade_point(i, 0.5)), facing, 2.0), (front(turbine.blade_tip(i)), facing, 2.0),
                   (front(turbine.hub), facing, 1.0)]
    points.append((start, start_yaw, 1.0))
    return points


def inspection(world: World, standoff: float = 3.0, speed: float = 0.5) -> Trajectory:
    return from_waypoints("inspection", ideal_inspection_waypoints(world, standoff), speed=speed)


def orbit(world: World, speed: float = 0.5, rate_hz: float = 200.0) -> Trajectory:
    """A full circle around the tower at the takeoff distance and the hub height, facing the hub."""
    turbine = world.turbine
    centre = turbine.hub * np.array([1.0, 1.0, 0.0])
    start = world.takeoff.translation
    radius = float(np.linalg.norm(start[:2] - centre[:2]))
    start_angle = math.atan2(start[1] - centre[1], start[0] - centre[0])
    duration = 2 * math.pi * radius / speed
    times = np.arange(int(duration * rate_hz) + 1) / rate_hz
    # ease in and out so the circle starts and ends at rest
    s = times / duration
    angle = start_angle + 2 * math.pi * (s - np.sin(2 * math.pi * s) / (2 * math.pi))
    positions = np.column_stack([centre[0] + radius * np.cos(angle), centre[1] + radius * np.sin(angle),
                                 np.full(len(times), turbine.hub[2])])
    return Trajectory("orbit", times, positions, angle + math.pi)


def from_csv(path: os.PathLike) -> Trajectory:
    """CSV with a header: t,x,y,z,yaw (world frame, seconds, metres, radians); t increasing."""
    try:
        with open(path, newline="", encoding="utf-8") as stream:
            rows = list(csv.DictReader(stream))
    except OSError as err:
        raise TrajectoryError(f"{path}: cannot read: {err.strerror}") from None
    need = ("t", "x", "y", "z", "yaw")
    if not rows or any(k not in rows[0] for k in need):
        raise TrajectoryError(f"{path}: needs a header with the columns {','.join(need)} and at least two rows")
    try:
        data = np.array([[float(row[k]) for k in need] for row in rows])
    except (TypeError, ValueError) as err:
        raise TrajectoryError(f"{path}: not a number: {err}") from None
    if len(data) < 2 or not np.all(np.isfinite(data)) or np.any(np.diff(data[:, 0]) <= 0):
        raise TrajectoryError(f"{path}: needs >= 2 finite rows with strictly increasing t")
    return Trajectory(os.path.splitext(os.path.basename(os.fspath(path)))[0], data[:, 0] - data[0, 0], data[:, 1:4],
                      np.unwrap(data[:, 4]))


def make_trajectory(name_or_csv: str, world: World, **options) -> Trajectory:
    if name_or_csv.endswith(".csv"):
        return from_csv(name_or_csv)
    makers = {"hover": hover, "inspection": inspection, "orbit": orbit}
    if name_or_csv not in makers:
        raise TrajectoryError(f"unknown trajectory {name_or_csv!r}: use {', '.join(TRAJECTORY_NAMES)} or a .csv file")
    return makers[name_or_csv](world, **options)
