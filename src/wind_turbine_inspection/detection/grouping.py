"""Segments -> blades: the arms around a hub guess, measured on the mask; the tower and clutter
rejected; the blades kept, each with its edge segments.

Why this shape. Seen from the hub, a turbine is a star: arms (the blades, the tower, and whatever
merely touches them, a cloud or the haze of the horizon) leave a blob (spinner, nacelle). The mask
is resampled on rays around the hub guess (one `cv2.warpPolar`); the rays that run along the mask
beyond the blob group into one angular run per arm, and each arm is measured on its region of the
polar image:

- each circle around the hub cuts the arm once: the coverage-weighted mean angle of that cut, at
  that radius, is a point of the arm's centre line, and the coverage summed across it is the arm's
  width there (sub-pixel: the polar image is interpolated from the mask);
- a blade tapers (widest at its root); the tower widens away from the hub (its edges converge
  towards the nacelle), seen from the side (slim, near-vertical below the hub: `tower.max_tilt_deg`)
  or from below (a wide cone); clutter does not point at the hub, is short, blobby, patchy, or does
  not taper (a straight band through the hub region, like the horizon, is not two blades);
- where the width bulges above its linear trend something is merged with the arm (the nacelle at
  the root, a cloud at the tip, the horizon crossing): those centre points are left out, and a jump
  of the width ends the arm (unless, untapered where it would end, the arm comes back from the jump
  as one piece on its own line: `width_bulge_px`);
- robust lines through the centre points are the arm's root axis (the hub's evidence) and its full
  axis (its angle, for straight blades); for a straight blade both pass through the true hub
  whatever guess they were measured from, which is why the hub converges in a pass or two.

The edge segments lying along a blade are its edge lines (the paper's grouping of segments by angle
into blades, two per blade); `hub.axis_from: edges` takes the blade axis as their bisector instead.

All pixel parameters are given for the full-resolution image; functions that work on a shrunk mask
take its `scale` and convert them.
"""

from __future__ import annotations

import dataclasses
import math
from typing import List, Optional, Tuple

import numpy as np

from wind_turbine_inspection import _arm_grouping, _arm_measurement, _line_geometry
from wind_turbine_inspection.detection.config import AnglesConfig, GroupingConfig, HubConfig, TowerConfig

TWO_PI = 2.0 * math.pi


def wrap_pi(angle):
    """Angle difference in [-pi, pi) (a float for a float: most calls are one angle, where numpy's
    array round trip cost ten times the arithmetic; the same bits either way)."""
    if isinstance(angle, float):
        return (angle + math.pi) % TWO_PI - math.pi
    return (np.asarray(angle) + math.pi) % TWO_PI - math.pi


def image_angle(du, dv):
    """Our angle of an image vector: CCW from +u with v down, in [0, 2 pi) (a float for floats)."""
    if isinstance(du, float) and isinstance(dv, float):
        return math.atan2(-dv, du) % TWO_PI
    return np.arctan2(-np.asarray(dv, dtype=np.float64), np.asarray(du, dtype=np.float64)) % TWO_PI


@dataclasses.dataclass
class Arm:
    """One arm around the hub: an angular run of rays and its region of the polar image."""

    index: int  # in its view
    kind: str = "clutter"  # blade, tower or clutter
    reason: str = ""  # why it is not a blade
    direction: float = 0.0  # rad, outwards along its root axis
    length: float = 0.0  # hub to tip, px
    extent: float = 0.0  # radial extent beyond the hub disk, px
    reach: float = 0.0  # farthest ray of its run, px from the hub
    tip: Optional[np.ndarray] = None
    axis_point: Optional[np.ndarray] = None  # the root axis (the hub's evidence)
    axis_direction: Optional[np.ndarray] = None  # unit, outwards
    axis_weight: float = 0.0
    full_direction: Optional[np.ndarray] = None  # the whole arm's axis, outwards
    hub_offset: float = 0.0  # distance of the root axis from the hub it was measured from
    root_width: float = 0.0
    far_width: float = 0.0
    taper: float = 0.0  # relative width change from root to tip by its trend (negative: narrows)
    fill: float = 0.0  # fraction of its radii with mask
    reaches_border: bool = False
    centre_line: Optional[np.ndarray] = None  # N x 2 image points (debugging, overlays)
    segment_ids: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros(0, int))
    edge_length: float = 0.0
    outer_taper: float = 0.0  # width at 80-95 % of its extent over the width at 45-55 % (a blade: < 1)
    inferred: bool = False

    def score(self) -> float:
        return self.length * (0.5 + self.fill) + 0.25 * self.edge_length


