"""The rotor plane measured in flight from close views: at the hub waypoint, below and above it.

Why. One far view cannot tell which way the rotor faces (planning.md: the paper's plane errs by
the rotor's yaw from the line of sight, 8 deg median and up to 22 deg on the random scenarios, and
the lengths' perspective is too weak to fit it), so the first plan stands every point r across the
rotor r sin(15 deg) farther off: a random seed yawed 18 deg passed 2.65 m from a tip, and on
paper_sim (no yaw) the tips' photos lost their smallest defect to the extra metre. From the hub
waypoint the blades are 3-4 m away: views 0.8 m below and above it see a blade's axis from places
10-25 deg apart, and the planes through each camera centre and that axis's image line meet in the
axis itself (`axis_from_planes`). The rotor normal is the horizontal direction most perpendicular
to the measured axes (a least-squares fit weighted by how well each axis was triangulated).

A blade's line counts when its silhouette's middles lie on it within `max_line_rms_px`. Checks
before a measurement is used (`RotorPlaneMeasurementConfig`, planning.yaml's
`rotor_plane_measurement`): at least `min_blades` axes, each seen in two views or more and
triangulated from planes at least `min_plane_angle_deg` apart; every axis within
`max_residual_deg` of the fitted plane and within `max_in_plane_error_deg` of its predicted
direction; the yaw change within `max_yaw_change_deg`. A single axis fixes the vertical plane
through it but is not checked against another, so it must be well conditioned (the sines of its
lean from vertical and of its planes' angle, multiplied, `single_axis_min_strength` or more), and
the re-planned pattern keeps a wider doubt about it (refinement.py). The blade that
points at the tower (its silhouette merges with it) is not measured. A measurement that fails a
check says why and leaves the plan as it is; bench/rotor_plane_closeup.py measures how often that
happens and how far off the ones that pass are (docs/benchmarks.md).

A view whose camera was tilted more than `max_view_tilt_deg` from level is left out (tilted views
agree less, and with the pose errors some were taken several degrees off in the bench). In
flight: the plan's VIEW waypoints (plan.py), the planner's /planner/refine_rotor_plane service,
`continued_plan` (docs/planning.md).
"""

from __future__ import annotations

import dataclasses
import math
from typing import List, Optional, Sequence, Tuple

import numpy as np

from wind_turbine_inspection.detection.blade_axes import AxisPrediction, ImageLine, close_mask, measure_axis
from wind_turbine_inspection.geometry import PinholeCamera, Transform, TurbineModel, wrap_angle
from wind_turbine_inspection.planning.config import RotorPlaneMeasurementConfig

UP = np.array([0.0, 0.0, 1.0])


@dataclasses.dataclass(frozen=True)
class CloseView:
    camera_pose: Transform  # map <- camera optical frame
    mask: np.ndarray  # the turbine's segmentation of the image (uint8, 0 / 255)


@dataclasses.dataclass(frozen=True)
class RotorPlaneMeasurement:
    ok: bool
    reason: str  # why not, or a summary
    normal: Optional[np.ndarray] = None  # horizontal unit vector, rotor -> drone side (map)
    yaw_change: float = 0.0  # rad, measured facing - the model's
    blades: Tuple[int, ...] = ()  # the blades measured
    residual_deg: float = math.nan  # the largest axis's angle out of the fitted plane
    strength: float = math.nan  # how well the axes fix the yaw (yaw_strength): its error goes as 1 / it


def predict_axes(turbine: TurbineModel, camera: PinholeCamera, camera_pose: Transform,
                 tower_exclusion_deg: float) -> List[Optional[AxisPrediction]]:
    """Where each blade's axis should appear in the view, by the model; None for a blade out of
    view, behind the camera, or pointing at the tower."""
    to_camera = camera_pose.inverse()
    hub_c = to_camera.apply(turbine.hub)
    if hub_c[2] <= 0.1:
        return [None] * turbine.n_blades
    hub_uv = camera.project(hub_c[None, :])[0]
    below = camera.project(to_camera.apply(turbine.hub - UP * turbine.hub_radius * 4.0)[None, :])[0]
    tower_angle = math.atan2(-(below[1] - hub_uv[1]), below[0] - hub_uv[0])
    out: List[Optional[AxisPrediction]] = []
    root = 1.1 * turbine.hub_radius / turbine.blade_length  # where the blade clears the spinner
    for i in range(turbine.n_blades):
        start_c = to_camera.apply(turbine.blade_point(i, root))
        far_c = to_camera.apply(turbine.blade_point(i, 0.5))
        start, far = camera.project(np.array([start_c, far_c]))
        if not (np.all(np.isfinite(start)) and np.all(np.isfinite(far)) and np.all(np.isfinite(hub_uv))):
            out.append(None)
            continue
        angle = math.atan2(-(far[1] - hub_uv[1]), far[0] - hub_uv[0])
        off_tower = abs(wrap_angle(angle - tower_angle))
        inside = 0 <= start[0] < camera.width and 0 <= start[1] < camera.height
        if off_tower < math.radians(tower_exclusion_deg) or not inside:
            out.append(None)
            continue
        out.append(AxisPrediction((float(hub_uv[0]), float(hub_uv[1])), angle, float(np.hypot(*(start - hub_uv))),
                                  float(turbine.blade_chord(root)) * camera.fx / start_c[2],
                                  float(np.hypot(*(far - hub_uv))),
                                  float(turbine.blade_chord(0.5)) * camera.fx / max(0.1, far_c[2])))
    return out


