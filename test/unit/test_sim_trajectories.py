"""Scripted flights for datasets: where they go, how they move, how they fail."""

import math

import numpy as np
import pytest

from wind_turbine_inspection.sim.scenario import load_scenario
from wind_turbine_inspection.sim.trajectories import (
    TrajectoryError,
    detection_pose,
    from_csv,
    ideal_inspection_waypoints,
    make_trajectory,
)
from wind_turbine_inspection.sim.world import build_world

WORLD = build_world(load_scenario("paper_sim"))


def test_hover_stays_at_the_detection_view():
    trajectory = make_trajectory("hover", WORLD)
    position, yaw = detection_pose(WORLD)
    assert position[2] == pytest.approx(WORLD.turbine.hub[2])
    samples = np.array([trajectory.position(t) for t in np.linspace(0, trajectory.duration, 50)])
    assert np.abs(samples - position).max() < 0.1
    assert abs(trajectory.yaw(3.0) - yaw) < math.radians(2.0)


def test_inspection_visits_every_waypoint_at_the_standoff():
    standoff = 3.0
    trajectory = make_trajectory("inspection", WORLD, standoff=standoff)
    samples = np.array([trajectory.position(t) for t in np.arange(0, trajectory.duration, 0.05)])
    for position, _, _ in ideal_inspection_waypoints(WORLD, standoff):
        assert np.linalg.norm(samples - position, axis=1).min() < 0.02
    turbine = WORLD.turbine
    tip_front = turbine.blade_tip(0) + turbine.normal * standoff
    assert np.linalg.norm(samples - tip_front, axis=1).min() < 0.02
    # never closer to the turbine than the standoff less the blade's half chord (straight moves in the plane)
    clearance = turbine.distance(samples)
    assert clearance.min() > standoff - turbine.blade_root_chord
    speeds = np.linalg.norm(np.diff(samples, axis=0), axis=1) / 0.05
    assert speeds.max() < 1.0  # minimum-jerk at 0.5 m/s mean peaks below 1 m/s


def test_orbit_circles_at_the_takeoff_distance_facing_the_hub():
    trajectory = make_trajectory("orbit", WORLD)
    centre = WORLD.turbine.hub[:2]
    for t in np.linspace(0, trajectory.duration, 17):
        p = trajectory.position(t)
        assert np.linalg.norm(p[:2] - centre) == pytest.approx(10.0, abs=1e-6)
        to_hub = math.atan2(centre[1] - p[1], centre[0] - p[0])
        assert abs((trajectory.yaw(t) - to_hub + math.pi) % (2 * math.pi) - math.pi) < 1e-6
    assert np.linalg.norm(trajectory.position(0.0) - trajectory.position(trajectory.duration)) < 1e-6


def test_bodies_tilt_to_accelerate():
    trajectory = make_trajectory("inspection", WORLD)
    tilts = [abs(trajectory.body_pose(t).rpy[1]) for t in np.arange(0, 60, 0.5)]
    assert max(tilts) > math.radians(0.5)  # accelerating needs tilt
    assert max(tilts) < math.radians(15.0)


def test_csv_trajectories(tmp_path):
    path = tmp_path / "line.csv"
    path.write_text("t,x,y,z,yaw\n0,0,0,1,0\n2,2,0,1,0\n4,2,2,1,1.57\n")
    trajectory = from_csv(path)
    assert trajectory.duration == 4.0 and trajectory.name == "line"
    assert trajectory.position(1.0) == pytest.approx([1.0, 0.0, 1.0])
    assert make_trajectory(str(path), WORLD).duration == 4.0


@pytest.mark.parametrize("text, words", [
    ("t,x,y\n0,0,0\n1,1,1\n", "needs a header"),
    ("t,x,y,z,yaw\n0,0,0,1,0\n0,1,0,1,0\n", "strictly increasing"),
    ("t,x,y,z,yaw\n0,0,0,1,0\n1,a,0,1,0\n", "not a number"),
    ("t,x,y,z,yaw\n0,0,0,1,0\n1,nan,0,1,0\n", "finite"),
])
def test_bad_csv_files_say_what_is_wrong(tmp_path, text, words):
    path = tmp_path / "bad.csv"
    path.write_text(text)
    with pytest.raises(TrajectoryError, match=words):
        from_csv(path)


def test_unknown_trajectories_and_missing_files():
    with pytest.raises(TrajectoryError, match="unknown trajectory 'loop'"):
        make_trajectory("loop", WORLD)
    with pytest.raises(TrajectoryError, match="cannot read"):
        from_csv("/nonexistent/path.csv")
