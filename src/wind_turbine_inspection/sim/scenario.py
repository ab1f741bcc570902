"""Scenario files (config/scenarios/*.yaml): the turbine, the surroundings, the light, where the drone
starts, its camera, wind and odometry noise, and the seed. Every key is documented in
docs/simulator.md; unknown or invalid keys are rejected with their dotted name.

`random_scenario(seed)` draws a plausible scenario (the `random` generator of issue 3).
"""

from __future__ import annotations

import dataclasses
import math
import os
from typing import Literal, Optional, Tuple, Union

import numpy as np

from wind_turbine_inspection.paths import resolve_config_file
from wind_turbine_inspection.schema import ConfigError, from_mapping, load_yaml, require

Colour = Tuple[int, int, int]


def _check_colour(path: str, colour: Colour) -> None:
    require(all(0 <= c <= 255 for c in colour), path, f"colour channels must be in 0..255, got {list(colour)}")


@dataclasses.dataclass(frozen=True)
class DefectConfig:
    """A surface defect on a blade, with known ground truth."""

    kind: Literal["erosion", "crack", "lightning"]
    blade: int  # 0-based, in the turbine's blade order
    position: float  # along the blade, fraction of the blade length from the hub centre
    size: float  # m, the defect's largest extent
    offset: float = 0.0  # across the chord, fraction of the chord from the blade axis (-0.5..0.5)
    face: Literal["front", "back"] = "front"  # front = the face towards the rotor's normal (the drone)

    def validate(self) -> None:
        require(self.blade >= 0, "blade", "must be >= 0")
        require(0.1 <= self.position <= 1.0, "position", "must be within 0.1..1 of the blade length")
        require(-0.5 <= self.offset <= 0.5, "offset", "must be within -0.5..0.5 of the chord")
        require(0.0 < self.size <= 2.0, "size", "must be in (0, 2] m")


@dataclasses.dataclass(frozen=True)
class TurbineConfig:
    hub_height: float = 6.0  # m above the ground
    blade_length: float = 3.5  # m, hub centre to tip
    blade_root_chord: float = 0.5
    blade_tip_chord: float = 0.15
    hub_radius: float = 0.35
    nacelle_length: float = 1.6
    nacelle_width: float = 0.8
    nacelle_height: float = 0.8
    tower_base_radius: float = 0.35
    tower_top_radius: float = 0.2
    n_blades: int = 3
    phase_deg: float = 90.0  # blade 0, CCW from the right as seen from the front: 90 = inverted Y
    rotor_yaw_deg: float = 0.0  # rotor yaw away from facing the takeoff spot squarely (CCW, from above)
    colour: Colour = (235, 235, 235)
    defects: Tuple[DefectConfig, ...] = ()

    def validate(self) -> None:
        _check_colour("colour", self.colour)
        require(-80.0 <= self.rotor_yaw_deg <= 80.0, "rotor_yaw_deg",
                "must be within +-80 deg (the drone inspects the front)")
        require(self.blade_length < self.hub_height - 0.3, "blade_length", "blades would touch the ground")
        for i, defect in enumerate(self.defects):
            require(defect.blade < self.n_blades, f"defects[{i}].blade", f"the turbine has {self.n_blades} blades")


@dataclasses.dataclass(frozen=True)
class EnvironmentConfig:
    ground: Literal["grass", "dry_grass", "dirt", "gravel"] = "grass"
    ground_texture_m: float = 0.04  # m per ground-texture pixel (the texture tiles every 2048 px)
    horizon: Literal["hills", "trees", "buildings", "mixed"] = "mixed"
    horizon_distance: float = 400.0  # m, radius of the ring of distant scenery around the turbine
    trees: int = 0  # nearby trees scattered around the site (billboards, 15-60 m from the turbine)
    sky_zenith: Colour = (70, 120, 200)
    sky_horizon: Colour = (185, 205, 225)
    clouds: float = 0.3  # cloud cover, 0 (clear) to 1 (overcast)
    fog_distance: float = 250.0  # m at which the scenery has faded half-way into the horizon haze

    def validate(self) -> None:
        _check_colour("sky_zenith", self.sky_zenith)
        _check_colour("sky_horizon", self.sky_horizon)
        require(0.005 <= self.ground_texture_m <= 0.5, "ground_texture_m", "must be within 0.005..0.5 m per pixel")
        require(50.0 <= self.horizon_distance <= 5000.0, "horizon_distance", "must be within 50..5000 m")
        require(0 <= self.trees <= 200, "trees", "must be within 0..200")
        require(0.0 <= self.clouds <= 1.0, "clouds", "must be within 0..1")
        require(self.fog_distance > 0, "fog_distance", "must be > 0")


