"""The synthetic depth's parameters: the `synthetic_depth` section of config/slam_node.yaml."""

from __future__ import annotations

import dataclasses
import os
from typing import Any, Literal, Mapping, Optional, Union

from wind_turbine_inspection.paths import config_path
from wind_turbine_inspection.schema import ConfigError, from_mapping, read_yaml_mapping, require


@dataclasses.dataclass(frozen=True)
class TurbineMaskConfig:
    """White-on-sky segmentation of the turbine: bright, colourless pixels whose connected region
    stands on the ground (reaches below the horizon as a narrow tower); clouds never reach below the
    horizon, a grey ground is too wide to be a tower."""

    scale: float = 0.5  # segmentation at this fraction of the image size (speed)
    max_saturation: int = 20  # HSV S (0..255) of a white or light grey surface, shaded sides included
    min_value: int = 90  # HSV V (0..255)
    close_px: int = 1  # morphological closing across thin gaps (hub to blade, blade to tower), at `scale`
    min_area_fraction: float = 0.002  # of the image, the whole connected region
    min_rows_below_horizon: int = 4  # the region's part below the horizon is at least this tall (px at `scale`)
    max_width_below_horizon: float = 0.2  # ... and at most this fraction of the image width
    max_share_below_horizon: float = 0.15  # ... and at most this fraction of the image's area
    column_margin: float = 0.0  # the mask is the tower's column, this many tower widths either side
    horizon_rows: int = 2  # the tower part reaches this close to the horizon (px at `scale`)
    # white structure (`white_structure`, where the ground plane gives no depth): the same colour, smooth
    max_texture: float = 3.0  # mean absolute grey step between neighbours (3 x 3, the smoother direction)
    structure_margin_px: int = 2  # grown by this (px at `scale`): corners on its outline get no ground depth

    def validate(self) -> None:
        require(0.1 <= self.scale <= 1.0, "scale", "must be within 0.1..1")
        require(0 <= self.max_saturation <= 255, "max_saturation", "must be within 0..255")
        require(0 <= self.min_value <= 255, "min_value", "must be within 0..255")
        require(0 <= self.close_px <= 31, "close_px", "must be within 0..31")
        require(0.0 <= self.min_area_fraction < 1.0, "min_area_fraction", "must be within [0, 1)")
        require(self.min_rows_below_horizon >= 0, "min_rows_below_horizon", "must be >= 0")
        require(0.0 < self.max_width_below_horizon <= 1.0, "max_width_below_horizon", "must be within (0, 1]")
        require(0.0 < self.max_share_below_horizon <= 1.0, "max_share_below_horizon", "must be within (0, 1]")
        require(0.0 <= self.column_margin <= 20.0, "column_margin", "must be within 0..20")
        require(1 <= self.horizon_rows <= 50, "horizon_rows", "must be within 1..50")
        require(0.0 <= self.max_texture <= 255.0, "max_texture", "must be within 0..255")
        require(0 <= self.structure_margin_px <= 31, "structure_margin_px", "must be within 0..31")


@dataclasses.dataclass(frozen=True)
class SyntheticDepthConfig:
    mode: Literal["constant", "init_only", "scene"] = "scene"
    distance: float = 10.0  # m, D: the takeoff-to-hub distance (the paper's synthetic depth)
    # m, the camera's height above the ground when the SLAM initialises (the drone hovering after its
    # takeoff); 0 = the takeoff height below plus the camera mount's height on the body
    camera_height: float = 0.0
    takeoff_height: float = 1.0  # m, base_link above the ground after a takeoff (Bebop, AR.Drone, simulator)
    ground_max_depth: float = 30.0  # m: farther ground gets no depth (attitude errors grow with distance)
    ground_min_depression_deg: float = 1.0  # rays closer to the horizon than this get no ground depth
    # after initialisation: the ground plane alone on every frame, but only while a live altitude
    # (an altimeter's, see the node's altitude_source) is known; without one, or false: no depth after
    # initialisation (the scale is then the first frame's, carried on by triangulation)
    ground_after_init: bool = True
    # D on the turbine mask before initialisation: off, since it adds nothing measurable to the ground
    # plane on paper_sim and the white-on-sky mask catches clouds or gravel on some random scenarios
    turbine_depth: bool = False
    # no ground depth on white, smooth structure below the horizon (the tower, the lower blades): near
    # the rotor they are a few metres away where the plane behind them is 15-30 m
    ground_skips_structure: bool = True
    turbine: TurbineMaskConfig = dataclasses.field(default_factory=TurbineMaskConfig)

    def validate(self) -> None:
        require(0.1 <= self.distance <= 1000.0, "distance", "must be within 0.1..1000 m")
        require(0.0 <= self.camera_height <= 500.0, "camera_height", "must be within 0..500 m (0 = takeoff height)")
        require(0.0 < self.takeoff_height <= 100.0, "takeoff_height", "must be within (0, 100] m")
        require(self.ground_max_depth > 0.0, "ground_max_depth", "must be > 0")
        require(0.0 <= self.ground_min_depression_deg < 90.0, "ground_min_depression_deg", "must be within [0, 90)")


def synthetic_depth_config_from_mapping(data: Optional[Mapping[str, Any]], path: str = "synthetic_depth"
                                        ) -> SyntheticDepthConfig:
    return from_mapping(SyntheticDepthConfig, data or {}, path)


def load_synthetic_depth_config(path: Optional[Union[str, os.PathLike]] = None, **overrides: Any
                                ) -> SyntheticDepthConfig:
    """The `synthetic_depth` section of config/slam_node.yaml (or of the given file), with overrides."""
    name = os.fspath(path) if path is not None else str(config_path("slam_node.yaml"))
    data = read_yaml_mapping(name)
    section = data.get("synthetic_depth", {})
    if not isinstance(section, Mapping):
        raise ConfigError(f"{name}: synthetic_depth", "expected a mapping")
    merged = dict(section)
    merged.update({k: v for k, v in overrides.items() if v is not None})
    try:
        return synthetic_depth_config_from_mapping(merged)
    except ConfigError as err:
        raise ConfigError(name, str(err)) from None
