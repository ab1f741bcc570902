"""The hub search as detector.py's Python had it (the coarse look at each guess, the full-resolution
passes, the hub from the blades' axes, their support, before src/detection/hub_search.cpp), over
grouping.py's single steps: the reference test_hub_search.py compares the C++ with."""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from wind_turbine_inspection.detection import grouping, lines
from wind_turbine_inspection.detection import hub as hub_geometry

_CONVERGED_PX = 0.5
_RESIDUAL_SCALE_PX = 4.0


def mask_near(mask, point, radius: int) -> bool:
    height, width = mask.shape[:2]
    u, v = float(point[0]), float(point[1])
    if not (math.isfinite(u) and math.isfinite(v)) or not (-radius <= u < width + radius and -radius <= v < height
                                                             + radius):
        return False
    x0, y0 = max(0, int(u) - radius), max(0, int(v) - radius)
    x1, y1 = min(width, int(u) + radius + 1), min(height, int(v) + radius + 1)
    return bool(x1 > x0 and y1 > y0 and mask[y0:y1, x0:x1].any())


def support(blades, residuals) -> float:
    if not blades:
        return 0.0
    finite = residuals[np.isfinite(residuals)] if len(residuals) else residuals
    spread = float(np.max(finite)) if len(finite) else 10.0
    quality = sum(b.score() for b in blades) * math.exp(-spread / _RESIDUAL_SCALE_PX)
    return len(blades) * 1e6 + quality


def all_blades_meet(config, blades, residuals) -> bool:
    n = config.grouping.n_blades
    finite = residuals[np.isfinite(residuals)]
    accept = config.grouping.accept_residual_px
    return accept > 0 and len(blades) >= n and len(finite) >= n and float(finite.max()) <= accept


def hub_from(config, blades, segments, arms=None):
    points, directions, weights = [], [], []
    for blade in blades:
        axis = None
        if config.hub.axis_from == "edges":
            axis = grouping.edge_axis(blade, segments)
        if axis is None and blade.axis_point is not None:
            axis = (blade.axis_point, blade.axis_direction)
        if axis is not None:
            points.append(axis[0])
            directions.append(axis[1])
            weights.append(blade.axis_weight)
    if len(points) < 2:
        return None, np.zeros(0)
    tower_weight = config.hub.tower_axis_weight
    towers = [a for a in arms or () if a.kind == "tower" and a.axis_point is not None]
    if tower_weight > 0 and towers:
        tower = max(towers, key=lambda a: a.extent)
        points.append(tower.axis_point)
        directions.append(tower.axis_direction)
        weights.append(tower_weight * float(np.mean(weights)))
        point, residuals = hub_geometry.intersect_lines(points, directions, weights, config.hub.method)
        return point, residuals[:-1] if len(residuals) == len(points) else residuals
    return hub_geometry.intersect_lines(points, directions, weights, config.hub.method)


def scaled(arm, factor: float):
    """The arm's geometry in an image `factor` times larger (pixel centres kept): grouping.Arm.scaled."""
    def point(p):
        return None if p is None else (p + 0.5) * factor - 0.5

    return dataclasses.replace(
        arm, length=arm.length * factor, extent=arm.extent * factor, reach=arm.reach * factor,
        tip=point(arm.tip), axis_point=point(arm.axis_point), hub_offset=arm.hub_offset * factor,
        root_width=arm.root_width * factor, far_width=arm.far_width * factor,
        centre_line=point(arm.centre_line), edge_length=arm.edge_length * factor)


def coarse_candidates(config, coarse_selection, mask, small, guesses, segments):
    """[(support, hub, reach, root width)] as detector._detect's loop over the guesses made them."""
    grouping_config = config.grouping
    coarse = grouping_config.coarse_scale
    slack = grouping_config.first_disk_px * coarse
    small_bounds = lines.mask_roi(small, 1)
    candidates = []
    for guess in guesses:
        hub_small = (np.asarray(guess, np.float64) + 0.5) * coarse - 0.5
        radius = max(slack, config.hub.hub_blob_factor * grouping.hub_blob_radius(small, hub_small) + coarse)
        view = grouping.polar_view(small, hub_small, radius, grouping_config, scale=coarse, bounds=small_bounds)
        arms = grouping.measure_arms(view, grouping_config, config.hub, config.angles, scale=coarse)
        grouping.classify_arms(arms, grouping_config, config.tower, slack, scale=coarse)
        blades = grouping.select_blades(arms, hub_small, coarse_selection)
        if len(blades) < 2:
            continue
        blades = [scaled(b, 1.0 / coarse) for b in blades]
        refined, residuals = hub_from(config, blades, segments)
        if refined is None or not mask_near(mask, refined, 6):
            continue
        reach = max(b.reach for b in blades)
        root = float(np.median([b.root_width for b in blades]))
        candidates.append((support(blades, residuals), refined, reach, root))
        if all_blades_meet(config, blades, residuals):
            break
    return candidates


def refine(config, mask, hub, max_radius, segments):
    """(hub, arms, blades, residuals) as detector._refine's passes made them (the mask closed), or None."""
    bounds = lines.mask_roi(mask, 1)
    best, arms, blades, residuals = -1.0, [], [], np.zeros(0)
    for _ in range(max(1, config.hub.iterations)):
        radius = config.hub.hub_blob_factor * grouping.hub_blob_radius(mask, hub) + 1.0
        view = grouping.polar_view(mask, hub, radius, config.grouping, max_radius=max_radius, bounds=bounds)
        new_arms = grouping.measure_arms(view, config.grouping, config.hub, config.angles)
        grouping.assign_segments(new_arms, segments, hub, config.grouping)
        grouping.classify_arms(new_arms, config.grouping, config.tower)
        new_blades = grouping.select_blades(new_arms, hub, config.grouping)
        if best >= 0.0:
            arms = new_arms
        if len(new_blades) < 2:
            break
        new_hub, new_residuals = hub_from(config, new_blades, segments, new_arms)
        if new_hub is None or not mask_near(mask, new_hub, 6):
            break
        new_support = support(new_blades, new_residuals)
        if new_support < best:
            break
        moved = float(np.hypot(*(new_hub - hub)))
        best, hub, arms, blades, residuals = new_support, new_hub, new_arms, new_blades, new_residuals
        if moved < _CONVERGED_PX:
            break
    if len(blades) < config.grouping.min_blades_seen:
        return None
    return hub, arms, blades, residuals