def camera_tilt(camera_pose: Transform) -> float:
    """How far (rad) the optical frame is tilted from a level camera looking horizontally: the angle
    between its y axis (image down) and gravity. Both drones mount their camera level, looking ahead."""
    down = camera_pose.rotation.apply([0.0, 1.0, 0.0])
    return math.acos(float(np.clip(-down @ UP, -1.0, 1.0)))


def view_plane(camera: PinholeCamera, camera_pose: Transform, line: ImageLine) -> np.ndarray:
    """Unit normal (map) of the plane through the camera centre and the image line."""
    p = np.asarray(line.point_uv, dtype=float)
    q = p + 80.0 * np.array([math.cos(line.angle), -math.sin(line.angle)])
    rays = camera_pose.rotation.apply(camera.rays(np.array([p, q])))
    normal = np.cross(rays[0], rays[1])
    return normal / np.linalg.norm(normal)


def axis_from_planes(normals: np.ndarray) -> Tuple[np.ndarray, float]:
    """The line common to planes through camera centres (their unit normals, N x 2+): the direction
    most perpendicular to every normal, and the sine of the planes' spread (0: they coincide and
    the line is unknown; two planes: the sine of their angle)."""
    values, vectors = np.linalg.eigh(np.asarray(normals, dtype=float).T @ np.asarray(normals, dtype=float))
    # eigenvalues ascending: the line's direction has the least (0 when the planes meet exactly); for
    # two planes at angle a the others are 1 -+ cos a, and 2 sqrt(l1 l2) / (l1 + l2) = sin a
    low, high = max(0.0, float(values[1])), max(0.0, float(values[2]))
    spread = 2.0 * math.sqrt(low * high) / max(1e-12, low + high)
    return vectors[:, 0], min(1.0, spread)


def heading_change(a: np.ndarray, b: np.ndarray) -> float:
    """The angle (rad, counter-clockwise seen from above) that turns horizontal direction a into b."""
    return math.atan2(float(np.cross(a, b)[2]), float(np.dot(a, b)))


def yaw_strength(directions: np.ndarray, plane_sines: np.ndarray) -> float:
    """How well axes fix the rotor's yaw: sqrt(sum sin^2(lean_i) sin^2(planes' angle_i)). An axis's
    error out of the rotor plane goes as 1 / sin(its planes' angle), and turns the yaw the more the
    more it leans from vertical (a vertical axis lies in every vertical plane), so the fitted yaw's
    standard error is the lines' own over this (one axis: the single-axis strength)."""
    d = np.asarray(directions, dtype=float)
    lean_sines = np.sqrt(np.clip(1.0 - (d @ UP) ** 2, 0.0, 1.0))
    return float(np.sqrt(np.sum((lean_sines * np.asarray(plane_sines, dtype=float)) ** 2)))


def horizontal_normal(directions: np.ndarray, weights: np.ndarray, near: np.ndarray) -> np.ndarray:
    """The horizontal unit vector minimising sum w (n . d)^2 over the axes' directions, on `near`'s side."""
    d = np.asarray(directions, dtype=float)[:, :2] * np.asarray(weights, dtype=float)[:, None]  # w^2: inverse variance
    _, vectors = np.linalg.eigh(d.T @ d)
    n = np.array([vectors[0, 0], vectors[1, 0], 0.0])
    return n if n @ near >= 0 else -n


def lines_in_view(turbine: TurbineModel, camera: PinholeCamera, view: CloseView,
                  config: RotorPlaneMeasurementConfig) -> Tuple[List[Optional[AxisPrediction]],
                                                                List[Optional[ImageLine]]]:
    """Per blade, where the model predicts its axis in the view and the line found near it (None:
    not predicted, or no line), before the lines' rms is checked."""
    mask = close_mask(view.mask, config.close_px)
    predictions = predict_axes(turbine, camera, view.camera_pose, config.tower_exclusion_deg)
    return predictions, [None if p is None else measure_axis(mask, p, config.step_px, config.min_samples,
                                                             width_tolerance=config.width_tolerance)
                         for p in predictions]


def line_counts(line: Optional[ImageLine], config: RotorPlaneMeasurementConfig) -> bool:
    """Whether a view's line of a blade is straight enough to triangulate from."""
    return line is not None and line.rms_px <= config.max_line_rms_px


