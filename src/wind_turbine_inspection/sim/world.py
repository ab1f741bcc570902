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
    # the scenario's sizes carry the model's names; its angles are in degrees
    sizes = {f.name: getattr(t, f.name) for f in dataclasses.fields(TurbineModel) if hasattr(t, f.name)}
    # Towards the drone from the hub is +x; the rotor faces rotor_yaw away from that.
    turbine = TurbineModel(**sizes, facing_yaw=math.radians(t.rotor_yaw_deg), phase=math.radians(t.phase_deg))
    hub_ground = turbine.hub * np.array([1.0, 1.0, 0.0])
    # facing -x (towards the hub), the drone's right is +y
    position = hub_ground + np.array([start.distance_to_hub, start.lateral_offset, 0.0])
    heading = math.pi + math.radians(start.heading_error_deg)
    return World(scenario=scenario, turbine=turbine, takeoff=Transform.from_xyz_yaw(position, heading))
