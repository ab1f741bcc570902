"""The grouping's decisions as Python had them (grouping.py's polar view geometry, classify_arms and
select_blades, rotor_shape.py's foreshortening, before src/detection/arm_grouping.cpp,
arm_classification.cpp and rotor_shape.cpp): the references test_arm_grouping.py compares the C++ with."""

from __future__ import annotations

import itertools
import math
from typing import List, Optional, Tuple

import numpy as np

TWO_PI = 2.0 * math.pi
DOWN = 1.5 * math.pi
_BAND_OPPOSITE = math.radians(4.0)
_BAND_WIDTH_RATIO = 1.4
_BAND_THINNESS = 10.0
_BAND_OUTER_TAPER = 0.85
_MAX_RANKED_BLADES = 8
_EVEN = np.array([[math.cos(2.0 * math.pi * k / 3.0) for k in range(2)],
                  [math.sin(2.0 * math.pi * k / 3.0) for k in range(2)]])
_EVEN_INVERSE = np.linalg.inv(_EVEN).tolist()


def wrap_pi(angle: float) -> float:
    return (angle + math.pi) % TWO_PI - math.pi


def polar_geometry(shape, hub, disk_radius: float, config, scale: float = 1.0, max_radius: Optional[float] = None,
                   bounds: Optional[Tuple[int, int, int, int]] = None):
    """(radius, columns, radius_step, disk_radius, start, gap) as grouping.polar_view computed them."""
    height, width = shape
    hub = np.asarray(hub, np.float64)
    corners = np.array([[0, 0], [width - 1, 0], [0, height - 1], [width - 1, height - 1]], np.float64)
    radius = float(np.hypot(*(corners - hub).T).max()) + 2.0
    if max_radius is not None:
        radius = min(radius, max(8.0, float(max_radius)))
    step_px = max(0.5, config.ray_step_px * scale) if scale < 1.0 else config.ray_step_px
    columns = max(4, int(math.ceil(radius / step_px)))
    if bounds is not None:
        x0, y0, x1, y1 = bounds
        box = np.array([[x0, y0], [x1, y0], [x0, y1], [x1, y1]], np.float64)
        needed = float(np.hypot(*(box - hub).T).max()) + 2.0
        kept = max(4, min(columns, int(math.ceil(needed * columns / radius)) + 1))
        radius, columns = radius * kept / columns, kept
    radius_step = radius / columns
    disk_radius = max(3.0 * scale, float(disk_radius))
    start = min(columns - 1, int(math.ceil(disk_radius / radius_step)))
    gap = max(1, int(round(config.ray_gap_px * scale / radius_step)))
    return radius, columns, radius_step, disk_radius, start, gap


def classify_arms(arms: list, config, tower_config, slack_px: float = 0.0, scale: float = 1.0) -> None:
    end_on = set()
    for arm in arms:
        if arm.reason:
            arm.kind = "clutter"
            continue
        near_end = max(0.0, arm.length - arm.extent)
        radial_limit = slack_px + config.radial_tolerance_px * scale + config.radial_tolerance * (
            near_end + 0.5 * arm.extent)
        if tower_config.reject and arm.taper >= tower_config.min_widening and _tower_direction(arm, tower_config):
            arm.kind, arm.reason = "tower", "widens away from the hub"
        elif arm.hub_offset > radial_limit:
            arm.reason = f"does not point at the hub ({arm.hub_offset:.0f} px off)"
        elif arm.length < config.min_blade_length_px * scale:
            arm.reason = "too short"
        elif arm.taper > -config.min_taper:
            arm.reason = "does not taper"
        elif arm.reaches_border and arm.outer_taper >= _BAND_OUTER_TAPER:
            arm.reason = "an even band to the image border"
        elif arm.fill < config.min_mask_fill:
            arm.reason = "patchy along its axis"
        elif arm.root_width > config.max_width_ratio * arm.extent and not _foreshortened(arm, config):
            arm.reason = "too wide for its length"
        else:
            arm.kind = "blade"
            if arm.root_width > config.max_width_ratio * arm.extent:
                end_on.add(id(arm))
    for arm in arms:
        if arm.kind == "blade" and _band_through_the_hub(arm, arms):
            arm.kind, arm.reason = "clutter", "one band with the arm opposite (the horizon through the hub)"
    longest = max((a.length for a in arms if a.kind == "blade"), default=0.0)
    for arm in arms:
        if arm.kind == "blade" and arm.length < config.min_relative_length * longest:
            arm.kind, arm.reason = "clutter", "much shorter than the longest blade"
        elif id(arm) in end_on and arm.length < config.foreshortened_min_relative * longest:
            arm.kind, arm.reason = "clutter", "too wide for its length"


