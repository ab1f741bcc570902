"""A horizontal-axis wind turbine in a z-up frame: the one geometry the simulator renders, the planner
estimates from a detection, and the evaluation measures clearance against.

Conventions:
- The tower stands on the ground at `base` (its axis is vertical). The rotor faces `normal`, a
  horizontal unit vector from the rotor plane towards the side the drone inspects from.
- Seen from the front (looking along -normal), `right` and `up` span the rotor plane. Blade i
  points at angle phase + i * 2 pi / n, counter-clockwise from `right`: the same convention as
  image blade angles (counter-clockwise from +u with v down), so a camera facing the rotor
  squarely sees blade angles equal to these. phase = pi/2 puts blade 0 straight up (inverted Y).
- Distances to the surfaces model the blades and the tower as tapered round rods (radius = half
  the chord, or the tower radius), the hub as a sphere and the nacelle as a box. A round rod as
  thick as the chord is fatter than a real blade, so clearances are conservative.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Dict, List, Tuple

import numpy as np

UP = np.array([0.0, 0.0, 1.0])


@dataclasses.dataclass(frozen=True)
class TurbineModel:
    hub_height: float  # m, hub centre above the tower base
    blade_length: float  # m, hub centre to blade tip
    facing_yaw: float  # rad, heading of `normal` (CCW from +x)
    phase: float  # rad, angle of blade 0 in the rotor plane
    base: Tuple[float, float, float] = (0.0, 0.0, 0.0)
    n_blades: int = 3
    blade_root_chord: float = 0.5
    blade_tip_chord: float = 0.15
    hub_radius: float = 0.35
    nacelle_length: float = 1.6
    nacelle_width: float = 0.8
    nacelle_height: float = 0.8
    tower_base_radius: float = 0.35
    tower_top_radius: float = 0.2
    # rad: how far the real rotor may face from `facing_yaw` (an estimate's doubt; 0 for a known turbine)
    facing_uncertainty: float = 0.0

    def __post_init__(self):
        for name in ("hub_height", "blade_length", "blade_root_chord", "blade_tip_chord", "hub_radius",
                     "nacelle_length", "nacelle_width", "nacelle_height", "tower_base_radius", "tower_top_radius"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"turbine {name} must be a positive length, got {value}")
        if not (math.isfinite(self.facing_uncertainty) and 0.0 <= self.facing_uncertainty < math.pi / 2):
            raise ValueError(f"turbine facing_uncertainty must be within [0, pi/2), got {self.facing_uncertainty}")
        if self.n_blades < 1:
            raise ValueError(f"turbine n_blades must be >= 1, got {self.n_blades}")
        if self.blade_length <= self.hub_radius:
            raise ValueError("turbine blades must reach beyond the hub")
        if self.blade_length >= self.hub_height:
            raise ValueError(f"blades of {self.blade_length} m would hit the ground from a {self.hub_height} m hub")

    # --- frame of the rotor ------------------------------------------------------------------------

    @property
    def normal(self) -> np.ndarray:
        return np.array([math.cos(self.facing_yaw), math.sin(self.facing_yaw), 0.0])

    @property
    def right(self) -> np.ndarray:
        """The rotor plane's horizontal axis, pointing right for a viewer in front of the rotor."""
        return np.cross(-self.normal, UP)

    @property
    def up(self) -> np.ndarray:
        return UP.copy()

    @property
    def tower_top(self) -> np.ndarray:
        return np.asarray(self.base, dtype=float) + UP * (self.hub_height - self.nacelle_height / 2.0)

    @property
    def overhang(self) -> float:
        """Horizontal distance from the tower axis to the hub centre."""
        return self.nacelle_length / 2.0 + 0.8 * self.hub_radius

    @property
    def hub(self) -> np.ndarray:
        return np.asarray(self.base, dtype=float) + UP * self.hub_height + self.normal * self.overhang

    @property
    def nacelle_centre(self) -> np.ndarray:
        return np.asarray(self.base, dtype=float) + UP * self.hub_height

    # --- blades -----------------------------------------------------------------------------------

    @property
    def blade_angles(self) -> Tuple[float, ...]:
        return tuple((self.phase + i * 2.0 * math.pi / self.n_blades) % (2.0 * math.pi) for i in range(self.n_blades))

    def blade_direction(self, i: int) -> np.ndarray:
        angle = self.blade_angles[i]
        return math.cos(angle) * self.right + math.sin(angle) * UP

    def blade_point(self, i: int, fraction: float) -> np.ndarray:
        """The point on blade i's axis at `fraction` of the blade length from the hub centre."""
        return self.hub + self.blade_direction(i) * (fraction * self.blade_length)

    def blade_tip(self, i: int) -> np.ndarray:
        return self.blade_point(i, 1.0)

    def blade_chord(self, fraction: np.ndarray) -> np.ndarray:
        """Chord (m) along the blade: root chord at the hub surface, tapering linearly to the tip chord."""
        root = self.hub_radius / self.blade_length
        t = np.clip((np.asarray(fraction, dtype=float) - root) / (1.0 - root), 0.0, 1.0)
        return self.blade_root_chord + (self.blade_tip_chord - self.blade_root_chord) * t

    def blade_outline(self, i: int, samples: int = 6) -> np.ndarray:
        """Front-face outline of blade i (2*samples x 3, world), root to tip along one edge and back."""
        root = self.hub_radius / self.blade_length
        fractions = np.linspace(root, 1.0, samples)
        axis = self.blade_direction(i)
        across = np.cross(self.normal, axis)
        centre = self.hub[None, :] + axis[None, :] * (fractions[:, None] * self.blade_length)
        half = (self.blade_chord(fractions) / 2.0)[:, None]
        front = self.normal * (0.1 * self.blade_root_chord)
        edge_a = centre + across * half + front
        edge_b = centre - across * half + front
        return np.vstack([edge_a, edge_b[::-1]])

    # --- distances --------------------------------------------------------------------------------

    def distances(self, points: np.ndarray) -> Dict[str, np.ndarray]:
        """Distance (m, negative inside) from each point (N x 3) to each part: tower, nacelle, hub, blade<i>."""
        p = np.atleast_2d(np.asarray(points, dtype=float))
        base = np.asarray(self.base, dtype=float)
        out = {"tower": _rod_distance(p, base, self.tower_top, self.tower_base_radius, self.tower_top_radius),
               "nacelle": _box_distance(p, self.nacelle_centre, self.normal, self.right, UP,
                                        (self.nacelle_length / 2, self.nacelle_width / 2, self.nacelle_height / 2)),
               "hub": np.linalg.norm(p - self.hub, axis=1) - self.hub_radius}
        for i in range(self.n_blades):
            start = self.hub + self.blade_direction(i) * self.hub_radius
            out[f"blade{i}"] = _rod_distance(p, start, self.blade_tip(i), self.blade_root_chord / 2,
                                             self.blade_tip_chord / 2)
        return out

    def distance(self, points: np.ndarray) -> np.ndarray:
        """Distance (m) from each point (N x 3) to the nearest surface of the turbine."""
        return np.min(np.vstack(list(self.distances(points).values())), axis=0)

    def nearest_part(self, point) -> Tuple[str, float]:
        parts = {name: float(d[0]) for name, d in self.distances(np.asarray(point, dtype=float)[None, :]).items()}
        name = min(parts, key=parts.get)
        return name, parts[name]

    def segment_clearance(self, a, b, step: float = 0.05) -> float:
        """Smallest distance to the turbine along the straight segment a -> b (sampled every `step` m)."""
        a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
        n = max(2, int(math.ceil(np.linalg.norm(b - a) / step)) + 1)
        t = np.linspace(0.0, 1.0, n)[:, None]
        return float(np.min(self.distance(a + (b - a) * t)))

    def as_dict(self) -> dict:
        data = dataclasses.asdict(self)
        data["base"] = list(self.base)
        return data

    def key_points(self) -> List[np.ndarray]:
        """Hub and blade tips: the points that must be in view to see the whole rotor."""
        return [self.hub] + [self.blade_tip(i) for i in range(self.n_blades)]


def _rod_distance(p, a, b, radius_a, radius_b):
    """Distance to a rod from a to b whose radius changes linearly (a round cone, to first order)."""
    axis = b - a
    length2 = float(axis @ axis)
    t = np.clip(((p - a) @ axis) / length2, 0.0, 1.0)
    closest = a + t[:, None] * axis
    return np.linalg.norm(p - closest, axis=1) - (radius_a + (radius_b - radius_a) * t)


def _box_distance(p, centre, ax, ay, az, half):
    """Signed distance to an oriented box with axes ax, ay, az and half extents `half`."""
    local = np.stack([(p - centre) @ ax, (p - centre) @ ay, (p - centre) @ az], axis=1)
    q = np.abs(local) - np.asarray(half)
    outside = np.linalg.norm(np.maximum(q, 0.0), axis=1)
    inside = np.minimum(np.max(q, axis=1), 0.0)
    return outside + inside
