"""The world a scenario describes: the true turbine and the drone's takeoff pose, in the `world`
frame (simulator ground truth only: z up, origin at the tower base, the takeoff spot on +x)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from wind_turbine_inspection.geometry import Transform, TurbineModel
from wind_turbine_inspection.sim.scenario import Scenario


@dataclasses.dataclass(frozen=True)
class World:
    scenario: Scenario
    turbine: TurbineModel
    takeoff: Transform  # world <- base_link, on the ground at the takeoff spot

    @property
    def distance_to_hub(self) -> float:
        return self.scenario.start.distance_to_hub


def build_world(scenario: Scenario) -> World:
    t, start = scenario.turbine, scenario.start
    # Towards the drone from the hub is +x; the rotor faces rotor_yaw away from that.
    turbine = TurbineModel(
        hub_height=t.hub_height, blade_length=t.blade_length, facing_yaw=math.radians(t.rotor_yaw_deg),
        phase=math.radians(t.phase_deg), n_blades=t.n_blades, blade_root_chord=t.blade_root_chord,
        blade_tip_chord=t.blade_tip_chord, hub_radius=t.hub_radius, nacelle_length=t.nacelle_length,
        nacelle_width=t.nacelle_width, nacelle_height=t.nacelle_height, tower_base_radius=t.tower_base_radius,
        tower_top_radius=t.tower_top_radius)
    hub_ground = turbine.hub * np.array([1.0, 1.0, 0.0])
    # facing -x (towards the hub), the drone's right is +y
    position = hub_ground + np.array([start.distance_to_hub, start.lateral_offset, 0.0])
    heading = math.pi + math.radians(start.heading_error_deg)
    return World(scenario=scenario, turbine=turbine, takeoff=Transform.from_xyz_yaw(position, heading))