@dataclasses.dataclass(frozen=True)
class LightingConfig:
    sun_azimuth_deg: float = 30.0  # CCW from world +x (from the turbine towards the takeoff spot): front-lit
    sun_elevation_deg: float = 40.0
    brightness: float = 1.0  # scales the sun (direct light); the sky light stays
    exposure: float = 1.0  # the camera's gain: 1 = nominal
    exposure_changes: float = 0.0  # amplitude of slow auto-exposure drift, fraction of the exposure
    noise_std: float = 2.0  # sensor noise, grey levels (of 255), per pixel
    motion_blur: bool = False  # blur along the image motion of the last frame interval

    def validate(self) -> None:
        require(-10.0 <= self.sun_elevation_deg <= 90.0, "sun_elevation_deg", "must be within -10..90")
        require(0.0 <= self.brightness <= 3.0, "brightness", "must be within 0..3")
        require(0.05 <= self.exposure <= 5.0, "exposure", "must be within 0.05..5")
        require(0.0 <= self.exposure_changes <= 0.9, "exposure_changes", "must be within 0..0.9")
        require(0.0 <= self.noise_std <= 50.0, "noise_std", "must be within 0..50")


@dataclasses.dataclass(frozen=True)
class StartConfig:
    """Where the drone takes off: on the ground, facing the turbine."""

    distance_to_hub: float = 10.0  # m, horizontal, from the takeoff spot to the hub: the D of the method
    lateral_offset: float = 0.0  # m, to the drone's right as it faces the turbine
    heading_error_deg: float = 0.0  # the drone's heading away from facing the hub (CCW positive)

    def validate(self) -> None:
        require(2.0 <= self.distance_to_hub <= 200.0, "distance_to_hub", "must be within 2..200 m")
        require(abs(self.lateral_offset) <= 50.0, "lateral_offset", "must be within +-50 m")
        require(abs(self.heading_error_deg) <= 60.0, "heading_error_deg", "must be within +-60 deg")


@dataclasses.dataclass(frozen=True)
class CameraConfig:
    """Overrides of the impersonated drone's camera (config/drones/<interface>.yaml); unset keys keep it."""

    width: Optional[int] = None
    height: Optional[int] = None
    fx: Optional[float] = None
    fy: Optional[float] = None
    cx: Optional[float] = None
    cy: Optional[float] = None
    distortion: Optional[Tuple[float, ...]] = None
    rate_hz: Optional[float] = None

    def validate(self) -> None:
        for name in ("width", "height", "fx", "fy", "rate_hz"):
            value = getattr(self, name)
            require(value is None or value > 0, name, f"must be > 0, got {value}")
        require(self.distortion is None or len(self.distortion) in (4, 5, 8), "distortion",
                "plumb_bob takes 4, 5 or 8 coefficients")


@dataclasses.dataclass(frozen=True)
class WindConfig:
    speed: float = 0.0  # m/s, mean
    direction_deg: float = 0.0  # where the wind blows towards, CCW from world +x
    gust_std: float = 0.0  # m/s, standard deviation of the gusts
    gust_time_constant: float = 2.0  # s, how long a gust lasts

    def validate(self) -> None:
        require(0.0 <= self.speed <= 20.0, "speed", "must be within 0..20 m/s")
        require(0.0 <= self.gust_std <= 10.0, "gust_std", "must be within 0..10 m/s")
        require(self.gust_time_constant > 0.0, "gust_time_constant", "must be > 0")


@dataclasses.dataclass(frozen=True)
class OdometryConfig:
    """The driver's odometry (where the interface has one): velocity integration with drift."""

    velocity_noise: float = 0.05  # m/s, standard deviation of the per-message velocity error
    velocity_bias: float = 0.02  # m/s, standard deviation of a slowly wandering velocity bias
    yaw_drift_deg_per_min: float = 1.0


@dataclasses.dataclass(frozen=True)
class Scenario:
    name: str
    description: str = ""
    seed: int = 0
    turbine: TurbineConfig = TurbineConfig()
    environment: EnvironmentConfig = EnvironmentConfig()
    lighting: LightingConfig = LightingConfig()
    start: StartConfig = StartConfig()
    camera: CameraConfig = CameraConfig()
    wind: WindConfig = WindConfig()
    odometry: OdometryConfig = OdometryConfig()

    def validate(self) -> None:
        require(bool(self.name) and "/" not in self.name, "name", "must be a plain name")
        require(self.seed >= 0, "seed", "must be >= 0")


