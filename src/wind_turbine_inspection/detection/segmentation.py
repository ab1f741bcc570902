"""Colour segmentation: the pixels that may belong to the turbine, as a uint8 mask (0 / 255).

A turbine is white or light grey, so its pixels have little colour whatever their brightness:

- simulation (HSV): low saturation and a minimum value (`sim.yaml`). Clouds, haze and gravel are
  grey too and pass; the line and shape stages reject them (they have no straight, tapering arms
  meeting at a hub).
- outdoors (CIE L*a*b*): a white turbine against a blue sky differs most in b* (blue-yellow);
  the glow of the sky around the sun is bright but still blue, and sunlit or shaded sides of a blade
  keep a neutral b*. A fixed b* threshold moves with white balance and exposure, so the outdoor
  configuration lets Otsu's method pick it per image (`thresholds: otsu`).

Saturation is computed after a small box filter (`presmooth_px`): sensor noise alone gives a grey
surface a few levels of chroma, more in the shade (S = chroma / value), which is what a grey
turbine and the grey haze of the distant ground would otherwise share; averaged over 3 x 3 pixels
the turbine's saturation falls to a few levels while textured ground and haze keep their tint. It
costs the silhouette about a pixel on each side (mixed with the background), the same on both
sides of a blade, so its axis does not move.

Otsu always returns a threshold, even for an image of plain sky (it then splits the noise), so
the two classes it separates must differ by `otsu_min_separation` grey levels, or there is
nothing to segment. A median filter, a speckle filter (only solid regions and what touches them
survive: textured grey ground does not), morphology (opening, closing) and a minimum component
size follow, each optional.
"""

from __future__ import annotations

from typing import Optional, Tuple

import cv2
import numpy as np

from wind_turbine_inspection.detection.config import SegmentationConfig

_CONVERSIONS = {"hsv": cv2.COLOR_RGB2HSV, "lab": cv2.COLOR_RGB2LAB}


def convert(rgb: np.ndarray, colour_space: str) -> np.ndarray:
    return cv2.cvtColor(rgb, _CONVERSIONS[colour_space])


def otsu_threshold(channel: np.ndarray) -> Tuple[float, float]:
    """(threshold, separation): Otsu's threshold of a uint8 image and the distance of its class means."""
    hist = cv2.calcHist([channel], [0], None, [256], [0, 256]).ravel().astype(np.float64)
    total = hist.sum()
    if total <= 0:
        return 0.0, 0.0
    levels = np.arange(256, dtype=np.float64)
    weight_low = np.cumsum(hist)
    sum_low = np.cumsum(hist * levels)
    weight_high = total - weight_low
    mean_low = np.divide(sum_low, weight_low, out=np.zeros(256), where=weight_low > 0)
    mean_high = np.divide(sum_low[-1] - sum_low, weight_high, out=np.zeros(256), where=weight_high > 0)
    between = weight_low * weight_high * (mean_low - mean_high) ** 2
    between[(weight_low == 0) | (weight_high == 0)] = -1.0
    k = int(np.argmax(between))
    if between[k] <= 0:
        return float(k), 0.0
    # levels <= k are the low class (cv2.THRESH_BINARY keeps values > k)
    return float(k), float(mean_high[k] - mean_low[k])


def thresholds_for(converted: np.ndarray, config: SegmentationConfig) -> Optional[Tuple[np.ndarray, np.ndarray]]:
    """(low, high) channel bounds for this image, or None when the automatic threshold finds no object."""
    low = np.array(config.low, dtype=np.int32)
    high = np.array(config.high, dtype=np.int32)
    if config.thresholds == "otsu":
        channel = np.ascontiguousarray(converted[:, :, config.otsu_channel])
        threshold, separation = otsu_threshold(channel)
        if separation < config.otsu_min_separation:
            return None
        lo_limit, hi_limit = config.otsu_limits
        if config.otsu_side == "low":
            low[config.otsu_channel] = int(np.clip(threshold + 1 + config.otsu_offset, lo_limit, hi_limit))
        else:
            high[config.otsu_channel] = int(np.clip(threshold - config.otsu_offset, lo_limit, hi_limit))
        if low[config.otsu_channel] > high[config.otsu_channel]:
            return None
    return low, high


def segment(rgb: np.ndarray, config: SegmentationConfig) -> np.ndarray:
    """The turbine mask of an RGB uint8 image: H x W uint8, 255 = turbine-coloured."""
    if config.presmooth_px > 1:
        rgb = cv2.blur(rgb, (config.presmooth_px, config.presmooth_px))
    converted = convert(rgb, config.colour_space)
    bounds = thresholds_for(converted, config)
    if bounds is None:
        return np.zeros(rgb.shape[:2], np.uint8)
    low, high = bounds
    mask = cv2.inRange(converted, tuple(int(x) for x in low), tuple(int(x) for x in high))
    return clean(mask, config)


def clean(mask: np.ndarray, config: SegmentationConfig) -> np.ndarray:
    """Median filter, speckle removal, morphology and the minimum component size."""
    if config.median_px > 1:
        mask = cv2.medianBlur(mask, config.median_px)
    if config.solid_px > 1:
        mask = remove_speckle(mask, config.solid_px, config.solid_fraction)
    if config.open_px > 1:
        mask = cv2.morphologyEx(mask, cv2.MORPH_OPEN, _disk(config.open_px))
    if config.close_px > 1:
        mask = cv2.morphologyEx(mask, cv2.MORPH_CLOSE, _disk(config.close_px))
    if config.min_component_px > 1:
        count, labels, stats, _ = cv2.connectedComponentsWithStats(mask, connectivity=8)
        if count > 1:
            small = stats[:, cv2.CC_STAT_AREA] < config.min_component_px
            small[0] = True  # the background
            if small[1:].any():
                keep = np.where(small, 0, 255).astype(np.uint8)
                mask = keep[labels]
    return mask


def remove_speckle(mask: np.ndarray, size: int, fraction: float) -> np.ndarray:
    """Keep the mask only within `size` // 2 of windows (size x size) that are at least `fraction` full.

    Grey gravel passes a colour test as often as not, pixel by pixel, but never fills a window; the
    turbine does. Growing the solid cores back by half a window restores the silhouette (and thin
    blade tips next to a solid part) without the speckle around it.
    """
    density = cv2.blur(mask, (size, size))
    solid = np.where(density >= int(round(255 * fraction)), 255, 0).astype(np.uint8)
    return cv2.bitwise_and(mask, cv2.dilate(solid, np.ones((size, size), np.uint8)))


def _disk(diameter: int) -> np.ndarray:
    return cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (int(diameter), int(diameter)))
