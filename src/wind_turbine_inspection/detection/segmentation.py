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

The per-pixel filters of the simulator's path (the box filter with the HSV thresholds and the blue
test, the texture test, the speckle filter) are C++ (src/detection/segmentation_filters.cpp): as
chains of cv2 calls they were nearly half of a detection's time, mostly memory traffic. They give
the cv2 chains' masks bit for bit (test_segmentation_filters.py holds those chains as references).
So does the outdoor path's box filter and L*a*b* channel (`lab_channel`: OpenCV's fixed-point conversion
of every 8-bit colour, tabled once per process), with the glow test and the removal of small pieces.
"""

from __future__ import annotations

from typing import Optional, Tuple

import cv2
import numpy as np

from wind_turbine_inspection import _segmentation_filters as _filters
from wind_turbine_inspection.detection.config import SegmentationConfig
from wind_turbine_inspection.detection.noise import adapted_to_noise, noise_sigma

_CONVERSIONS = {"hsv": cv2.COLOR_RGB2HSV, "lab": cv2.COLOR_RGB2LAB}


def convert(rgb: np.ndarray, colour_space: str) -> np.ndarray:
    return cv2.cvtColor(rgb, _CONVERSIONS[colour_space])


def otsu_threshold(channel: np.ndarray) -> Tuple[float, float]:
    """(threshold, separation): Otsu's threshold of a uint8 image and the distance of its class means."""
    return otsu_of_histogram(cv2.calcHist([channel], [0], None, [256], [0, 256]).ravel())


def otsu_of_histogram(hist: np.ndarray) -> Tuple[float, float]:
    """Otsu's (threshold, separation) from a 256-level histogram: levels <= threshold are the low class
    (cv2.THRESH_BINARY keeps values > it), separation the distance of the class means (0: no split).
    C++ (segmentation_statistics.cpp; its numpy, a tenth of a millisecond a frame, is kept in
    test/unit/segmentation_statistics_reference.py)."""
    return _filters.otsu_of_histogram(hist)


def thresholds_for(converted: np.ndarray, config: SegmentationConfig,
                   ignore: Optional[np.ndarray] = None) -> Optional[Tuple[np.ndarray, np.ndarray]]:
    """(low, high) channel bounds for this image, or None when the automatic threshold finds no object.
    `ignore` (a mask): pixels left out of Otsu's histograms."""
    if config.thresholds != "otsu":
        return np.array(config.low, dtype=np.int32), np.array(config.high, dtype=np.int32)

    def histogram(channel):
        if ignore is None:
            # straight from the converted image (C++; extracting the channel first and cv2.calcHist
            # cost 0.8 ms a photo)
            return _filters.channel_histogram(converted, channel)
        return cv2.calcHist([converted], [channel], cv2.bitwise_not(ignore), [256], [0, 256]).ravel()

    lightness = histogram(0) if config.otsu_separation_lightness > 0 else None
    return otsu_bounds(histogram(config.otsu_channel), lightness, config)