def scenario_from_mapping(data, path: str = "") -> Scenario:
    return from_mapping(Scenario, data, path)


def load_scenario(name_or_path: Union[str, os.PathLike]) -> Scenario:
    """`paper_sim` (config/scenarios/paper_sim.yaml), a path to a scenario file, or `random:<seed>`."""
    text = os.fspath(name_or_path)
    if text.startswith("random"):
        seed_text = text.partition(":")[2] or "0"
        if not seed_text.isdigit():
            raise ConfigError("scenario", f"random:<seed> needs a non-negative integer seed, got {seed_text!r}")
        return random_scenario(int(seed_text))
    path = resolve_config_file(text, "scenarios")
    if not path.is_file() and path.stem == text:
        raise ConfigError("scenario", f"no scenario {text!r} in config/scenarios/ (or give a file path)")
    return load_yaml(Scenario, path)


def random_scenario(seed: int) -> Scenario:
    """A plausible scenario drawn from `seed`: the same seed always gives the same scenario."""
    if seed < 0:
        raise ConfigError("seed", "must be >= 0")
    rng = np.random.default_rng(seed)

    def uniform(lo, hi):
        return float(rng.uniform(lo, hi))

    blade = uniform(2.5, 5.0)
    hub_height = blade + uniform(2.5, 5.0)
    scale = blade / 3.5
    turbine = TurbineConfig(
        hub_height=round(hub_height, 2), blade_length=round(blade, 2),
        blade_root_chord=round(0.5 * scale, 3), blade_tip_chord=round(0.15 * scale, 3),
        hub_radius=round(0.35 * scale, 3), nacelle_length=round(1.6 * scale, 3),
        nacelle_width=round(0.8 * scale, 3), nacelle_height=round(0.8 * scale, 3),
        tower_base_radius=round(0.35 * scale, 3), tower_top_radius=round(0.2 * scale, 3),
        phase_deg=round(uniform(0.0, 120.0), 1), rotor_yaw_deg=round(uniform(-15.0, 15.0), 1),
        colour=tuple(int(c) for c in rng.integers(215, 250, 1).repeat(3)),
        defects=tuple(DefectConfig(kind=str(rng.choice(["erosion", "crack", "lightning"])), blade=int(b),
                                   position=round(uniform(0.3, 0.95), 2), size=round(uniform(0.06, 0.2) * scale, 3),
                                   offset=round(uniform(-0.3, 0.3), 2))
                      for b in rng.choice(3, size=int(rng.integers(0, 4)), replace=True)))
    # far enough that the whole rotor fits the Bebop's 49 deg vertical view from the hub height
    fit = 1.15 * blade / math.tan(math.radians(22.0))
    environment = EnvironmentConfig(
        ground=str(rng.choice(["grass", "dry_grass", "dirt", "gravel"])),
        horizon=str(rng.choice(["hills", "trees", "buildings", "mixed"])),
        trees=int(rng.integers(0, 25)), clouds=round(uniform(0.0, 0.8), 2),
        sky_zenith=(int(rng.integers(50, 100)), int(rng.integers(100, 140)), int(rng.integers(180, 230))))
    lighting = LightingConfig(
        sun_azimuth_deg=round(uniform(0.0, 360.0), 1), sun_elevation_deg=round(uniform(15.0, 70.0), 1),
        brightness=round(uniform(0.7, 1.3), 2), exposure=round(uniform(0.85, 1.15), 2),
        noise_std=round(uniform(1.0, 4.0), 2))
    start = StartConfig(distance_to_hub=round(max(fit, uniform(8.0, 14.0)), 2),
                        lateral_offset=round(uniform(-1.5, 1.5), 2), heading_error_deg=round(uniform(-8.0, 8.0), 1))
    wind = WindConfig(speed=round(uniform(0.0, 3.0), 2), direction_deg=round(uniform(0.0, 360.0), 1),
                      gust_std=round(uniform(0.0, 0.8), 2))
    return Scenario(name=f"random_{seed}", description=f"drawn by random_scenario({seed})", seed=seed,
                    turbine=turbine, environment=environment, lighting=lighting, start=start, wind=wind)


def scenario_as_dict(scenario: Scenario) -> dict:
    """Plain data (YAML/JSON-ready) of a scenario."""
    return _plain(dataclasses.asdict(scenario))


def _plain(value):
    if isinstance(value, dict):
        return {k: _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    if isinstance(value, float) and not math.isfinite(value):
        raise ValueError("non-finite value in a scenario")
    return value
