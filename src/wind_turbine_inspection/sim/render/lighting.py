"""The light of a scenario: a directional sun plus sky and ground light, and the camera's exposure.

The model is deliberately simple (Lambert surfaces, no shadows) but keeps the proportions of an
outdoor scene: a sunlit horizontal surface is about 1 (nominal exposure maps it to its colour),
a surface facing away from the sun still gets the sky's light and the light bounced off the
ground, and clouds move light from the sun to the sky. The sun does not move during a scenario,
so every surface's light is computed once, when the renderer is built.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from wind_turbine_inspection.sim.scenario import EnvironmentConfig, LightingConfig

_SUN = 0.75  # direct light on a surface facing a clear, high sun (brightness 1)
_SKY = 0.55  # light from the whole sky dome on an upward surface, clear sky
_SKY_FROM_CLOUDS = 0.25  # extra sky light under full overcast (clouds scatter the sun's light)
_BOUNCE = 0.3  # light bounced off the ground on a downward surface


@dataclasses.dataclass(frozen=True)
class Lighting:
    sun_direction: np.ndarray  # world unit vector towards the sun
    sun: float  # direct light on a surface facing the sun
    sky: float  # light on an upward surface from the sky
    bounce: float  # light on a downward surface from the ground

    @classmethod
    def from_config(cls, lighting: LightingConfig, environment: EnvironmentConfig) -> Lighting:
        azimuth = math.radians(lighting.sun_azimuth_deg)
        elevation = math.radians(lighting.sun_elevation_deg)
        direction = np.array([math.cos(elevation) * math.cos(azimuth), math.cos(elevation) * math.sin(azimuth),
                              math.sin(elevation)])
        clouds = environment.clouds
        # below the horizon the sun gives no direct light; around sunset the sky dims too
        above = float(np.clip(lighting.sun_elevation_deg / 5.0, 0.0, 1.0))
        twilight = 0.45 + 0.55 * float(np.clip((lighting.sun_elevation_deg + 10.0) / 20.0, 0.0, 1.0))
        sun = _SUN * lighting.brightness * (1.0 - 0.7 * clouds) * above
        sky = (_SKY + _SKY_FROM_CLOUDS * clouds) * twilight
        bounce = _BOUNCE * (sky + sun * max(direction[2], 0.0))
        return cls(sun_direction=direction, sun=sun, sky=sky, bounce=bounce)

    def light(self, normals: np.ndarray) -> np.ndarray:
        """Light factor (1 = nominal) on Lambert surfaces with the given world normals (N x 3)."""
        n = np.atleast_2d(np.asarray(normals, dtype=float))
        up = n[:, 2]
        diffuse = self.sky * (1.0 + up) * 0.5 + self.bounce * (1.0 - up) * 0.5
        return diffuse + self.sun * np.maximum(n @ self.sun_direction, 0.0)

    @property
    def ground_light(self) -> float:
        return float(self.light(np.array([[0.0, 0.0, 1.0]]))[0])

    @property
    def sun_horizontal(self) -> np.ndarray:
        """Unit vector of the sun's azimuth in the ground plane (x, y): where shading is brighter."""
        horizontal = self.sun_direction[:2]
        norm = float(np.linalg.norm(horizontal))
        return horizontal / norm if norm > 1e-6 else np.array([1.0, 0.0])


def exposure_gain(lighting: LightingConfig, seed: int, time_s: float) -> float:
    """The camera's gain at time_s: the configured exposure with a slow, deterministic drift.

    The drift imitates an auto-exposure hunting as the view changes: two incommensurate slow
    sines (periods of 23 s and 9.7 s) whose phases come from the seed, scaled so the gain stays
    within exposure * (1 +- exposure_changes).
    """
    if lighting.exposure_changes <= 0.0:
        return float(lighting.exposure)
    rng = np.random.default_rng([int(seed), 0xE7])
    phase_a, phase_b = rng.uniform(0.0, 2.0 * math.pi, 2)
    drift = 0.65 * math.sin(2.0 * math.pi * time_s / 23.0 + phase_a) + 0.35 * math.sin(
        2.0 * math.pi * time_s / 9.7 + phase_b)
    return float(lighting.exposure * (1.0 + lighting.exposure_changes * drift))