def border_fill(rgb: np.ndarray, tolerance: int, grow_px: int, min_share: float = 0.03, min_piece_px: int = 64,
                min_exact_share: float = 0.8) -> Optional[np.ndarray]:
    """The fill of a rotated, shifted or shrunk image (cv2.warpAffine's black border, a letterbox's
    grey), as a mask, or None when there is none: the pieces of pixels within `tolerance` of the
    border's commonest colour, in every channel, that touch the image border (at least `min_piece_px`
    each, `min_exact_share` of them that colour exactly), grown by `grow_px` over the blend of fill and
    image along their edge. That colour must hold at least `min_share` of the border's pixels and be a
    neutral grey (channels within 8 levels), never white (>= 250 in every channel: that is clipped
    sky or a clipped turbine, and stays the glow test's business): a flat blue sky is not a fill.

    Black and grey are as neutral in b* as the white turbine, so outdoors the fill passed Otsu's test,
    drew long straight edges and pulled the threshold (the photos rotated 30 deg with a black border:
    three blades 66 %, shrunk to 0.6: 50.9 % detected)."""
    if tolerance < 0:
        return None
    # the border's commonest colour (C++, segmentation_statistics.cpp: numpy's np.unique of the border
    # was most of this function's time on the photos that have no fill)
    commonest, count, pixels = _filters.commonest_border_colour(rgb)
    colour = np.array(commonest)
    # a fill is a neutral grey (black, a letterbox's 114 or 128), never white: a flat sky or clipped
    # white at the border is the scene
    if count < min_share * pixels or colour.min() >= 250 or colour.max() - colour.min() > 8:
        return None
    low = tuple(int(c) for c in np.clip(colour - tolerance, 0, 255))
    high = tuple(int(c) for c in np.clip(colour + tolerance, 0, 255))
    near = cv2.inRange(rgb, low, high)
    count, labels, stats, _ = cv2.connectedComponentsWithStats(near, connectivity=8)
    touching = np.unique(np.concatenate([labels[0], labels[-1], labels[:, 0], labels[:, -1]]))
    area = stats[:, cv2.CC_STAT_AREA]
    # a fill is that colour exactly, but for its blend and compression noise along the edge; a smooth
    # sky within the tolerance of one of its colours is a gradient, that colour on a few of its pixels
    exact = np.bincount(labels[cv2.inRange(rgb, tuple(int(c) for c in colour), tuple(int(c) for c in colour)) > 0],
                        minlength=count)
    touching = touching[(touching > 0) & (area[touching] >= min_piece_px)
                        & (exact[touching] >= min_exact_share * area[touching])]
    if not len(touching):
        return None
    chosen = np.zeros(count, np.uint8)
    chosen[touching] = 255
    fill = chosen[labels]
    if grow_px > 0:
        fill = cv2.dilate(fill, cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * grow_px + 1,) * 2))
    return fill


def otsu_bounds(histogram: np.ndarray, lightness_histogram: Optional[np.ndarray],
                config: SegmentationConfig) -> Optional[Tuple[np.ndarray, np.ndarray]]:
    """The bounds with Otsu's threshold of the `otsu_channel` histogram in place, or None when its two
    classes are too close to hold an object (`required_separation`, from L's histogram)."""
    low = np.array(config.low, dtype=np.int32)
    high = np.array(config.high, dtype=np.int32)
    channel = config.otsu_channel
    if low[channel] > 0 or high[channel] < 255:
        # the split is sought among the levels the object may take: sunlit leaves, far yellower than
        # the turbine in b*, drew Otsu's threshold between themselves and the rest
        histogram = np.asarray(histogram, np.float64).copy()
        histogram[: low[channel]] = 0
        histogram[high[channel] + 1:] = 0
    threshold, separation = otsu_of_histogram(histogram)
    if separation < required_separation(lightness_histogram, config, histogram):
        return None
    lo_limit, hi_limit = config.otsu_limits
    if config.otsu_side == "low":
        low[channel] = int(np.clip(threshold + 1 + config.otsu_offset, lo_limit, hi_limit))
    else:
        high[channel] = int(np.clip(threshold - config.otsu_offset, lo_limit, hi_limit))
    if low[channel] > high[channel]:
        return None
    return low, high


def required_separation(lightness_histogram: Optional[np.ndarray], config: SegmentationConfig,
                        histogram: Optional[np.ndarray] = None) -> float:
    """The least distance of Otsu's class means that says the image holds an object.

    In a darker exposure every colour is nearer grey: the sky's b* and with it its gap to the white
    turbine shrink about as the lightness does (photos at 0.45 of their exposure: 17 -> 9 levels,
    median L 149 -> 68), while plain sky's split stays a few levels of noise. So below the median
    lightness `otsu_separation_lightness` the separation asked for falls in proportion. A paler sky
    (less saturation, haze) narrows the gap at any lightness, about as the channel's median nears
    neutral (the photos: the split is 0.48 x |median b* - 128|, from 36 levels as they are to 19 at
    half the saturation), so below `otsu_separation_chroma` it falls in proportion to that too (the
    smaller share of the two is kept). Never below `otsu_separation_min_share` of `otsu_min_separation`
    (sky cut from the photos, at 0.2 of their exposure with noise of 8 levels, splits by up to 3.9
    levels: 0.4 x 10 keeps it empty).
    """
    share = 1.0

    def median(counts: np.ndarray) -> float:
        cumulative = np.cumsum(counts)
        return float(np.searchsorted(cumulative, 0.5 * cumulative[-1]))

    if config.otsu_separation_lightness > 0 and lightness_histogram is not None:
        share = min(share, median(lightness_histogram) / config.otsu_separation_lightness)
    if config.otsu_separation_chroma > 0 and histogram is not None:
        share = min(share, abs(median(histogram) - 128.0) / config.otsu_separation_chroma)
    return config.otsu_min_separation * max(config.otsu_separation_min_share, share)