def measure_rotor_plane(turbine: TurbineModel, camera: PinholeCamera, views: Sequence[CloseView],
                        config: RotorPlaneMeasurementConfig) -> RotorPlaneMeasurement:
    """The rotor plane from two close views of the modelled turbine (see the module's docstring)."""
    level = [v for v in views if camera_tilt(v.camera_pose) <= math.radians(config.max_view_tilt_deg)]
    if len(level) < len(views) and len(level) < 2:
        return RotorPlaneMeasurement(False, f"{len(views) - len(level)} of {len(views)} views from a camera tilted "
                                            f"more than {config.max_view_tilt_deg:g} deg")
    views = level
    if len(views) < 2:
        return RotorPlaneMeasurement(False, f"needs two views or more, got {len(views)}")
    lines = []
    for view in views:
        if view.mask.shape[:2] != (camera.height, camera.width):
            return RotorPlaneMeasurement(False, f"a mask of {view.mask.shape[1]} x {view.mask.shape[0]} for a "
                                                f"{camera.width} x {camera.height} camera")
        _, seen = lines_in_view(turbine, camera, view, config)
        lines.append([line if line_counts(line, config) else None for line in seen])
    directions, weights, blades = [], [], []
    min_sin = math.sin(math.radians(config.min_plane_angle_deg))
    for i in range(turbine.n_blades):
        planes = [view_plane(camera, view.camera_pose, seen[i]) for view, seen in zip(views, lines)
                  if seen[i] is not None]
        if len(planes) < 2:
            continue
        axis, strength = axis_from_planes(np.array(planes))
        if strength < min_sin:
            continue
        if axis @ turbine.blade_direction(i) < 0:
            axis = -axis
        directions.append(axis)
        weights.append(strength)  # the sine of the planes' angle: the axis's error goes as its inverse
        blades.append(i)
    if len(blades) < config.min_blades:
        return RotorPlaneMeasurement(False, f"{len(blades)} blade axes triangulated, {config.min_blades} needed",
                                     blades=tuple(blades))
    directions, weights = np.array(directions), np.array(weights)
    strength = yaw_strength(directions, weights)  # weights: the sines of the planes' angles
    if len(blades) == 1:
        lean = math.acos(min(1.0, abs(float(directions[0] @ UP))))
        if strength < config.single_axis_min_strength:
            return RotorPlaneMeasurement(False, f"one blade axis, {math.degrees(lean):.0f} deg from vertical and "
                                                f"from planes {math.degrees(math.asin(weights[0])):.0f} deg apart: "
                                                f"strength {strength:.2f}, a single one needs "
                                                f"{config.single_axis_min_strength:g}", blades=tuple(blades),
                                         strength=strength)
    normal = horizontal_normal(directions, weights, turbine.normal)
    residual = float(np.degrees(np.max(np.abs(np.arcsin(np.clip(directions @ normal, -1.0, 1.0))))))
    yaw_change = heading_change(turbine.normal, normal)
    summary = (f"yaw {math.degrees(yaw_change):+.1f} deg from {len(blades)} blades (residual {residual:.1f} deg, "
               f"strength {strength:.2f})")
    if residual > config.max_residual_deg:
        return RotorPlaneMeasurement(False, f"the axes are not coplanar: {summary}", blades=tuple(blades),
                                     residual_deg=residual, strength=strength)
    if abs(math.degrees(yaw_change)) > config.max_yaw_change_deg:
        return RotorPlaneMeasurement(False, f"implausible: {summary}", blades=tuple(blades), residual_deg=residual,
                                     strength=strength)
    right = np.cross(-normal, UP)
    for i, axis in zip(blades, directions):
        measured = math.atan2(float(axis @ UP), float(axis @ right))
        expected = turbine.blade_angles[i]
        error = abs(wrap_angle(measured - expected))
        if error > math.radians(config.max_in_plane_error_deg):
            return RotorPlaneMeasurement(False, f"blade {i} measured {math.degrees(error):.1f} deg from its "
                                                f"predicted direction: {summary}", blades=tuple(blades),
                                         residual_deg=residual, strength=strength)
    return RotorPlaneMeasurement(True, summary, normal, yaw_change, tuple(blades), residual, strength)


def facing(turbine: TurbineModel, normal: np.ndarray, uncertainty: float) -> TurbineModel:
    """The turbine turned about its hub's vertical to face `normal`, with that doubt (rad); the hub,
    the blades' angles in the rotor plane and every size stay."""
    normal = np.asarray(normal, dtype=float)
    yaw = math.atan2(normal[1], normal[0])
    turned = dataclasses.replace(turbine, facing_yaw=yaw, facing_uncertainty=float(uncertainty))
    shift = turbine.hub - turned.hub
    base = np.asarray(turned.base, dtype=float) + shift
    return dataclasses.replace(turned, base=tuple(float(v) for v in base))