def _band_through_the_hub(arm, arms) -> bool:
    for other in arms:
        if other is arm or other.kind == "tower" or other.extent <= 0 or other.root_width <= 0:
            continue
        opposite = abs(float(wrap_pi(other.direction - arm.direction - math.pi))) <= _BAND_OPPOSITE
        similar = 1.0 / _BAND_WIDTH_RATIO <= arm.root_width / other.root_width <= _BAND_WIDTH_RATIO
        thin = min(arm.extent, other.extent) >= _BAND_THINNESS * max(arm.root_width, other.root_width)
        if opposite and similar and thin:
            return True
    return False


def _foreshortened(arm, config) -> bool:
    return config.foreshortened_taper > 0 and arm.taper <= -config.foreshortened_taper \
        and arm.far_width <= config.max_width_ratio * arm.extent


def _tower_direction(arm, tower_config) -> bool:
    return abs(float(wrap_pi(arm.direction - DOWN))) <= math.radians(tower_config.max_tilt_deg)


def tip_angle(arm, hub) -> float:
    if arm.tip is not None:
        d = arm.tip - hub
        if math.hypot(d[0], d[1]) > 1e-6:
            return math.atan2(-d[1], d[0]) % TWO_PI
    return arm.direction


def select_blades(arms: list, hub, config) -> List:
    ranked = sorted((a for a in arms if a.kind == "blade"), key=lambda a: -a.score())
    angle = {id(a): tip_angle(a, hub) for a in ranked}
    separation = math.radians(config.min_blade_separation_deg)

    def apart(arm, others) -> bool:
        return all(abs(float(wrap_pi(angle[id(arm)] - angle[id(c)]))) >= separation for c in others)

    chosen = []
    for arm in ranked:
        if len(chosen) >= config.n_blades:
            break
        if apart(arm, chosen):
            chosen.append(arm)
    if can_be_one_rotor(chosen, hub, config):
        return chosen
    for size in range(len(chosen), 1, -1):
        best, best_value = None, 0.0
        for some in itertools.combinations(ranked[:_MAX_RANKED_BLADES], size):
            if not all(apart(some[i], some[:i]) for i in range(1, size)):
                continue
            shape = foreshortening([angle[id(a)] for a in some])
            if not _shape_allowed(shape, config):
                continue
            value = sum(a.score() for a in some)
            if config.min_foreshortening > 0.0:
                value *= shape
            if value > best_value:
                best, best_value = list(some), value
        if best is not None:
            return best
    return chosen[:1]


def can_be_one_rotor(blades: list, hub, config) -> bool:
    if not config.rotor_shape or config.n_blades != 3 or len(blades) not in (2, 3):
        return True
    return _shape_allowed(foreshortening([tip_angle(b, hub) for b in blades]), config)


def _shape_allowed(shape: float, config) -> bool:
    return shape > 0.0 and shape >= config.min_foreshortening


def foreshortening(angles_rad) -> float:
    if len(angles_rad) == 2:
        return _pair_foreshortening(float(angles_rad[0]), float(angles_rad[1]))
    ordered = sorted(float(a) % (2.0 * math.pi) for a in angles_rad)
    d = [(math.cos(a), math.sin(a)) for a in ordered]
    w = [_cross(d[1], d[2]), _cross(d[2], d[0]), _cross(d[0], d[1])]
    if not (all(x > 0.0 for x in w) or all(x < 0.0 for x in w)):
        return 0.0
    p, q = abs(w[0]), abs(w[1])
    m00, m01 = _apply(p * d[0][0], q * d[1][0])
    m10, m11 = _apply(p * d[0][1], q * d[1][1])
    conformal = math.hypot(m00 + m11, m10 - m01)
    anti = math.hypot(m00 - m11, m01 + m10)
    smallest, largest = 0.5 * abs(conformal - anti), 0.5 * (conformal + anti)
    return smallest / largest if largest > 0.0 else 0.0


def _apply(first: float, second: float) -> tuple:
    return (first * _EVEN_INVERSE[0][0] + second * _EVEN_INVERSE[1][0],
            first * _EVEN_INVERSE[0][1] + second * _EVEN_INVERSE[1][1])


def _pair_foreshortening(a: float, b: float) -> float:
    between = abs(math.remainder(a - b, 2.0 * math.pi))
    half = math.tan(0.5 * between)
    if not 0.0 < between < math.pi or half <= 0.0:
        return 0.0
    return min(half / math.sqrt(3.0), math.sqrt(3.0) / half)


def _cross(p, q) -> float:
    return p[0] * q[1] - p[1] * q[0]
