"""The rotor made of the hub search's candidates as Python had it (detector.py's _best_rotor and
_rotor, its hub closing; grouping.py's hidden_blade, trace_tip, extend_tip_to_edges and
most_joined_blades, before src/detection/rotor_completion.cpp): the reference test_rotor_completion.py
compares the C++ with."""

from __future__ import annotations

import math
from typing import List, Optional

import cv2
import hub_search_reference as search  # test/unit's helper
import numpy as np

from wind_turbine_inspection import _arm_measurement, _segmentation_filters
from wind_turbine_inspection.detection import grouping
from wind_turbine_inspection.detection.config import GroupingConfig, TowerConfig
from wind_turbine_inspection.detection.grouping import TWO_PI, Arm, image_angle, tip_angle, wrap_pi

_MAX_FAST_CLOSE_PX = 255
DOWN = 1.5 * math.pi  # straight down in the image (v grows)


def direction_vector(angle: float) -> np.ndarray:
    return np.array([math.cos(angle), -math.sin(angle)])



_HIDDEN_BLADE_TOLERANCE_DEG = 30.0  # clutter this far from the symmetric direction can hide a blade
_BESIDE_EXTENT = 0.25  # an arm beside the tower this long (x the shortest blade) is the blade itself
# why a blade seen end-on is clutter (not a band, a patchy run or something passing the hub)
_END_ON = ("does not taper", "much shorter than the longest blade", "too short", "too wide for its length")
_EDGE_REACH_LIMIT = 1.35  # extend_tip_to_edges: an edge reaching beyond this times the traced length is not the blade's



def most_joined_blades(mask: np.ndarray, blades: List[Arm]) -> int:
    pieces = []
    x0, y0, width, height = cv2.boundingRect(mask)
    if width == 0 or height == 0:
        return 0
    _, labels = cv2.connectedComponents(mask[y0:y0 + height, x0:x0 + width], connectivity=8)
    for blade in blades:
        line = blade.centre_line
        if line is None or len(line) == 0:
            continue
        u = np.clip(np.rint(line[:, 0]).astype(int) - x0, 0, width - 1)
        v = np.clip(np.rint(line[:, 1]).astype(int) - y0, 0, height - 1)
        found = labels[v, u]
        found = found[found > 0]
        if len(found):
            pieces.append(int(np.bincount(found).argmax()))
    return max(np.bincount(pieces)) if pieces else 0



def hidden_blade(blades: List[Arm], arms: List[Arm], hub: np.ndarray, config: GroupingConfig,
                 tower_config: TowerConfig) -> Optional[Arm]:
    if not tower_config.infer_hidden_blade or len(blades) != config.n_blades - 1 or len(blades) < 2:
        return None
    angles = sorted(tip_angle(b, hub) for b in blades)
    gaps = [((angles[(i + 1) % len(angles)] - angles[i]) % TWO_PI, i) for i in range(len(angles))]
    widest, start = max(gaps)
    if widest < math.radians(100.0):
        return None
    symmetric = (angles[start] + 0.5 * widest) % TWO_PI
    tolerance = math.radians(_HIDDEN_BLADE_TOLERANCE_DEG)
    shortest = min(b.extent for b in blades)
    in_gap = []  # (arm, the angle of its far end) for the towers and clutter in the widest gap
    for arm in arms:
        if arm.kind not in ("tower", "clutter") or arm.centre_line is None:
            continue
        if arm.extent < _BESIDE_EXTENT * shortest:
            continue  # a speck at the hub hides no blade
        far = arm.centre_line[-1]
        angle = float(image_angle(far[0] - hub[0], far[1] - hub[1]))
        if 0.0 < (angle - angles[start]) % TWO_PI < widest:
            in_gap.append((arm, angle))
    towers = [(arm, angle) for arm, angle in in_gap if arm.kind == "tower"]
    if towers:
        # the tower is the widest at its root (or the one straight down); another arm in the gap is the
        # blade beside it, seen end-on from below (foreshortened, it neither tapers nor reaches far, or
        # it widens where it meets the tower's edge), on its own axis: the view from below is not symmetric
        if tower_config.max_tilt_deg < 90.0:
            # a level camera (the tower's direction bounded) sees the tower straight down: a blade merged
            # with its side widens like it and can be the wider at its root (random 26#0's Bebop 2 view:
            # the third blade put along the tower, 17 deg off)
            tower = min(towers, key=lambda t: abs(float(wrap_pi(t[1] - DOWN))))
        else:
            tower = max(towers, key=lambda t: (t[0].root_width, t[0].extent))
        others = [t for t in in_gap if t[0] is not tower[0] and (t[0].kind == "tower" or t[0].reason in _END_ON)]
        if others:
            arm, direction = max(others, key=lambda t: t[0].extent)
            reason = "a short blade beside the tower"
        else:
            (arm, direction), reason = tower, "inferred behind the tower"
    else:
        # clutter: a blade and the tower merged into one blob; the blade goes where the rotor's
        # symmetry wants it, if the blob is near there and long enough to hide a blade
        near = [(arm, angle) for arm, angle in in_gap
                if abs(wrap_pi(angle - symmetric)) <= tolerance and arm.extent >= 0.5 * shortest]
        if not near:
            return None
        arm = max(near, key=lambda t: t[0].extent)[0]
        direction, reason = symmetric, "inferred beside the tower"
    length = min(float(np.median([b.length for b in blades])), arm.length)
    return Arm(index=-1, kind="blade", reason=reason, direction=direction, length=length,
               tip=hub + direction_vector(direction) * length, inferred=True)



