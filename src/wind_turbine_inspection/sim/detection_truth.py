"""What a perfect detector would report for one camera pose: the ground truth the detector, the
planner and the mission are scored against.

Everything is in the *published* (distorted) image, through the one camera model
(`PinholeCamera.project`), so it matches the simulator's rendered frames pixel for pixel.
Blade angles follow the TurbineDetection convention: radians counter-clockwise from +u with v
pointing down (pi/2 points up in the image), in [0, 2 pi), measured from the projected hub to the
projected point at half the blade length.
"""

from __future__ import annotations

import dataclasses
import functools
import math
from typing import Sequence, Tuple

import cv2
import numpy as np

from wind_turbine_inspection.geometry import PinholeCamera, Transform, TurbineModel
from wind_turbine_inspection.sim.scenario import DefectConfig

_VIEW_MARGIN_PX = 2.0  # rotor_in_view: the hub and every tip this far inside the image border


# eq=False: the fields hold numpy arrays, which == cannot compare to a single truth value
@dataclasses.dataclass(frozen=True, eq=False)
class DefectView:
    index: int  # in the scenario's defect list
    blade: int
    kind: str
    uv: np.ndarray  # (2,) pixel of the defect's centre; NaN if behind the camera
    visible: bool  # its face turned to the camera, its centre in front of the camera and inside the image
    pixels_across: float  # its size (metres) seen in pixels at its place in the image; NaN if behind


@dataclasses.dataclass(frozen=True, eq=False)
class DetectionTruth:
    hub_uv: np.ndarray  # (2,), NaN if the hub is behind the camera
    blade_angles: Tuple[float, ...]  # rad, see the module docstring; NaN where not defined
    blade_lengths_px: Tuple[float, ...]  # hub pixel to projected tip
    tips_uv: np.ndarray  # n_blades x 2
    hub_in_view: bool  # in front of the camera and inside the image
    rotor_in_view: bool  # hub and all tips in front and inside the image, 2 px from its border
    distance_to_hub: float  # m, along the optical axis (negative: behind the camera)
    defects: Tuple[DefectView, ...] = ()


def defect_frame(turbine: TurbineModel, defect: DefectConfig):
    """(centre, along-blade unit axis, across-chord unit axis, chord) of a defect on its blade face.

    The centre lies on the blade plate's plane (`TurbineModel.blade_outline` sets it slightly in
    front of the rotor plane), `position` of the blade length from the hub centre and `offset` of
    the chord across the blade axis.
    """
    axis = turbine.blade_direction(defect.blade)
    across = np.cross(turbine.normal, axis)
    chord = float(turbine.blade_chord(defect.position))
    centre = (turbine.hub + axis * (defect.position * turbine.blade_length) + across * (defect.offset * chord)
              + turbine.normal * (0.1 * turbine.blade_root_chord))
    return centre, axis, across, chord


def detection_truth(turbine: TurbineModel, camera: PinholeCamera, world_from_camera: Transform,
                    defects: Sequence[DefectConfig] = ()) -> DetectionTruth:
    """The true hub pixel, blade angles and lengths, tips and defects seen from `world_from_camera`.

    `defects` are the scenario's (`scenario.turbine.defects`): TurbineModel does not carry them.
    """
    camera_from_world = _camera_from_world(world_from_camera)
    n = turbine.n_blades
    world_points = np.vstack([turbine.hub[None, :]]
                             + [turbine.blade_point(i, 0.5)[None, :] for i in range(n)]
                             + [turbine.blade_tip(i)[None, :] for i in range(n)])
    points = camera_from_world.apply(world_points)
    pixels, inside = _project(camera, points)
    hub_uv, mids, tips = pixels[0], pixels[1:1 + n], pixels[1 + n:]
    angles, lengths = [], []
    for i in range(n):
        du, dv = mids[i] - hub_uv
        angles.append(float(math.atan2(-dv, du) % (2.0 * math.pi)) if np.isfinite([du, dv]).all() else math.nan)
        length = float(np.linalg.norm(tips[i] - hub_uv))
        lengths.append(length if math.isfinite(length) else math.nan)
    hub_in_view = bool(inside[0])
    key = np.concatenate([[0], np.arange(1 + n, 1 + 2 * n)])
    margin_ok = camera.contains(pixels[key], margin=_VIEW_MARGIN_PX)
    rotor_in_view = bool(np.all(inside[key]) and np.all(margin_ok))
    views = tuple(_defect_view(turbine, camera, camera_from_world, world_from_camera, i, d)
                  for i, d in enumerate(defects))
    return DetectionTruth(hub_uv=hub_uv, blade_angles=tuple(angles), blade_lengths_px=tuple(lengths),
                          tips_uv=tips, hub_in_view=hub_in_view, rotor_in_view=rotor_in_view,
                          distance_to_hub=float(points[0, 2]), defects=views)


