"""Simulator views the detection tests look at (a helper module, not a test)."""

import numpy as np

from wind_turbine_inspection.drones import load_adapter
from wind_turbine_inspection.geometry import Transform
from wind_turbine_inspection.sim.detection_truth import detection_truth
from wind_turbine_inspection.sim.render import SceneRenderer
from wind_turbine_inspection.sim.scenario import load_scenario
from wind_turbine_inspection.sim.simulator import scenario_camera
from wind_turbine_inspection.sim.trajectories import detection_pose
from wind_turbine_inspection.sim.world import build_world


def detection_views(drone="tum_sim", scenario="paper_sim", shifts_m=(0.0,)):
    """[(image, truth)] from the scenario's detection pose (the mission's first detection), level and
    facing the hub, moved along world x by each of `shifts_m`; truth is the simulator's DetectionTruth."""
    adapter = load_adapter(drone)
    loaded = load_scenario(scenario)
    world = build_world(loaded)
    camera = scenario_camera(adapter.default_camera(), loaded.camera)
    position, yaw = detection_pose(world)
    renderer = SceneRenderer(loaded, camera, world)
    views = []
    for shift in shifts_m:
        moved = np.asarray(position) + [shift, 0.0, 0.0]
        pose = Transform.from_xyz_rpy(moved, [0.0, 0.0, yaw]) @ adapter.camera_mount()
        views.append((renderer.render(pose), detection_truth(world.turbine, camera, pose)))
    return views