def trace_tip(mask: np.ndarray, arm: Arm, hub: np.ndarray, step_px: float = 2.0, max_steps: int = 2000,
              max_turn: float = math.pi) -> None:
    if arm.tip is None or arm.inferred:
        return
    u, v = _arm_measurement.trace_tip(mask, float(arm.tip[0]), float(arm.tip[1]), float(hub[0]), float(hub[1]),
                                      arm.full_direction, arm.centre_line, float(arm.far_width), step_px, max_steps)
    turn = wrap_pi(image_angle(u - hub[0], v - hub[1]) - tip_angle(arm, hub))
    if abs(float(turn)) > max_turn:
        return
    arm.tip = np.array([u, v])
    arm.length = float(math.hypot(u - hub[0], v - hub[1]))



def extend_tip_to_edges(arm: Arm, segments: np.ndarray, hub: np.ndarray) -> None:
    if arm.tip is None or arm.inferred or not len(arm.segment_ids):
        return
    direction = np.asarray(arm.tip, np.float64) - hub
    length = math.hypot(direction[0], direction[1])
    if length < 1e-6:
        return
    unit = direction / length
    ends = segments[arm.segment_ids].astype(np.float64).reshape(-1, 2) - hub
    reach = float((ends @ unit).max())
    if length < reach <= _EDGE_REACH_LIMIT * length:
        arm.tip = hub + unit * reach
        arm.length = reach

def close_around(mask: np.ndarray, point: np.ndarray, size: float) -> np.ndarray:
    k = int(round(size)) | 1
    if k < 3:
        return mask
    height, width = mask.shape[:2]
    half = 3 * k
    u, v = int(round(float(point[0]))), int(round(float(point[1])))
    x0, y0, x1, y1 = max(0, u - half), max(0, v - half), min(width, u + half + 1), min(height, v + half + 1)
    if x1 - x0 < k or y1 - y0 < k:
        return mask
    out = mask.copy()
    window = mask[y0:y1, x0:x1]
    if k <= _MAX_FAST_CLOSE_PX:  # cv2.morphologyEx's closing bit for bit, in a third of its time (mask_morphology.h)
        out[y0:y1, x0:x1] = _segmentation_filters.close_with_ellipse(window, k)
    else:
        disk = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (k, k))
        out[y0:y1, x0:x1] = cv2.morphologyEx(window, cv2.MORPH_CLOSE, disk)
    return out


def close_hub(mask: np.ndarray, hub: np.ndarray, size: float) -> np.ndarray:
    closed = close_around(mask, hub, size)
    for factor in (1.5, 2.0, 2.5):
        if search.mask_near(closed, hub, 1):
            break
        closed = close_around(mask, hub, factor * size)
    return closed




def best_rotor(config, mask, candidates, segments):
    """(mask, hub, blades, all_blades, hidden, residuals) as detector._best_rotor made it, or None."""
    best = None
    for _, hub, reach, root_width in sorted(candidates, key=lambda c: -c[0]):
        closed = close_hub(mask, hub, config.hub.close_factor * root_width) if config.hub.close_factor > 0 else mask
        refined = search.refine(config, closed, hub, 1.3 * reach + 20.0, segments)
        finished = _rotor(config, mask, closed, refined, segments) if refined is not None else None
        if finished is None:
            continue
        if best is None or len(finished[3]) > len(best[3]):
            best = finished
        if len(best[3]) >= config.grouping.n_blades:
            break
    return best


def _rotor(config, segmented, mask, refined, segments):
    hub, arms, blades, residuals = refined
    if config.angles.trace_tip:
        for blade in blades:
            trace_tip(mask, blade, hub, max_turn=math.radians(config.angles.max_tip_turn_deg))
            extend_tip_to_edges(blade, segments, hub)
    hidden = hidden_blade(blades, arms, hub, config.grouping, config.tower)
    if hidden is not None and not grouping.can_be_one_rotor(blades + [hidden], hub, config.grouping):
        hidden = None
    all_blades = blades + ([hidden] if hidden is not None else [])
    if (len(all_blades) < config.grouping.n_blades
            and most_joined_blades(segmented, blades) < config.grouping.min_blades_seen):
        return None
    return mask, hub, blades, all_blades, hidden, residuals