@dataclasses.dataclass
class PolarView:
    """The mask resampled around one hub guess: rows are our angles (CCW, `step` apart), columns radii.

    `samples` is the interpolated mask (0..255), so a blade's edge pixels keep their sub-pixel share
    (its coverage); `reach` is, per ray, where it leaves the mask for good (gaps up to `ray_gap_px` crossed).
    Unless made `full`, it holds only the samples `measure_arms` reads for the arms of rays reaching
    `min_ray_px` beyond the disk, with `arm_margin_rad` either side (the rest 0, and the columns past
    the last of them dropped).
    """

    hub: np.ndarray
    disk_radius: float
    step: float  # rad between rows
    radius_step: float  # px between columns
    samples: np.ndarray  # uint8, rays x radii
    binary: np.ndarray  # uint8, samples >= 128
    reach: np.ndarray  # px from the hub, per ray
    image_shape: Tuple[int, int]
    min_ray_px: float  # in the view's pixels
    arm_margin_rad: float


def hub_blob_radius(mask: np.ndarray, hub: np.ndarray, window: int = 48) -> float:
    """Radius of the mask's blob at the hub (the spinner, the nacelle): distance to the nearest background
    (cv2.distanceTransform on a window round the hub, whose image border counts as background only
    where the mask does not run into it; C++ for the calls' overhead, arm_measurement.cpp)."""
    return _arm_measurement.hub_blob_radius(mask, float(hub[0]), float(hub[1]), window)


def polar_view(mask: np.ndarray, hub: np.ndarray, disk_radius: float, config: GroupingConfig, scale: float = 1.0,
               max_radius: Optional[float] = None, bounds: Optional[Tuple[int, int, int, int]] = None,
               full: bool = False) -> PolarView:
    """Resample the mask around the hub (cv2.warpPolar's samples) and find each ray's reach.

    `scale` is the mask's size relative to the full image (pixel parameters are converted);
    `max_radius` limits the rays (default: to the farthest image corner). `bounds` (x0, y0, x1, y1),
    the mask's bounding box, only saves time: the rays are sampled where they would be without it,
    but not beyond the box, where the mask is empty. Only what `measure_arms` reads is sampled (each ray
    out to its reach, the arms' rays out to their longest: a third of the full view or less, the same
    arms), unless `full`.
    """
    height, width = mask.shape[:2]
    hub = np.asarray(hub, np.float64)
    radius, columns, radius_step, disk_radius, start, gap = _arm_grouping.polar_geometry(
        height, width, float(hub[0]), float(hub[1]), float(disk_radius), config.rays, config.ray_step_px,
        config.ray_gap_px, scale, None if max_radius is None else float(max_radius), bounds)
    min_ray_px, arm_margin_rad = config.min_ray_px * scale, math.radians(config.arm_margin_deg)
    # warpPolar's samples, the rows turned counter-clockwise, the binary and the reach in one C++ call
    geometry = (mask, float(hub[0]), float(hub[1]), float(radius), columns, config.rays, start, gap)
    if full:
        polar, binary, reach = _arm_measurement.sample_polar(*geometry)
    else:
        polar, binary, reach = _arm_measurement.sample_polar_for_arms(*geometry, disk_radius, min_ray_px,
                                                                      arm_margin_rad)
    return PolarView(hub=hub, disk_radius=disk_radius, step=TWO_PI / config.rays, radius_step=radius_step,
                     samples=polar, binary=binary, reach=reach, image_shape=(height, width), min_ray_px=min_ray_px,
                     arm_margin_rad=arm_margin_rad)


def measure_arms(view: PolarView, config: GroupingConfig, hub_config: HubConfig, angles_config: AnglesConfig,
                 scale: float = 1.0) -> List[Arm]:
    """The arms around the hub, each measured on its region of the polar image: the runs of rays
    (split where the reach dips between two arms), each run's region (what is connected to the disk
    through its own rays), then its width profile, centre line, root axis, full axis and tip.

    The measurement is C++ (src/detection/arm_measurement.cpp): in numpy its few hundred small array
    operations an arm were most of a detection's time."""
    height, width = view.image_shape
    measured = _arm_measurement.measure_arms(
        view.samples, view.binary, np.asarray(view.reach, np.float64), float(view.hub[0]), float(view.hub[1]),
        float(view.disk_radius), float(view.step), float(view.radius_step), int(width), int(height),
        min_ray_px=view.min_ray_px, min_length_px=config.min_blade_length_px * scale,
        arm_margin_rad=view.arm_margin_rad, width_jump=config.width_jump,
        root_fraction=hub_config.root_fraction, tip_fraction=angles_config.tip_fraction, scale=scale,
        width_bulge_px=config.width_bulge_px, min_taper=config.min_taper)
    return [Arm(**fields) for fields in measured]