def _otsu_on_one_lab_channel(config: SegmentationConfig) -> bool:
    """Whether the L*a*b* mask tests one channel only: Otsu's, every other bound the whole range."""
    others = [k for k in range(3) if k != config.otsu_channel]
    return (config.colour_space == "lab" and config.thresholds == "otsu" and config.max_blue_excess >= 255
            and all(config.low[k] <= 0 and config.high[k] >= 255 for k in others))


def prepare(config: SegmentationConfig) -> None:
    """Make now what the first segmentation would (the L*a*b* table: 0.06 s), so that no
    frame's detection pays for it."""
    if _otsu_on_one_lab_channel(config):
        _filters.lab_channel(np.zeros((1, 1, 3), np.uint8), 0, config.otsu_channel)


def segment(rgb: np.ndarray, config: SegmentationConfig) -> np.ndarray:
    """The turbine mask of an RGB uint8 image: H x W uint8, 255 = turbine-coloured."""
    if config.noise_reference > 0:
        sigma = noise_sigma(rgb)
        if 0 < config.noise_max < sigma:
            # too noisy to tell a turbine from the clouds and the ground: nothing, rather than a guess
            return np.zeros(rgb.shape[:2], np.uint8)
        config = adapted_to_noise(config, sigma)
    fill = border_fill(rgb, config.fill_tolerance, config.fill_grow_px)
    if config.colour_space == "hsv" and config.thresholds == "fixed":
        # the box filter, the conversion and both thresholds in one pass (the same bits as below)
        mask, neutral = _filters.hsv_in_range(rgb, config.presmooth_px, tuple(int(x) for x in config.low),
                                              tuple(int(x) for x in config.high), config.max_blue_excess)
    elif _otsu_on_one_lab_channel(config):
        # the box filter and that channel of the conversion in one pass, looked up (the same bits as
        # below; cv2.blur and the 8-bit conversion were a quarter of an outdoor detection)
        plane, histogram, lightness = _filters.lab_channel(rgb, config.presmooth_px, config.otsu_channel, fill)
        bounds = otsu_bounds(histogram, lightness, config)
        if bounds is None:
            return np.zeros(rgb.shape[:2], np.uint8)
        channel = config.otsu_channel
        mask = cv2.inRange(plane, int(bounds[0][channel]), int(bounds[1][channel]))
        neutral = None
    else:
        smoothed = cv2.blur(rgb, (config.presmooth_px, config.presmooth_px)) if config.presmooth_px > 1 else rgb
        converted = convert(smoothed, config.colour_space)
        bounds = thresholds_for(converted, config, fill)
        if bounds is None:
            return np.zeros(rgb.shape[:2], np.uint8)
        low, high = bounds
        mask = cv2.inRange(converted, tuple(int(x) for x in low), tuple(int(x) for x in high))
        neutral = None
        if config.max_blue_excess < 255:
            blue_excess = cv2.subtract(cv2.extractChannel(smoothed, 2), cv2.extractChannel(smoothed, 0))
            neutral = cv2.threshold(blue_excess, config.max_blue_excess, 255, cv2.THRESH_BINARY_INV)[1]
    if fill is not None:
        mask = cv2.bitwise_and(mask, cv2.bitwise_not(fill))
    if config.clipped_blue_excess < 255:
        # where the blue channel is clipped its colour is lost: the glow of the sky around the sun,
        # over-exposed, turns grey in b* though it is bluer than it reads; a clipped white turbine
        # clips red as much as blue. Only a glow that took much of the mask goes: a well exposed frame
        # has a few such pixels along the blades' edges, and they belong there. Under a bluer light
        # the white blades clip in blue before red, so the bound rises with the turbine's own cast
        # (clipped_cast_reference); a brighter exposure clips the turbine's bluish shade in blue too,
        # and the sky's hue in green and red tells them apart (clipped_split_max_green_share). (C++.)
        mask = _filters.remove_clipped_glow(rgb, mask, config.clipped_blue_excess, config.clipped_min_fraction,
                                            config.clipped_cast_reference, config.clipped_split_max_green_share)
    # The two tests below decide which pixels may seed the turbine (the core); the colour mask keeps
    # the outline, so a blade's edge pixels, mixed with the sky, stay where they touch the core.
    # Clouds and haze are white lit by the blue sky: grey in saturation, but bluer than the turbine
    # (`neutral`: blue minus red, after the box filter, at most max_blue_excess).
    core = None if neutral is None else cv2.bitwise_and(mask, neutral)
    if config.max_texture > 0:
        # only where the core may be: the texture test decides nothing elsewhere
        core = smooth_pixels(rgb, config.texture_px, config.max_texture, where=mask if core is None else core)
    mask = clean(mask, config, core)
    if config.band_min_span > 0:
        mask = remove_horizon_band(mask, config.band_min_span, config.band_max_px)
    return mask


