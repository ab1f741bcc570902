"""The image's sensor noise, estimated from the image itself, and the colour and texture tests made
tolerant of it.

The simulator's thresholds (sim.yaml) are set for the noise its scenarios have, 1-4 grey levels per
channel. Heavier noise (a dim scene, a camera's gain turned up; the fault bench's `image_noise`)
spreads a grey turbine's saturation upwards, most in its shaded parts (S ~ noise / V), and makes every
surface "textured": at 6 extra grey levels 41 % of the views were missed, at 10 all of them. Both
tests are loosened by what the noise adds above the level they were set for:

- the texture test's bound (a mean absolute grey step) by the noise's own mean step: the grey level of
  OpenCV's RGB2GRAY has 0.668 of the channels' sigma, and a difference of two noisy pixels has a mean
  absolute value of 2 / sqrt(pi) of that;
- the saturation bound by `noise_saturation_gain` levels per grey level of noise.

Beyond `noise_max` the segmentation gives up (an empty mask: no turbine): loosened that far, the tests
let clouds and haze through, and a false turbine is worse than none (at 20 extra grey levels a fifth
of the Bebop 2's views looking away from the turbine found one).

The estimate (Immerkaer 1996, "Fast noise variance estimation"): the grey image filtered by the
difference of two Laplacians, which cancels any locally planar intensity, mean absolute response x
sqrt(pi / 2) / 6. Edges and texture raise it, so it is taken over blocks of 16 x 16 pixels and the
lowest decile of those kept: the sky, the turbine's flat faces. Every second pixel of every second
row is enough (the noise is per pixel; the blocks keep 64 samples each). OpenCV has no noise
estimator; in C++ (src/detection/noise_estimate.cpp) for its time: about 0.1 ms a 640 x 360 frame
(as cv2 calls, 0.4 ms).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from wind_turbine_inspection import _segmentation_filters as _filters
from wind_turbine_inspection.detection.config import SegmentationConfig

_STEP_PX = 2  # every second pixel and row
_BLOCK_SAMPLES = 8  # 8 x 8 samples: 16 x 16 pixels
_FLAT_QUANTILE = 0.1  # the flattest tenth of the blocks
_GREY_PER_CHANNEL = 0.668  # sqrt(0.299^2 + 0.587^2 + 0.114^2): RGB2GRAY's share of per-channel noise
_MEAN_ABS_STEP = 2.0 / math.sqrt(math.pi)  # E|a - b| / sigma for two independent normal pixels


def noise_sigma(rgb: np.ndarray) -> float:
    """The per-channel noise standard deviation of an RGB uint8 image, in grey levels (0 when it is
    too small to say)."""
    # the C++ estimate is the grey level's; independent channel noise is 1 / 0.668 of it
    return float(_filters.noise_sigma(rgb, _STEP_PX, _BLOCK_SAMPLES, _FLAT_QUANTILE)) / _GREY_PER_CHANNEL


def adapted_to_noise(config: SegmentationConfig, sigma: float) -> SegmentationConfig:
    """The segmentation's bounds loosened for noise `sigma` above `config.noise_reference`."""
    extra = sigma - config.noise_reference
    if config.noise_reference <= 0 or not extra > 0:
        return config
    high = list(config.high)
    high[1] = min(255, int(round(high[1] + config.noise_saturation_gain * extra)))
    texture = config.max_texture + _MEAN_ABS_STEP * _GREY_PER_CHANNEL * extra if config.max_texture > 0 else 0.0
    return dataclasses.replace(config, high=tuple(high), max_texture=texture)
