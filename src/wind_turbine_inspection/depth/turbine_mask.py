"""Where the turbine is in an image, for the synthetic depth: white structure standing on the ground.

A turbine is white or light grey: little saturation, some brightness (its shaded side included).
Clouds are too, so colour alone does not find it (the detector's colour mask keeps them for its line
stage to reject, and the detector needs the hub in view, which the takeoff view often cuts off).
What separates them here is geometry: the turbine stands on the ground, so its connected region
reaches below the horizon as a narrow, tall tower; clouds stay above the horizon, and a grey ground
(gravel) is too wide to be a tower. A region counts when it is large enough, has a tower-like part
below the horizon that reaches up to the horizon (a tower crosses it whenever the camera is below
the hub; white gravel and flowers lie wholly below it) and no part there wider than a tower could
be. Blades crossing a cloud join it to the region, so only the tower's column is kept (with
`column_margin` tower widths either side): the tower and what stands on it in that column, the part
of the turbine at D from the takeoff spot; the blades get no depth. Off by default in the scene mode
(`turbine_depth`): on paper_sim it adds nothing measurable to the ground plane, and on some random
scenarios the nacelle seen from the side lets clouds into the column.

Runs on a reduced image (`scale`): about 3 ms at 856 x 480.

`white_structure` is the plain colour-and-smoothness part of it, without the geometry: every white,
smooth surface. The scene mode gives such pixels no ground depth: below the horizon they are the
turbine's tower and lower blades (grass and soil are coloured, grey gravel is rough), which stand
in front of the ground, a few metres away near the rotor where the plane behind them is 15-30 m.
"""

from __future__ import annotations

import cv2
import numpy as np

from wind_turbine_inspection.depth.config import TurbineMaskConfig

_DEFAULT = TurbineMaskConfig()


def turbine_mask(rgb: np.ndarray, below_horizon: np.ndarray, config: TurbineMaskConfig = _DEFAULT) -> np.ndarray:
    """H x W bool: the turbine's pixels in an RGB uint8 image; `below_horizon` is H x W bool."""
    if rgb.ndim != 3 or rgb.shape[2] != 3 or rgb.dtype != np.uint8:
        raise ValueError(f"expected an H x W x 3 uint8 RGB image, got {rgb.dtype} {rgb.shape}")
    height, width = rgb.shape[:2]
    if below_horizon.shape != (height, width):
        raise ValueError(f"below_horizon is {below_horizon.shape}, the image {height} x {width}")
    w = max(8, int(round(width * config.scale)))
    h = max(8, int(round(height * config.scale)))
    small = cv2.resize(rgb, (w, h), interpolation=cv2.INTER_AREA) if (w, h) != (width, height) else rgb
    hsv = cv2.cvtColor(small, cv2.COLOR_RGB2HSV)
    candidate = ((hsv[:, :, 1] <= config.max_saturation) & (hsv[:, :, 2] >= config.min_value)).astype(np.uint8)
    if config.close_px > 0:
        size = 2 * config.close_px + 1
        candidate = cv2.morphologyEx(candidate, cv2.MORPH_CLOSE,
                                     cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (size, size)))
    count, labels, stats, _ = cv2.connectedComponentsWithStats(candidate, connectivity=8)
    if count <= 1:
        return np.zeros((height, width), bool)
    below = cv2.resize(below_horizon.astype(np.uint8), (w, h), interpolation=cv2.INTER_NEAREST).astype(bool) \
        if (w, h) != (width, height) else below_horizon
    part = (candidate.astype(bool) & below).astype(np.uint8)
    parts, part_labels, part_stats, _ = cv2.connectedComponentsWithStats(part, connectivity=8)
    # a tower crosses the horizon (its base is below the camera, its top above): its part below the
    # horizon reaches the rows just under it; gravel and flowers on the ground do not
    k = max(1, config.horizon_rows)
    under = np.zeros_like(below)
    under[k:] = below[k:] & ~below[:-k]
    under = cv2.dilate(under.astype(np.uint8), np.ones((2 * k + 1, 1), np.uint8)).astype(bool) & below
    tower = np.zeros(count, bool)
    too_wide = np.zeros(count, bool)
    below_area = np.zeros(count, np.int64)
    if parts > 1:
        _, first = np.unique(part_labels.ravel(), return_index=True)  # one pixel of each part, label order
        owners = labels.ravel()[first[1:]]
        part_width = part_stats[1:, cv2.CC_STAT_WIDTH]
        part_height = part_stats[1:, cv2.CC_STAT_HEIGHT]
        wide = part_width > config.max_width_below_horizon * w
        crossing = np.zeros(parts, bool)
        crossing[np.unique(part_labels[under & (part_labels > 0)])] = True
        tall = (part_height >= config.min_rows_below_horizon) & ~wide & crossing[1:]
        np.logical_or.at(tower, owners[tall], True)
        np.logical_or.at(too_wide, owners[wide], True)
        np.add.at(below_area, owners, part_stats[1:, cv2.CC_STAT_AREA])
    accepted = (tower & ~too_wide & (stats[:, cv2.CC_STAT_AREA] >= config.min_area_fraction * w * h)
                & (below_area <= config.max_share_below_horizon * w * h))
    accepted[0] = False
    mask = np.zeros((h, w), np.uint8)
    if parts > 1 and accepted.any():
        band = np.zeros((h, w), np.uint8)
        towers = np.flatnonzero(tall & accepted[owners]) + 1
        for p in towers:
            x0, width_p = part_stats[p, cv2.CC_STAT_LEFT], part_stats[p, cv2.CC_STAT_WIDTH]
            margin = int(np.ceil(config.column_margin * width_p))
            band[:, max(0, x0 - margin):min(w, x0 + width_p + margin)] = 1
        # within the columns, the region connected to a tower part
        column = candidate & band
        _, column_labels = cv2.connectedComponents(column, connectivity=8)
        keep = np.unique(column_labels[np.isin(part_labels, towers)])
        keep = keep[keep > 0]
        mask = (np.isin(column_labels, keep) & accepted[labels]).astype(np.uint8)
    if (w, h) != (width, height):
        mask = cv2.resize(mask, (width, height), interpolation=cv2.INTER_NEAREST)
    return mask.astype(bool)


