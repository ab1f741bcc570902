"""Plans and planner inputs as plain data (YAML/JSON files for the offline tool, and the reports)."""

from __future__ import annotations

import math
from typing import Optional, Sequence, Tuple

import numpy as np

from wind_turbine_inspection.geometry import Transform
from wind_turbine_inspection.planning.estimate import Observation, ObservationError
from wind_turbine_inspection.planning.plan import Plan, PlannedWaypoint, WaypointKind
from wind_turbine_inspection.schema import ConfigError


def plan_as_dict(plan: Plan, frame_id: str = "map") -> dict:
    turbine = plan.turbine
    return {
        "frame_id": frame_id,
        "hub": [round(float(v), 4) for v in turbine.hub],
        "rotor_normal": [round(float(v), 6) for v in turbine.normal],
        "blade_angles_deg": [round(math.degrees(a), 3) for a in turbine.blade_angles],
        "blade_length": round(turbine.blade_length, 4),
        "standoff": plan.standoff,
        "distance_to_hub": plan.distance_to_hub,
        "turbine": turbine.as_dict(),
        "waypoints": [{"index": i, "kind": w.kind.name, "blade": w.blade, "capture": w.capture,
                       "position": [round(v, 4) for v in w.position], "yaw_deg": round(math.degrees(w.yaw), 3)}
                      for i, w in enumerate(plan.waypoints)],
    }


def observation_from_dict(data: dict, source: str = "detection") -> Observation:
    """{hub_u, hub_v, blade_angles_deg (list or 'a;b;c'), blade_lengths_px (optional)}: detect_images' units."""
    try:
        angles = data["blade_angles_deg"]
        if isinstance(angles, str):
            angles = [float(a) for a in angles.split(";") if a.strip()]
        lengths = data.get("blade_lengths_px", [])
        observation = Observation(hub_uv=(float(data["hub_u"]), float(data["hub_v"])),
                                  blade_angles=tuple(math.radians(float(a)) for a in angles),
                                  blade_lengths_px=tuple(float(v) for v in lengths))
    except KeyError as err:
        raise ConfigError(source, f"missing {err.args[0]!r}") from None
    except (TypeError, ValueError) as err:
        raise ConfigError(source, f"not a detection: {err}") from None
    return observation


def pose_from_dict(data: dict, source: str = "pose") -> Transform:
    """{position: [x, y, z], orientation: [qx, qy, qz, qw]}: the camera's optical frame in the map."""
    try:
        position = [float(v) for v in data["position"]]
        orientation = [float(v) for v in data["orientation"]]
        if len(position) != 3 or len(orientation) != 4:
            raise ValueError("position takes 3 numbers, orientation 4 (qx, qy, qz, qw)")
        if not all(math.isfinite(v) for v in position + orientation):
            raise ValueError("NaN or infinite values")
        return Transform.from_xyz_quaternion(position, orientation)
    except KeyError as err:
        raise ConfigError(source, f"missing {err.args[0]!r}") from None
    except (TypeError, ValueError) as err:
        raise ConfigError(source, f"not a pose: {err}") from None


def validate_observation_values(observation: Observation, n_blades: int = 3,
                                image_size: Optional[Sequence[int]] = None) -> None:
    """ObservationError for what the planner cannot use (before any geometry)."""
    observation.validate(n_blades)
    if image_size is not None:
        width, height = image_size
        u, v = observation.hub_uv
        if not (-0.5 <= u <= width - 0.5 and -0.5 <= v <= height - 0.5):
            raise ObservationError(f"the hub pixel ({u:.1f}, {v:.1f}) lies outside the {width}x{height} image")
    if observation.blade_lengths_px and np.any(np.asarray(observation.blade_lengths_px) < 0):
        raise ObservationError("negative blade lengths")


def waypoints_from_dict(data: dict, source: str = "plan") -> Tuple[PlannedWaypoint, ...]:
    """The waypoints of a plan file written by plan_inspection (plan_as_dict)."""
    try:
        waypoints = tuple(PlannedWaypoint(position=tuple(float(v) for v in w["position"]),
                                          yaw=math.radians(float(w["yaw_deg"])), kind=WaypointKind[w["kind"]],
                                          blade=int(w.get("blade", -1)), capture=bool(w.get("capture", False)))
                          for w in data["waypoints"])
    except KeyError as err:
        raise ConfigError(source, f"missing or unknown {err.args[0]!r}") from None
    except (TypeError, ValueError) as err:
        raise ConfigError(source, f"not a plan: {err}") from None
    if not waypoints or any(len(w.position) != 3 or not all(math.isfinite(v) for v in (*w.position, w.yaw))
                            for w in waypoints):
        raise ConfigError(source, "a plan needs waypoints with three finite coordinates and a finite yaw")
    return waypoints