def classify_parameters(config: GroupingConfig, tower_config: TowerConfig, slack_px: float = 0.0,
                        scale: float = 1.0) -> _arm_grouping.ClassifyParameters:
    """classify_arms' tests in the view's pixels (`scale`), the radial one widened by `slack_px`."""
    return _arm_grouping.ClassifyParameters(
        slack_px=slack_px, radial_tolerance_px=config.radial_tolerance_px * scale,
        radial_tolerance=config.radial_tolerance, min_blade_length_px=config.min_blade_length_px * scale,
        min_taper=config.min_taper, min_mask_fill=config.min_mask_fill, max_width_ratio=config.max_width_ratio,
        foreshortened_taper=config.foreshortened_taper, min_relative_length=config.min_relative_length,
        foreshortened_min_relative=config.foreshortened_min_relative, reject_tower=tower_config.reject,
        tower_min_widening=tower_config.min_widening, tower_max_tilt_rad=math.radians(tower_config.max_tilt_deg))


def select_parameters(config: GroupingConfig) -> _arm_grouping.SelectParameters:
    return _arm_grouping.SelectParameters(n_blades=config.n_blades,
                                          min_separation_rad=math.radians(config.min_blade_separation_deg),
                                          rotor_shape=config.rotor_shape, min_foreshortening=config.min_foreshortening)


def pass_parameters(config: GroupingConfig, hub_config: HubConfig, angles_config: AnglesConfig,
                    tower_config: TowerConfig, scale: float = 1.0, slack_px: float = 0.0,
                    select_config: Optional[GroupingConfig] = None) -> _arm_grouping.GroupingParameters:
    """What one `group_arms` pass needs, built once per configuration: the polar view's, measure_arms',
    classify_arms' (`slack_px`) and select_blades' (`select_config`, default `config`) parameters, on a
    mask `scale` times the full image's size."""
    return _arm_grouping.GroupingParameters(
        rays=config.rays, ray_step_px=config.ray_step_px, ray_gap_px=config.ray_gap_px, scale=scale,
        min_ray_px=config.min_ray_px * scale, min_length_px=config.min_blade_length_px * scale,
        arm_margin_rad=math.radians(config.arm_margin_deg), width_jump=config.width_jump,
        width_bulge_px=config.width_bulge_px, min_taper=config.min_taper, root_fraction=hub_config.root_fraction,
        tip_fraction=angles_config.tip_fraction, classify=classify_parameters(config, tower_config, slack_px, scale),
        select=select_parameters(select_config if select_config is not None else config),
        radial_tolerance=config.radial_tolerance, max_edge_turn_rad=math.radians(config.max_edge_turn_deg))


def group_arms(mask: np.ndarray, hub: np.ndarray, disk_radius: float, parameters: _arm_grouping.GroupingParameters,
               max_radius: Optional[float] = None, bounds: Optional[Tuple[int, int, int, int]] = None,
               segments: Optional[np.ndarray] = None) -> Tuple[List[Arm], List[Arm]]:
    """(arms, blades): one pass round the hub, as polar_view, measure_arms, assign_segments (with
    `segments`), classify_arms and select_blades would make it, in one C++ call
    (src/detection/arm_grouping.cpp: the steps' dozen Python calls a pass cost more than the
    classification and selection themselves)."""
    fields, chosen, _ = _arm_grouping.group_arms(
        mask, float(hub[0]), float(hub[1]), float(disk_radius), parameters,
        None if max_radius is None else float(max_radius), bounds,
        None if segments is None else np.asarray(segments, np.float64).reshape(-1, 4))
    arms = [Arm(**f) for f in fields]
    return arms, [arms[k] for k in chosen]