_BAND_BROKEN_SPAN = 0.6  # a band of two or more runs covers at least this share of min_span
_BAND_PAD_PX = 2  # rows either side of the band's covered rows cleared with it
_BAND_GAP_PX = 3  # rows above and below where a structure crossing the band must have mask


def remove_horizon_band(mask: np.ndarray, min_span: float, max_thickness: int) -> np.ndarray:
    """The mask without the band of hazy ground along the horizon, kept where the turbine crosses it.

    Far off, the ground fades into the haze and takes the turbine's grey: a thin band across the
    image (random scenarios of the Bebop 2's bench: a blade along it, the hub pulled onto it, the
    band alone read as two blades). A rotor never covers most of a row with runs of mask (its
    widest blade meets the image border on one side at most), so rows where runs of at least a
    tenth of the width cover `min_span` of it, in bands no thicker than `max_thickness`, are
    the horizon. Their pixels go, but not in the columns where the mask goes on above and below
    the band: the tower and the blades crossing the horizon.
    """
    height, width = mask.shape[:2]
    run = max(8, width // 10)
    # per row, the pixels and the runs of the mask opened by a 1 x run line (C++: an opening with
    # cv2 and the runs counted in numpy were a tenth of a detection)
    kept, runs = _filters.horizontal_runs(mask, run)
    span = kept / float(width)
    broken = span >= _BAND_BROKEN_SPAN * min_span
    if not broken.any():
        return mask
    covered = span >= min_span
    # several runs make a band too when they cover less (the turbine and trees hide parts of it):
    # a horizontal blade is one run
    covered |= broken & (runs >= 2)
    if not covered.any():
        return mask
    out = mask.copy()
    edges = np.diff(np.concatenate([[0], covered.astype(np.int8), [0]]))
    for top, bottom in zip(np.nonzero(edges == 1)[0], np.nonzero(edges == -1)[0]):
        if bottom - top > max_thickness:
            continue  # a thick band is something else (the ground near the camera, a wall)
        # the band's frayed edges and short pieces go too, or they read as thin arms
        top, bottom = max(0, top - _BAND_PAD_PX), min(height, bottom + _BAND_PAD_PX)
        above = mask[max(0, top - _BAND_GAP_PX):top].any(axis=0)
        below = mask[bottom:bottom + _BAND_GAP_PX].any(axis=0)
        # widened by the band's thickness: a blade crossing it at a slant has columns where it
        # reaches only one side, and they would notch its edges
        reach = 2 * (bottom - top) + 1
        crossing = cv2.dilate((above & below).astype(np.uint8)[None, :], np.ones((1, reach), np.uint8))[0] > 0
        out[top:bottom, ~crossing] = 0
    return out


def smooth_pixels(rgb: np.ndarray, size: int, max_step: float, where: Optional[np.ndarray] = None) -> np.ndarray:
    """255 where the grey level changes little between neighbours: the mean absolute difference of
    adjacent pixels over `size` pixels along a row, a column or a diagonal is at most `max_step` in
    one of these four directions.

    The turbine's painted surfaces are smooth; gravel, grass and foliage of the same grey are not.
    The smallest of the four counts: a step of shading between two facets of the tower, and a thin
    blade tip, are smooth along their length; texture is rough every way. A blade's silhouette edge
    is not smooth either, but it lies next to smooth pixels and comes back when the solid cores are
    grown (`clean`). All in 8 bits: the grey level of cv2.COLOR_RGB2GRAY, absolute differences, box
    means rounded to the nearest level, the box's borders reflected (BORDER_REFLECT_101), in one C++
    pass (src/detection/segmentation_filters.cpp; as four cv2 filters it was a tenth of a detection).

    With `where` (a mask of the image's size) the test is made only there (pixel by pixel, or 16
    pixels at a time where enough of them are wanted), and is 0 elsewhere: the same bits where it is
    made. The colour mask's neutral pixels, all the segmentation asks about, are 1-18 % of a simulator
    frame (the gravel near the camera the most), and the streamed whole-image pass cost 3 x more.
    """
    if where is not None:
        return _filters.smooth_pixels_where(rgb, where, size, max_step)
    return _filters.smooth_pixels(rgb, size, max_step)


def clean(mask: np.ndarray, config: SegmentationConfig, core: Optional[np.ndarray] = None) -> np.ndarray:
    """Median filter, speckle removal, morphology and the minimum component size.

    `core` (optional): the pixels of the mask that may seed a solid region (the smooth ones); the
    speckle filter then keeps the mask only near solid windows of the core.
    """
    if config.median_px > 1:
        mask = cv2.medianBlur(mask, config.median_px)
    if config.solid_px > 1:
        mask = remove_speckle(mask, config.solid_px, config.solid_fraction, core, config.grow_core)
    elif core is not None:
        mask = cv2.bitwise_and(mask, cv2.dilate(core, np.ones((3, 3), np.uint8)))
    if config.open_px > 1:
        mask = cv2.morphologyEx(mask, cv2.MORPH_OPEN, _disk(config.open_px))
    if config.close_px > 1:
        mask = cv2.morphologyEx(mask, cv2.MORPH_CLOSE, _disk(config.close_px))
    if config.fill_holes_px > 0:
        mask = fill_holes(mask, config.fill_holes_px)
    if config.min_component_px > 1:
        # C++: a flood per piece (cv2's components with their statistics were a tenth of an outdoor
        # detection)
        mask = _filters.remove_small_components(mask, config.min_component_px)
    return mask


def fill_holes(mask: np.ndarray, max_area: int) -> np.ndarray:
    """The mask with its holes (background regions not touching the image border) up to `max_area` filled.

    The spinner's shading and the dark marks of defects fail the colour or texture tests, and a hole
    at the hub would stop the rays that measure the blades.
    """
    count, labels, stats, _ = cv2.connectedComponentsWithStats(cv2.bitwise_not(mask), connectivity=4)
    if count <= 1:
        return mask
    x, y = stats[:, cv2.CC_STAT_LEFT], stats[:, cv2.CC_STAT_TOP]
    w, h = stats[:, cv2.CC_STAT_WIDTH], stats[:, cv2.CC_STAT_HEIGHT]
    height, width = mask.shape[:2]
    inner = (x > 0) & (y > 0) & (x + w < width) & (y + h < height) & (stats[:, cv2.CC_STAT_AREA] <= max_area)
    inner[0] = False  # label 0: the mask's own pixels
    if not inner[1:].any():
        return mask
    fill = np.where(inner, 255, 0).astype(np.uint8)
    return cv2.bitwise_or(mask, fill[labels])


def remove_speckle(mask: np.ndarray, size: int, fraction: float, core: Optional[np.ndarray] = None,
                   grow: bool = False) -> np.ndarray:
    """Keep the mask only within `size` // 2 of windows (size x size) that are at least `fraction` full.

    Grey gravel passes a colour test as often as not, pixel by pixel, but never fills a window; the
    turbine does. Growing the solid cores back by half a window restores the silhouette (and thin
    blade tips next to a solid part) without the speckle around it.

    With a `core` (the mask's smooth, neutral pixels) the windows are counted on the core, and (`grow`)
    every part of the core connected to a solid window is kept too: a blade tip thinner than a window
    is smooth along its centre line, which links it to the blade, while gravel's few smooth pixels
    are isolated.
    """
    # C++ (segmentation_filters.cpp): the windows' means, the flood over the core from the solid ones
    # and the growth by half a window, where cv2 labelled every component of the image
    min_level = int(round(255 * fraction))
    return _filters.remove_speckle(mask, mask if core is None else core, size, min_level,
                                   grow and core is not None)


def _disk(diameter: int) -> np.ndarray:
    return cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (int(diameter), int(diameter)))
