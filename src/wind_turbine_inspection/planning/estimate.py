"""The turbine estimated from one detection: the paper's back-projection, made exact where it can be.

- The hub pixel (undistorted through the camera model) is back-projected into the map frame to the
  point of its ray that lies D horizontally from the takeoff spot (D is "the distance from the
  takeoff position to the hub"), or from the camera when no takeoff spot is given; so the camera's
  mounting offset and the drone's drift since takeoff do not bias the hub.
- The rotor plane is vertical. The paper lays it perpendicular to the horizontal line of sight to
  the hub (`rotor_plane: perpendicular`); a rotor yawed by psi away from the line of sight then
  puts the waypoint at radius r about r * sin psi off its blade (0.6 m at 10 deg for a 3.5 m tip).
  `rotor_plane: fit` finds the yaw instead: only the true plane makes the three back-projected
  blades evenly spaced and equally long (perspective tells psi from -psi), so the yaw minimising that
  mismatch (residuals in units of the detector's angle and length noise, Huber's loss) is taken; the
  paper's plane is kept unless the fit lowers the mismatch significantly. Perspective is weak (a
  10 deg yaw changes the lengths by about 6 % at 14 m, the detector's length error reaches 10-20 %
  on thin tips), so the fit is exact on exact lengths but not the default (docs/planning.md).
- The model carries how far the real rotor may face from the estimate (`facing_uncertainty`:
  `fitted_yaw_margin_deg` for a fitted plane, `rotor_yaw_margin_deg` for the paper's), and the
  pattern keeps its standoff for any rotor within it (plan.py).
- Each blade's image direction is carried into the plane exactly: the pixel along it is
  back-projected and intersected with the plane, so camera roll and pitch (an AR.Drone's tilt) and
  lens distortion do not bend the angles; the tip's intersection gives the blade length unless one
  is configured.
- Real rotors space their blades evenly, so one phase is fitted to all blades (their circular mean
  less i * 2 pi / n): three noisy angles give one better estimate.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Optional, Sequence, Tuple

import numpy as np

from wind_turbine_inspection.geometry import PinholeCamera, Transform, TurbineModel
from wind_turbine_inspection.planning.config import PlanningConfig

UP = np.array([0.0, 0.0, 1.0])


class ObservationError(ValueError):
    """The detection cannot give a turbine (too few blades, non-finite values, impossible geometry)."""


@dataclasses.dataclass(frozen=True)
class Observation:
    """What the planner needs of a detection: hub pixel, blade angles (image convention), lengths in px."""

    hub_uv: Tuple[float, float]
    blade_angles: Tuple[float, ...]  # rad, CCW from +u with v down
    blade_lengths_px: Tuple[float, ...] = ()

    def validate(self, n_blades: int = 3) -> None:
        if len(self.blade_angles) != n_blades:
            raise ObservationError(f"the detection has {len(self.blade_angles)} blades, the plan needs {n_blades}")
        values = [*self.hub_uv, *self.blade_angles, *self.blade_lengths_px]
        if not all(math.isfinite(v) for v in values):
            raise ObservationError("the detection holds NaN or infinite values")
        if self.blade_lengths_px and len(self.blade_lengths_px) != len(self.blade_angles):
            raise ObservationError("the detection has a different number of blade lengths and angles")


def _ray_plane(origin: np.ndarray, direction: np.ndarray, point: np.ndarray, normal: np.ndarray) -> np.ndarray:
    denominator = float(direction @ normal)
    if abs(denominator) < 1e-9:
        raise ObservationError("a blade's line of sight runs parallel to the rotor plane")
    t = float((point - origin) @ normal) / denominator
    if t <= 0:
        raise ObservationError("a blade's line of sight meets the rotor plane behind the camera")
    return origin + t * direction


def fit_phase(angles: Sequence[float], n_blades: int) -> float:
    """The phase of evenly spaced blades that best fits the measured angles (sorted ascending)."""
    spacing = 2.0 * math.pi / n_blades
    ordered = sorted(a % (2.0 * math.pi) for a in angles)
    # circular mean of the angles less their index spacing, on the n-fold circle
    z = sum(complex(math.cos(n_blades * (a - i * spacing)), math.sin(n_blades * (a - i * spacing)))
            for i, a in enumerate(ordered))
    base = math.atan2(z.imag, z.real) / n_blades
    # the member of the n-fold family nearest to the first measured blade
    candidates = [(base + k * spacing) % (2.0 * math.pi) for k in range(n_blades)]
    return min(candidates, key=lambda c: abs((c - ordered[0] + math.pi) % (2.0 * math.pi) - math.pi))


def _point_at_horizontal_distance(origin, direction, centre_xy, distance) -> np.ndarray:
    """The point origin + t * direction (t > 0) whose horizontal distance from centre_xy is `distance`."""
    o, d = origin[:2] - np.asarray(centre_xy, dtype=float), direction[:2]
    a, b, c = float(d @ d), 2.0 * float(o @ d), float(o @ o) - distance * distance
    disc = b * b - 4 * a * c
    if a < 1e-12 or disc < 0:
        raise ObservationError(f"the hub's line of sight never comes {distance:g} m from the takeoff spot")
    t = (-b + math.sqrt(disc)) / (2 * a)
    if t <= 0:
        raise ObservationError("the hub's line of sight points away from the turbine distance")
    return origin + t * direction


def _rotate_z(vector: np.ndarray, angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([c * vector[0] - s * vector[1], s * vector[0] + c * vector[1], vector[2]])


def _huber(r: np.ndarray, k: float = 2.0) -> float:
    """Sum of Huber's loss over normalised residuals: quadratic within k, linear beyond (one blade's
    badly measured angle or length must not decide the plane)."""
    a = np.abs(r)
    return float(np.sum(np.where(a <= k, a * a, 2.0 * k * a - k * k)))


def _fit_yaw(mismatch, limit: float, min_improvement: float) -> float:
    """The rotor yaw (from the line of sight) with the least mismatch: a 1 deg grid, then Brent within it.
    Keeps 0 (the paper's plane) unless the fit lowers the mismatch (a chi-square in the measurements'
    noise) by `min_improvement`, so noise does not tilt the plane."""
    from scipy.optimize import minimize_scalar

    grid = np.arange(-limit, limit + 1e-9, math.radians(1.0))
    costs = np.array([mismatch(g) for g in grid])
    best = float(grid[int(np.argmin(costs))])
    step = math.radians(1.0)
    refined = minimize_scalar(mismatch, bounds=(best - step, best + step), method="bounded",
                              options={"xatol": math.radians(0.02)})
    yaw = float(refined.x) if refined.fun <= costs.min() else best
    return yaw if mismatch(0.0) - mismatch(yaw) >= min_improvement else 0.0


def estimate_turbine(observation: Observation, camera: PinholeCamera, map_from_camera: Transform,
                     config: PlanningConfig, takeoff_xy: Optional[Sequence[float]] = None,
                     n_blades: int = 3) -> TurbineModel:
    """The turbine in the map frame; `takeoff_xy` is where the drone took off (map), D is measured from it."""
    observation.validate(n_blades)
    origin = np.asarray(map_from_camera.translation, dtype=float)
    hub_ray = map_from_camera.rotation.apply(camera.rays([observation.hub_uv])[0])
    centre = origin[:2] if takeoff_xy is None else takeoff_xy
    hub = _point_at_horizontal_distance(origin, hub_ray, centre, config.distance_to_hub)
    sight = hub - origin
    horizontal = np.array([sight[0], sight[1], 0.0])
    if np.linalg.norm(horizontal) < 1e-6:
        raise ObservationError("the hub is straight above or below the camera: no rotor plane can be laid")
    facing_sight = -horizontal / np.linalg.norm(horizontal)  # the paper's plane faces the drone

    # rays through a point of each blade (its tip where the length is known)
    rays, measured = [], []
    for i, image_angle in enumerate(observation.blade_angles):
        pixels = observation.blade_lengths_px[i] if observation.blade_lengths_px else 0.0
        step = pixels if pixels > 5.0 else 40.0  # a direction needs a few pixels even without a length
        tip_uv = (observation.hub_uv[0] + step * math.cos(image_angle),
                  observation.hub_uv[1] - step * math.sin(image_angle))  # v points down
        rays.append(map_from_camera.rotation.apply(camera.rays([tip_uv])[0]))
        measured.append(pixels > 5.0)

    def blades_in_plane(yaw: float):
        normal = _rotate_z(facing_sight, yaw)
        right = np.cross(-normal, UP)
        offsets = [_ray_plane(origin, ray, hub, normal) - hub for ray in rays]
        angles = [math.atan2(float(o @ UP), float(o @ right)) % (2.0 * math.pi) for o in offsets]
        lengths = [float(np.linalg.norm(o)) for o, known in zip(offsets, measured) if known]
        return normal, angles, lengths

    def residuals(yaw: float):
        """The blades' spacing and length residuals in a plane at `yaw`, in units of their noise."""
        _, angles, lengths = blades_in_plane(yaw)
        ordered = np.sort(angles)
        gaps = np.diff(np.append(ordered, ordered[0] + 2.0 * math.pi))
        gap_noise = math.sqrt(2.0) * math.radians(config.angle_noise_deg)  # a gap is two angles' difference
        spread = np.asarray(lengths) / np.mean(lengths) - 1.0 if len(lengths) == n_blades else np.zeros(0)
        return (gaps - 2.0 * math.pi / n_blades) / gap_noise, spread / config.length_noise

    def mismatch(yaw: float) -> float:
        try:
            spacing, length = residuals(yaw)
        except ObservationError:
            return math.inf
        prior = yaw / math.radians(config.rotor_yaw_prior_deg)  # rotors yawed far from the line of sight are rare
        return _huber(spacing) + config.length_weight * _huber(length) + prior * prior

    yaw = 0.0  # from the paper's plane; non-zero only when a fit is kept
    if config.rotor_plane == "fit":
        yaw = _fit_yaw(mismatch, math.radians(config.max_rotor_yaw_deg), config.fit_min_improvement)
        # the lengths are what tells the yaw: if they disagree with every plane (one blade's tip lost
        # or run on into clutter), they tell nothing, and the paper's plane is kept
        if yaw != 0.0 and float(np.sum(residuals(yaw)[1] ** 2)) > config.fit_max_length_chi2:
            yaw = 0.0
    uncertainty = math.radians(config.fitted_yaw_margin_deg if yaw != 0.0 else config.rotor_yaw_margin_deg)
    normal, angles, lengths = blades_in_plane(yaw)

    blade_length = config.blade_length or (float(np.median(lengths)) if lengths else 0.0)
    if not blade_length > 0.0:
        raise ObservationError("no blade length: the detection gives none and planning.blade_length is 0")
    return turbine_from_plane(hub, normal, angles, blade_length, config, uncertainty, n_blades)