def classify_arms(arms: List[Arm], config: GroupingConfig, tower_config: TowerConfig, slack_px: float = 0.0,
                  scale: float = 1.0) -> None:
    """Blade, tower or clutter (each arm's kind, and for what is no blade its reason). `slack_px` (in
    the view's pixels) widens the "points at the hub" test by the uncertainty of the hub guess.

    The tests, in order (C++, src/detection/arm_classification.cpp):
    - the tower widens away from the hub (`tower.min_widening`), pointing down within `tower.max_tilt_deg`;
    - a blade's root axis points at the hub (within `radial_tolerance_px` and `radial_tolerance` of its
      distance), it is long enough, it tapers (`min_taper`), it is no even band to the image border
      (its outer part keeps 85 % of its width), the mask fills its axis (`min_mask_fill`), it is not too
      wide for its length unless, seen end-on, it narrows to a tip (`foreshortened_taper`);
    - a blade and an arm opposite it (within 4 deg), as wide as it within 1.4 x and both ten times as long
      as they are wide, are one band through the hub region: the smooth distant ground at the horizon
      where it crosses the tower (random scenarios 20 and 39: the band was taken for a blade and the hub
      put 13-50 px low on it). A rotor's blades are never opposite, and the tower widens away;
    - a blade much shorter than the longest (`min_relative_length`), or an end-on one shorter than
      `foreshortened_min_relative` of it, is clutter.
    """
    _arm_grouping.classify_arms(arms, classify_parameters(config, tower_config, slack_px, scale))


def select_blades(arms: List[Arm], hub: np.ndarray, config: GroupingConfig) -> List[Arm]:
    """The best-scoring blade arms, at most n_blades, at least min_blade_separation_deg apart, if they
    can be one rotor (`can_be_one_rotor`); else the three, or failing that the two, that can and
    score most (among the eight best). With a bound on the view (`min_foreshortening` > 0: the rotor
    seen about face on) the score is weighed by the foreshortening the blades imply: by score alone the
    horizon's band stayed in, with the two blades it can pass for a rotor with. (C++,
    src/detection/arm_classification.cpp.)"""
    chosen = _arm_grouping.select_blades(arms, float(hub[0]), float(hub[1]), select_parameters(config))
    return [arms[k] for k in chosen]


def can_be_one_rotor(blades: List[Arm], hub: np.ndarray, config: GroupingConfig) -> bool:
    """False for two or three blades in directions no view of a three-bladed rotor shows, or only one
    more foreshortened than `grouping.min_foreshortening` (rotor_shape.py): one of them is something
    else. A single blade, or other rotors than three-bladed ones, are not tested."""
    return _arm_grouping.can_be_one_rotor([tip_angle(b, hub) for b in blades], select_parameters(config))


def most_joined_blades(mask: np.ndarray, blades: List[Arm]) -> int:
    """How many of the blades the mask holds in one piece (8-connected), each blade's piece being the
    one most of its centre line lies on.

    A rotor is one piece: its blades meet at the hub. Two blobs of a cloud side by side can look like
    two arms of a hub between them, but the gap between them stays (Bebop 2's bench, 2026-12-21).
    """
    return _arm_grouping.most_joined_blades(mask, blades)


def tip_angle(arm: Arm, hub: np.ndarray) -> float:
    if arm.tip is not None:
        d = arm.tip - hub
        if math.hypot(d[0], d[1]) > 1e-6:
            return float(image_angle(d[0], d[1]))
    return arm.direction


def blade_angle(arm: Arm, source: str, hub: np.ndarray) -> float:
    """The blade's angle: its fitted axis direction (`axis`), or the hub-to-tip direction (`tip`)."""
    if arm.inferred:
        return arm.direction
    if source == "axis" and arm.full_direction is not None:
        return float(image_angle(arm.full_direction[0], arm.full_direction[1]))
    return tip_angle(arm, hub)


def assign_segments(arms: List[Arm], segments: np.ndarray, hub: np.ndarray, config: GroupingConfig) -> None:
    """Give each arm the edge segments lying along it: within its angular extent seen from the hub,
    pointing (roughly) at the hub and running along the arm (`max_edge_turn_deg`), as a blade's edges
    do; each segment to the longest-reaching arm that takes it. (C++, src/detection/line_geometry.cpp.)"""
    if not len(segments) or not arms:
        return
    cones = np.array([(0.0, 0.0, 0.0, a.root_width, a.length, a.extent) if a.axis_direction is None else
                      (1.0, a.axis_direction[0], a.axis_direction[1], a.root_width, a.length, a.extent)
                      for a in arms], np.float64)
    assigned = _line_geometry.assign_segments(np.asarray(segments, np.float64).reshape(-1, 4),
                                              (float(hub[0]), float(hub[1])), cones,
                                              math.radians(config.arm_margin_deg), config.radial_tolerance,
                                              math.radians(config.max_edge_turn_deg))
    for arm, found in zip(arms, assigned):
        if found is not None:
            arm.segment_ids, arm.edge_length = found


