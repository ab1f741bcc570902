"""Synthetic depth for the RGB-D SLAM (issue 5), ROS-free.

A monocular camera has no depth; a synthetic depth image gives the SLAM its metric scale. Each mode
is a strategy with one interface:

    from wind_turbine_inspection.depth import DepthContext, make_strategy, load_synthetic_depth_config
    strategy = make_strategy("scene", load_synthetic_depth_config())
    depth = strategy.depth_for(rgb, camera, DepthContext(initialised=False, camera_height=1.01))
    # H x W float32 metres (optical z), NaN = no depth

Modes (`MODES`): `constant` (every pixel D on every frame: the paper's reading), `init_only` (D until
the SLAM has a map, then no depth), `scene` (ours: until the SLAM has a map, the ground plane from
the camera's height and attitude below the horizon, but not on the white structure standing on it,
optionally D on the turbine, nothing for the sky and far scenery; after it, no depth, or the ground
plane alone where a live altitude is known). Modules:
`altimeter` (the drone's height at an image's stamp, and whether it has settled), `config` (the
`synthetic_depth` section of config/slam_node.yaml), `context` (what a strategy may know besides the
image), `ground` (the ground plane's depth per pixel), `turbine_mask` (white structure standing on
the ground), `strategies`.
"""

from wind_turbine_inspection.depth.altimeter import Altimeter
from wind_turbine_inspection.depth.config import (
    SyntheticDepthConfig,
    TurbineMaskConfig,
    load_synthetic_depth_config,
    synthetic_depth_config_from_mapping,
)
from wind_turbine_inspection.depth.context import DepthContext, level_from_camera
from wind_turbine_inspection.depth.ground import GroundPlane
from wind_turbine_inspection.depth.strategies import (
    MODES,
    ConstantDepth,
    DepthStrategy,
    InitOnlyDepth,
    SceneDepth,
    make_strategy,
)
from wind_turbine_inspection.depth.turbine_mask import turbine_mask, white_structure

__all__ = ["MODES", "Altimeter", "ConstantDepth", "DepthContext", "DepthStrategy", "GroundPlane", "InitOnlyDepth",
           "SceneDepth", "SyntheticDepthConfig", "TurbineMaskConfig", "level_from_camera",
           "load_synthetic_depth_config", "make_strategy", "synthetic_depth_config_from_mapping", "turbine_mask",
           "white_structure"]