def turbine_from_plane(hub: Sequence[float], normal: Sequence[float], blade_angles: Sequence[float],
                       blade_length: float, config: PlanningConfig, uncertainty: float,
                       n_blades: int = 3) -> TurbineModel:
    """The model of a rotor with its hub, plane (horizontal unit normal), blade angles (rad, in the
    plane) and length: the parts a detection does not measure in the configured proportions. Also
    what an InspectionPlan's fields (or a run folder's plan.yaml) give back as a model."""
    hub, normal = np.asarray(hub, dtype=float), np.asarray(normal, dtype=float)
    hub_height = float(hub[2] - config.ground_z)
    scale = blade_length
    nacelle_length = config.nacelle_length_ratio * scale
    hub_radius = config.hub_radius_ratio * scale
    overhang = nacelle_length / 2.0 + 0.8 * hub_radius  # as TurbineModel places the hub
    base = hub - normal * overhang
    base[2] = config.ground_z
    try:
        return TurbineModel(
            hub_height=hub_height, blade_length=blade_length, facing_yaw=math.atan2(normal[1], normal[0]),
            phase=fit_phase(blade_angles, n_blades), base=tuple(float(v) for v in base), n_blades=n_blades,
            blade_root_chord=config.root_chord_ratio * scale, blade_tip_chord=config.tip_chord_ratio * scale,
            hub_radius=hub_radius, nacelle_length=nacelle_length, nacelle_width=nacelle_length / 2.0,
            nacelle_height=nacelle_length / 2.0, tower_base_radius=config.tower_radius_ratio * scale,
            tower_top_radius=0.6 * config.tower_radius_ratio * scale, facing_uncertainty=uncertainty)
    except ValueError as err:
        raise ObservationError(f"the estimated turbine is impossible: {err}") from None