def white_structure(rgb: np.ndarray, config: TurbineMaskConfig = _DEFAULT) -> np.ndarray:
    """H x W bool: white or light grey, smooth surfaces of an RGB uint8 image (the turbine, clouds),
    speckle removed and grown by `structure_margin_px`, so that corners on their outline are inside."""
    if rgb.ndim != 3 or rgb.shape[2] != 3 or rgb.dtype != np.uint8:
        raise ValueError(f"expected an H x W x 3 uint8 RGB image, got {rgb.dtype} {rgb.shape}")
    height, width = rgb.shape[:2]
    w = max(8, int(round(width * config.scale)))
    h = max(8, int(round(height * config.scale)))
    small = cv2.resize(rgb, (w, h), interpolation=cv2.INTER_AREA) if (w, h) != (width, height) else rgb
    hsv = cv2.cvtColor(small, cv2.COLOR_RGB2HSV)
    white = (hsv[:, :, 1] <= config.max_saturation) & (hsv[:, :, 2] >= config.min_value)
    gray = cv2.cvtColor(small, cv2.COLOR_RGB2GRAY)
    step_u, step_v = np.zeros_like(gray), np.zeros_like(gray)
    step_u[:, 1:] = cv2.absdiff(gray[:, 1:], gray[:, :-1])
    step_v[1:] = cv2.absdiff(gray[1:], gray[:-1])
    # the smoother direction counts: a thin blade is smooth along its length, gravel is rough every way
    texture = cv2.min(cv2.blur(step_u, (3, 3)), cv2.blur(step_v, (3, 3)))
    mask = (white & (texture <= config.max_texture)).astype(np.uint8)
    mask = cv2.morphologyEx(mask, cv2.MORPH_OPEN, np.ones((3, 3), np.uint8))  # gravel's smooth specks
    if config.structure_margin_px > 0:
        size = 2 * config.structure_margin_px + 1
        mask = cv2.dilate(mask, np.ones((size, size), np.uint8))
    if (w, h) != (width, height):
        mask = cv2.resize(mask, (width, height), interpolation=cv2.INTER_NEAREST)
    return mask.astype(bool)
