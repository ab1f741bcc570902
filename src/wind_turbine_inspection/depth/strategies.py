"""The synthetic depth modes, one strategy each, all with `depth_for(rgb, camera, context)`.

- `constant`: every pixel D on every frame (the paper's reading). Exact only for a wall at D facing
  the camera; on the first frame most features are grass 2-20 m away and the horizon 400 m away.
- `init_only`: D everywhere until the SLAM has a map, then no depth (later points are triangulated
  and keep the scale the first frame gave).
- `scene` (ours): until the SLAM has a map, the ground plane from the camera's height and attitude
  below the horizon but not on white structure standing on it (`white_structure`: the tower, the
  lower blades), optionally D on the turbine (`turbine_mask`), NaN for the sky and the far scenery;
  after it, NaN (so the scale is the first frame's, as in init_only but right), or with
  `ground_after_init` and a live altitude the ground plane alone on every frame (the turbine is
  at D only where the drone took off).

Every strategy returns H x W float32 metres of optical depth, NaN = no depth, for an H x W x 3 uint8
RGB image; the caller copies the image's header.
"""

from __future__ import annotations

from typing import Dict, Type

import numpy as np

from wind_turbine_inspection.depth.config import SyntheticDepthConfig
from wind_turbine_inspection.depth.context import DepthContext
from wind_turbine_inspection.depth.ground import GroundPlane
from wind_turbine_inspection.depth.turbine_mask import turbine_mask, white_structure
from wind_turbine_inspection.geometry import PinholeCamera


def _check(rgb: np.ndarray, camera: PinholeCamera) -> None:
    if not isinstance(rgb, np.ndarray) or rgb.ndim != 3 or rgb.shape[2] != 3 or rgb.dtype != np.uint8:
        raise ValueError(f"expected an H x W x 3 uint8 RGB image, got {getattr(rgb, 'dtype', type(rgb))} "
                         f"{getattr(rgb, 'shape', '')}")
    if rgb.shape[:2] != (camera.height, camera.width):
        raise ValueError(f"image is {rgb.shape[1]} x {rgb.shape[0]}, the camera {camera.width} x {camera.height}")


class DepthStrategy:
    name = ""

    def __init__(self, config: SyntheticDepthConfig):
        self.config = config

    def depth_for(self, rgb: np.ndarray, camera: PinholeCamera, context: DepthContext) -> np.ndarray:
        raise NotImplementedError

    @property
    def needs_depth_after_init(self) -> bool:
        """Whether the SLAM should use depth once its map exists (the node sets the core's option)."""
        return True

    @staticmethod
    def _filled(camera: PinholeCamera, value: float) -> np.ndarray:
        return np.full((camera.height, camera.width), value, np.float32)


class ConstantDepth(DepthStrategy):
    name = "constant"

    def depth_for(self, rgb, camera, context):
        _check(rgb, camera)
        return self._filled(camera, self.config.distance)


class InitOnlyDepth(DepthStrategy):
    name = "init_only"

    def depth_for(self, rgb, camera, context):
        _check(rgb, camera)
        return self._filled(camera, np.nan if context.initialised else self.config.distance)

    @property
    def needs_depth_after_init(self):
        return False


class SceneDepth(DepthStrategy):
    name = "scene"

    def __init__(self, config: SyntheticDepthConfig):
        super().__init__(config)
        self.ground = GroundPlane(config.ground_max_depth, config.ground_min_depression_deg)

    @property
    def needs_depth_after_init(self):
        return self.config.ground_after_init

    def depth_for(self, rgb, camera, context):
        _check(rgb, camera)
        after_init = context.initialised
        if after_init and not (self.config.ground_after_init and context.height_is_live):
            return self._filled(camera, np.nan)
        rotation = context.rotation()
        if context.camera_height is not None:
            depth = self.ground.depth(camera, rotation, context.camera_height)
        else:
            depth = self._filled(camera, np.nan)
        structure = None
        if self.config.ground_skips_structure:
            structure = white_structure(rgb, self.config.turbine)
            depth[structure] = np.nan
        if (self.config.turbine_depth and not after_init) or (after_init and structure is None):
            mask = turbine_mask(rgb, self.ground.below_horizon(camera, rotation), self.config.turbine)
            # the turbine is at D where the drone took off; later frames see it nearer: no depth there
            depth[mask] = np.nan if after_init else np.float32(self.config.distance)
        return depth


_STRATEGIES: Dict[str, Type[DepthStrategy]] = {s.name: s for s in (ConstantDepth, InitOnlyDepth, SceneDepth)}
MODES = tuple(_STRATEGIES)


def make_strategy(mode: str, config: SyntheticDepthConfig) -> DepthStrategy:
    try:
        return _STRATEGIES[mode](config)
    except KeyError:
        raise ValueError(f"unknown synthetic depth mode {mode!r} (modes: {', '.join(MODES)})") from None