def _camera_from_world(world_from_camera: Transform) -> Transform:
    if not isinstance(world_from_camera, Transform):
        raise ValueError(f"world_from_camera must be a Transform, got {type(world_from_camera).__name__}")
    translation = np.asarray(world_from_camera.translation, dtype=float).reshape(-1)
    if translation.shape != (3,) or not np.all(np.isfinite(translation)):
        raise ValueError(f"camera pose has a non-finite or malformed translation: {translation.tolist()}")
    matrix = world_from_camera.rotation.as_matrix()
    if not np.all(np.isfinite(matrix)):
        raise ValueError("camera pose has a non-finite rotation")
    return world_from_camera.inverse()


def _defect_view(turbine: TurbineModel, camera: PinholeCamera, camera_from_world: Transform,
                 world_from_camera: Transform, index: int, defect: DefectConfig) -> DefectView:
    centre, axis, across, _ = defect_frame(turbine, defect)
    half = defect.size / 2.0
    world_points = np.vstack([centre, centre - axis * half, centre + axis * half, centre - across * half,
                              centre + across * half])
    pixels, inside = _project(camera, camera_from_world.apply(world_points))
    normal = turbine.normal if defect.face == "front" else -turbine.normal
    facing = float((np.asarray(world_from_camera.translation, dtype=float) - centre) @ normal) > 0.0
    extents = [np.linalg.norm(pixels[2] - pixels[1]), np.linalg.norm(pixels[4] - pixels[3])]
    across_px = float(np.max(extents)) if np.all(np.isfinite(extents)) else math.nan
    return DefectView(index=index, blade=defect.blade, kind=defect.kind, uv=pixels[0],
                      visible=bool(facing and inside[0]), pixels_across=across_px)


def _project(camera: PinholeCamera, points: np.ndarray):
    """(pixels, inside): camera.project, and whether each point really shows in the image.

    A polynomial lens model folds back far outside its calibrated field, so a point well outside
    the view can project inside the image; a point counts as inside only if its normalised
    coordinates also lie within those of the image border.
    """
    pixels = camera.project(points)
    front = points[:, 2] > 1e-9
    with np.errstate(divide="ignore", invalid="ignore"):
        normalised = points[:, :2] / points[:, 2:3]
    lo, hi = _normalised_bounds(camera)
    within = front & np.all((normalised >= lo) & (normalised <= hi), axis=1)
    return pixels, within & camera.contains(pixels)


@functools.lru_cache(maxsize=16)
def _normalised_bounds(camera: PinholeCamera) -> Tuple[np.ndarray, np.ndarray]:
    """Bounding box (with 5 % slack) of the normalised coordinates seen along the image border."""
    w, h = camera.width, camera.height
    u = np.arange(-0.5, w, 1.0)
    v = np.arange(-0.5, h, 1.0)
    border = np.vstack([np.column_stack([u, np.full_like(u, -0.5)]), np.column_stack([u, np.full_like(u, h - 0.5)]),
                        np.column_stack([np.full_like(v, -0.5), v]), np.column_stack([np.full_like(v, w - 0.5), v])])
    criteria = (cv2.TERM_CRITERIA_COUNT | cv2.TERM_CRITERIA_EPS, 200, 1e-12)
    normalised = cv2.undistortPointsIter(border.reshape(-1, 1, 2), camera.K, camera.D, None, None,
                                         criteria).reshape(-1, 2)
    lo, hi = normalised.min(axis=0), normalised.max(axis=0)
    slack = 0.05 * (hi - lo)
    return lo - slack, hi + slack