def edge_axis(arm: Arm, segments: np.ndarray) -> Optional[Tuple[np.ndarray, np.ndarray]]:
    """(point, unit direction) of the bisector of the arm's two edge lines, or None without both edges:
    the arm's segments split by the side of its centre-line axis they lie on, and through each side's
    end points (weighted by their segment's length) the principal axis. (C++, line_geometry.cpp.)"""
    if arm.axis_point is None or len(arm.segment_ids) < 2:
        return None
    return _line_geometry.edge_axis(np.asarray(segments, np.float64)[arm.segment_ids],
                                    (float(arm.axis_point[0]), float(arm.axis_point[1])),
                                    (float(arm.axis_direction[0]), float(arm.axis_direction[1])))


def hidden_blade(blades: List[Arm], arms: List[Arm], hub: np.ndarray, config: GroupingConfig,
                 tower_config: TowerConfig) -> Optional[Arm]:
    """A blade hidden by the tower, merged with it or seen end-on beside it: one blade missing, and
    in the widest gap the others leave, an arm that is no blade.

    With a tower arm there (it widens downwards like a tower; the widest-rooted one is the tower, or,
    when the tower's direction is bounded, the one nearest straight down),
    another arm in the gap that a blade seen end-on from below would make (short, not tapering, or a
    sliver widening into the tower's edge) is the blade, on its own axis; without one, the blade is
    behind the tower, on the tower's axis. Clutter alone (a blade beside the tower, the two one blob
    that neither tapers like a blade nor widens like a tower) puts the blade where the rotor's
    symmetry wants it, halfway round the widest gap. It is as long as the others (or its arm).
    """
    found = _arm_grouping.hidden_blade(blades, arms, float(hub[0]), float(hub[1]),
                                       rotor_parameters(config, tower_config))
    return None if found is None else Arm(**found)


def rotor_parameters(config: GroupingConfig, tower_config: TowerConfig, hub_config: Optional[HubConfig] = None,
                     angles_config: Optional[AnglesConfig] = None) -> _arm_grouping.RotorParameters:
    """What the rotor's completion needs (rotor_completion.h): the hub's closing (`hub_config`; none
    without), the tips' walk (`angles_config`; none without), the hidden blade and the rotor test."""
    return _arm_grouping.RotorParameters(
        close_factor=hub_config.close_factor if hub_config is not None else 0.0,
        trace_tip=angles_config.trace_tip if angles_config is not None else False,
        max_tip_turn_rad=math.radians(angles_config.max_tip_turn_deg) if angles_config is not None else math.pi,
        infer_hidden_blade=tower_config.infer_hidden_blade, tower_max_tilt_deg=tower_config.max_tilt_deg,
        select=select_parameters(config), min_blades_seen=config.min_blades_seen)


def trace_tip(mask: np.ndarray, arm: Arm, hub: np.ndarray, step_px: float = 2.0, max_steps: int = 2000,
              max_turn: float = math.pi) -> None:
    """Follow a curved blade from its measured tip to where the mask really ends.

    The arm's rays stop where a curved blade bends away from them, short of the real tip; the label
    convention (and the planner) want the hub-to-tip line. From the measured tip the blade is walked
    in steps of `step_px`: each step looks across the current direction (as wide as the blade there
    plus a margin) for mask pixels, re-centres on them, and turns with them; it ends where the slice
    is empty or turns sharply. No library offers this ridge walk on a binary mask; it is C++
    (src/detection/arm_measurement.cpp, rotor_completion.cpp) with the arm measurement. A walk that turns the hub-to-tip
    line by more than `max_turn` (rad) has left the blade (a short blade beside the tower, walked down
    the tower) and is not taken.
    """
    _arm_grouping.follow_tip(mask, arm, float(hub[0]), float(hub[1]), max_turn, step_px, max_steps)


def extend_tip_to_edges(arm: Arm, segments: np.ndarray, hub: np.ndarray) -> None:
    """Move the tip out to the farthest end of the blade's own edge segments along it.

    A thin tip's mask breaks up in image noise or against a cloud, and the traced tip falls 10-25 %
    short; the planner's rotor-yaw fit compares the blades' lengths, so one short blade turns the
    rotor plane the wrong way. The blade's edges, found along the whole blade, often reach the real
    tip. An edge reaching beyond 1.35 times the traced length is something else. (C++,
    src/detection/rotor_completion.cpp.)
    """
    _arm_grouping.extend_tip_to_edges(arm, np.asarray(segments, np.float64).reshape(-1, 4), float(hub[0]),
                                      float(hub[1]))
