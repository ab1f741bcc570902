"""The rotor plane from close views (planning/rotor_plane.py) and a blade's axis in one
(detection/blade_axes.py): drawn masks of known geometry, a simulator view, and bad input."""

import dataclasses
import math

import cv2
import numpy as np
import pytest

from wind_turbine_inspection.detection.blade_axes import AxisPrediction, measure_axis
from wind_turbine_inspection.drones import load_adapter
from wind_turbine_inspection.geometry import PinholeCamera, Transform, TurbineModel
from wind_turbine_inspection.planning import WaypointKind, plan_inspection
from wind_turbine_inspection.planning.config import PlanningConfig, RotorPlaneMeasurementConfig
from wind_turbine_inspection.planning.refinement import refine_plan
from wind_turbine_inspection.planning.rotor_plane import (
    CloseView,
    axis_from_planes,
    camera_tilt,
    facing,
    measure_rotor_plane,
    predict_axes,
    yaw_strength,
)
from wind_turbine_inspection.schema import ConfigError, from_mapping

CONFIG = RotorPlaneMeasurementConfig()


def band_mask(origin, angle, start, widths, shape=(480, 856)):
    """A tapering band from `origin` along `angle` (rad, v down), `widths` (px) at its start and 400 px on."""
    mask = np.zeros(shape, np.uint8)
    along = np.array([math.cos(angle), -math.sin(angle)])
    across = np.array([along[1], -along[0]])
    a, b = np.asarray(origin) + start * along, np.asarray(origin) + (start + 400) * along
    corners = [a + across * widths[0] / 2, b + across * widths[1] / 2, b - across * widths[1] / 2,
               a - across * widths[0] / 2]
    cv2.fillPoly(mask, [np.round(corners).astype(np.int32)], 255)
    return mask


def angle_error_deg(a, b):
    return abs(math.degrees((a - b + math.pi) % (2 * math.pi) - math.pi))


def test_a_bands_axis_is_found_from_an_offset_prediction():
    origin, angle = (400.0, 250.0), math.radians(200.0)
    mask = band_mask(origin, angle, 40, (60, 30))
    cv2.circle(mask, (400, 250), 45, 255, -1)  # the spinner
    guess = AxisPrediction((origin[0] + 4.0, origin[1] - 5.0), angle + math.radians(3.0), 50.0, 55.0, 400.0, 35.0)
    line = measure_axis(mask, guess)
    assert line is not None and line.samples >= 50
    assert angle_error_deg(line.angle, angle) < 0.3
    # the measured line passes through the true origin (the band's axis does)
    direction = np.array([math.cos(line.angle), -math.sin(line.angle)])
    offset = (np.asarray(origin) - np.asarray(line.point_uv)) @ np.array([direction[1], -direction[0]])
    assert abs(offset) < 1.0


def test_a_run_much_wider_than_the_blade_is_not_taken_for_it():
    """The nacelle or the tower merged with the blade: a run of 3 x the expected width gives nothing."""
    origin, angle = (400.0, 250.0), math.radians(-20.0)
    mask = band_mask(origin, angle, 40, (150, 150))
    assert measure_axis(mask, AxisPrediction(origin, angle, 50.0, 50.0, 400.0, 50.0)) is None


def test_no_mask_no_axis_and_bad_masks_are_refused():
    prediction = AxisPrediction((400.0, 250.0), 0.3, 50.0, 40.0, 400.0, 20.0)
    assert measure_axis(np.zeros((480, 856), np.uint8), prediction) is None
    assert measure_axis(np.zeros((480, 856), np.uint8), dataclasses.replace(prediction, angle=math.nan)) is None
    with pytest.raises(ValueError):
        measure_axis(np.zeros((480, 856, 3), np.uint8), prediction)


def test_two_planes_meet_in_their_common_line():
    line = np.array([1.0, 2.0, 0.5]) / np.linalg.norm([1.0, 2.0, 0.5])
    a = np.cross(line, [0.0, 0.0, 1.0])
    a /= np.linalg.norm(a)
    b = math.cos(0.2) * a + math.sin(0.2) * np.cross(line, a)  # turned 0.2 rad about the line
    direction, spread = axis_from_planes(np.array([a, b]))
    assert abs(abs(direction @ line) - 1.0) < 1e-9
    assert spread == pytest.approx(math.sin(0.2), rel=1e-6)


def test_the_yaw_strength_adds_leaning_well_triangulated_axes():
    assert yaw_strength(np.array([[0.0, 0.0, 1.0]]), np.array([0.9])) == pytest.approx(0.0)  # vertical: no yaw
    assert yaw_strength(np.array([[1.0, 0.0, 0.0]]), np.array([0.3])) == pytest.approx(0.3)
    leaning = [math.sin(0.5), 0.0, math.cos(0.5)]
    assert yaw_strength(np.array([leaning]), np.array([0.2])) == pytest.approx(math.sin(0.5) * 0.2)
    assert yaw_strength(np.array([[1.0, 0.0, 0.0], leaning]), np.array([0.3, 0.2])) == pytest.approx(
        math.hypot(0.3, math.sin(0.5) * 0.2))


CAMERA = load_adapter("bebop2").default_camera()
MOUNT = load_adapter("bebop2").camera_mount()


def model(yaw_deg=0.0, phase_deg=90.0):
    return TurbineModel(hub_height=8.0, blade_length=4.5, facing_yaw=math.radians(180.0 + yaw_deg),
                        phase=math.radians(phase_deg), base=(0.0, 0.0, 0.0), blade_root_chord=0.65,
                        blade_tip_chord=0.2, hub_radius=0.45, nacelle_length=2.0, tower_base_radius=0.45,
                        tower_top_radius=0.28)


def drawn_view(turbine: TurbineModel, camera_pose: Transform, camera: PinholeCamera = CAMERA,
               blades=None) -> np.ndarray:
    """The turbine's silhouette as the camera sees it: the blades' outlines (`blades`: only these) and
    the spinner, filled."""
    mask = np.zeros((camera.height, camera.width), np.uint8)
    to_camera = camera_pose.inverse()
    for i in range(turbine.n_blades) if blades is None else blades:
        pixels = camera.project(to_camera.apply(turbine.blade_outline(i, samples=12)))
        if np.all(np.isfinite(pixels)):
            cv2.fillPoly(mask, [np.round(pixels).astype(np.int32)], 255)
    hub = to_camera.apply(turbine.hub)
    centre = camera.project(hub[None, :])[0]
    cv2.circle(mask, tuple(int(round(v)) for v in centre), int(turbine.hub_radius * camera.fx / hub[2]), 255, -1)
    return mask


def views_around_hub_point(planned: TurbineModel, truth: TurbineModel, standoff=3.5, blades=None, at=CONFIG.views):
    point = planned.hub + planned.normal * standoff
    yaw = math.atan2(-planned.normal[1], -planned.normal[0])
    views = []
    for right, up in at:
        body = Transform.from_xyz_yaw(point + planned.right * right + np.array([0.0, 0.0, up]), yaw)
        pose = body @ MOUNT
        views.append(CloseView(pose, drawn_view(truth, pose, blades=blades)))
    return views


@pytest.mark.parametrize("yaw_deg,phase_deg", [(15.0, 90.0), (-18.0, 90.0), (10.0, 30.0), (-12.0, 60.0)])
def test_a_rotor_yawed_from_the_plans_plane_is_measured(yaw_deg, phase_deg):
    planned = model(0.0, phase_deg)
    truth = facing(planned, model(yaw_deg).normal, 0.0)  # the same hub, turned
    result = measure_rotor_plane(planned, CAMERA, views_around_hub_point(planned, truth), CONFIG)
    assert result.ok, result.reason
    assert len(result.blades) >= 2
    assert math.degrees(result.yaw_change) == pytest.approx(yaw_deg, abs=1.0)
    assert result.strength > 0.1 and f"strength {result.strength:.2f}" in result.reason
    assert abs(result.normal[2]) < 1e-12 and np.linalg.norm(result.normal) == pytest.approx(1.0)


def test_the_plans_own_plane_measures_no_change():
    planned = model(0.0, 90.0)
    result = measure_rotor_plane(planned, CAMERA, views_around_hub_point(planned, planned), CONFIG)
    assert result.ok, result.reason
    assert abs(math.degrees(result.yaw_change)) < 0.5


def test_the_blade_that_points_at_the_tower_is_not_measured():
    planned = model(0.0, 270.0)  # blade 0 straight down, along the tower
    pose = Transform.from_xyz_yaw(planned.hub + planned.normal * 3.5, math.pi + planned.facing_yaw) @ MOUNT
    predictions = predict_axes(planned, CAMERA, pose, CONFIG.tower_exclusion_deg)
    assert predictions[0] is None and predictions[1] is not None and predictions[2] is not None


def test_what_cannot_be_measured_says_why():
    planned = model()
    views = views_around_hub_point(planned, planned)
    one = measure_rotor_plane(planned, CAMERA, views[:1], CONFIG)
    assert not one.ok and "two views" in one.reason
    empty = [dataclasses.replace(v, mask=np.zeros_like(v.mask)) for v in views]
    nothing = measure_rotor_plane(planned, CAMERA, empty, CONFIG)
    assert not nothing.ok and "0 blade axes" in nothing.reason and nothing.normal is None
    small = [dataclasses.replace(v, mask=np.zeros((10, 10), np.uint8)) for v in views]
    wrong = measure_rotor_plane(planned, CAMERA, small, CONFIG)
    assert not wrong.ok and "10 x 10" in wrong.reason


def test_axes_that_disagree_are_not_used():
    """The second view's rotor turned 8 deg in its plane (a view of another moment, or a pose that
    is wrong): the axes triangulated leave the plane, and the measurement is refused."""
    planned = model(0.0, 90.0)
    views = views_around_hub_point(planned, planned)
    turned = views_around_hub_point(planned, dataclasses.replace(planned, phase=planned.phase + math.radians(8.0)))
    result = measure_rotor_plane(planned, CAMERA, [views[0], turned[1]], CONFIG)
    assert not result.ok and result.normal is None, result.reason


def test_views_from_a_tilted_camera_are_left_out():
    """A view whose camera rolled 3 deg (an AR.Drone's in a gust) is not used: with the upper view
    tilted the hub's and the lower one still measure; with two tilted the measurement is refused."""
    planned = model(0.0, 90.0)
    truth = facing(planned, model(12.0).normal, 0.0)
    views = views_around_hub_point(planned, truth)
    assert camera_tilt(views[0].camera_pose) == pytest.approx(0.0, abs=1e-9)
    rolled = Transform.from_xyz_rpy([0.0, 0.0, 0.0], [0.0, 0.0, math.radians(3.0)])  # about the optical axis
    tilted = [dataclasses.replace(v, camera_pose=v.camera_pose @ rolled) for v in views]
    assert math.degrees(camera_tilt(tilted[0].camera_pose)) == pytest.approx(3.0, abs=1e-6)
    pitched = views[0].camera_pose @ Transform.from_xyz_rpy([0.0, 0.0, 0.0], [math.radians(-2.0), 0.0, 0.0])
    assert math.degrees(camera_tilt(pitched)) == pytest.approx(2.0, abs=1e-6)
    two_level = measure_rotor_plane(planned, CAMERA, [views[0], views[1], tilted[2]], CONFIG)
    assert two_level.ok and math.degrees(two_level.yaw_change) == pytest.approx(12.0, abs=1.0), two_level.reason
    one_level = measure_rotor_plane(planned, CAMERA, [views[0], tilted[1], tilted[2]], CONFIG)
    assert not one_level.ok and "2 of 3 views from a camera tilted more than 1.5 deg" in one_level.reason


def test_facing_turns_the_rotor_about_its_hub():
    planned = model(0.0, 40.0)
    turned = facing(planned, model(20.0).normal, math.radians(5.0))
    assert np.allclose(turned.hub, planned.hub)
    assert angle_error_deg(turned.facing_yaw, planned.facing_yaw + math.radians(20.0)) < 1e-9
    assert turned.facing_uncertainty == pytest.approx(math.radians(5.0))
    assert turned.blade_angles == planned.blade_angles and turned.blade_length == planned.blade_length


def test_a_simulator_view_of_paper_sim_measures_its_square_rotor():
    """The renderer's views (shading, clouds, grass) segmented as the detector does: paper_sim's
    rotor faces the takeoff spot, and the measured normal says so within a degree."""
    from wind_turbine_inspection.detection import load_detector_config
    from wind_turbine_inspection.detection.segmentation import segment
    from wind_turbine_inspection.sim.render import SceneRenderer
    from wind_turbine_inspection.sim.scenario import load_scenario
    from wind_turbine_inspection.sim.world import build_world

    scenario = load_scenario("paper_sim")
    world = build_world(scenario)
    planned = dataclasses.replace(world.turbine, facing_yaw=world.turbine.facing_yaw + math.radians(6.0))
    planned = facing(world.turbine, planned.normal, 0.0)  # the plan 6 deg off, about the true hub
    renderer = SceneRenderer(scenario, CAMERA, world)
    segmentation = load_detector_config("sim").segmentation
    point = planned.hub + planned.normal * 3.6
    yaw = math.atan2(-planned.normal[1], -planned.normal[0])
    views = []
    for right, up in CONFIG.views:
        pose = Transform.from_xyz_yaw(point + planned.right * right + np.array([0.0, 0.0, up]), yaw) @ MOUNT
        views.append(CloseView(pose, segment(renderer.render(pose, time_s=0.0, frame_index=0), segmentation)))
    result = measure_rotor_plane(planned, CAMERA, views, CONFIG)
    assert result.ok, result.reason
    assert math.degrees(result.yaw_change) == pytest.approx(-6.0, abs=1.0)


def test_the_measurements_settings_are_checked():
    with pytest.raises(ConfigError, match="views"):
        from_mapping(PlanningConfig, {"rotor_plane_measurement": {"views": [[0.0, 0.5]]}})
    with pytest.raises(ConfigError, match="views"):
        from_mapping(PlanningConfig, {"rotor_plane_measurement": {"views": [[0.0, 0.1], [0.0, 0.2]]}})
    with pytest.raises(ConfigError, match="width_tolerance"):
        from_mapping(PlanningConfig, {"rotor_plane_measurement": {"width_tolerance": 0.9}})
    config = from_mapping(PlanningConfig, {"rotor_plane_measurement": {"views": [[0.0, -1.0], [0.0, 1.0]]}})
    assert config.rotor_plane_measurement.views == ((0.0, -1.0), (0.0, 1.0))


def test_a_refined_plan_faces_the_measured_rotor_and_keeps_its_standoff():
    """planning/refinement.py: the first plan faces the line of sight, the rotor is yawed 14 deg. From
    the close views the refined plan keeps the hub and views flown, turns the blades' points to the
    measured plane with its 5 deg doubt, and every blade point keeps the standoff from the true rotor."""
    planned = model(0.0, 90.0)
    truth = facing(planned, model(14.0).normal, 0.0)
    config = PlanningConfig()
    home = tuple(planned.hub + planned.normal * 10.0)
    first = plan_inspection(planned, config, home=home)
    resume = 1 + len(config.rotor_plane_measurement.views)
    start = first.waypoints[resume - 1].position
    result = refine_plan(first, config, home, CAMERA, views_around_hub_point(planned, truth), resume, start)
    assert result.ok, result.message
    # within the doubt the refined plan keeps (this drawing: 12.9 deg)
    assert math.degrees(result.measurement.yaw_change) == pytest.approx(14.0, abs=2.0)
    assert result.plan.waypoints[:resume] == first.waypoints[:resume]
    assert math.degrees(result.plan.turbine.facing_uncertainty) == pytest.approx(
        config.rotor_plane_measurement.measured_yaw_margin_deg)
    blade_points = np.array([w.position for w in result.plan.waypoints[resume:]
                             if w.kind in (WaypointKind.BLADE_MID, WaypointKind.BLADE_TIP)])
    assert len(blade_points) == 6
    assert np.min(truth.distance(blade_points)) >= config.standoff - 0.05
    assert "waypoints re-planned from waypoint 4" in result.message


def test_a_refinement_that_cannot_be_used_says_why_and_gives_no_plan():
    planned = model(0.0, 90.0)
    config = PlanningConfig()
    home = tuple(planned.hub + planned.normal * 10.0)
    first = plan_inspection(planned, config, home=home)
    views = views_around_hub_point(planned, planned)
    blank = [dataclasses.replace(v, mask=np.zeros_like(v.mask)) for v in views]
    start = first.waypoints[3].position
    not_seen = refine_plan(first, config, home, CAMERA, blank, 4, start)
    assert not not_seen.ok and not_seen.plan is None and "rotor plane not measured: 0 blade axes" in not_seen.message
    beyond = refine_plan(first, config, home, CAMERA, views, len(first.waypoints) + 1, start)
    assert not beyond.ok and "resume index" in beyond.message
    # measured, but the drone stands behind the rotor: the leg to the first blade point crosses it
    behind = tuple(planned.hub - planned.normal * 4.0)
    crossing = refine_plan(first, config, home, CAMERA, views, 4, behind)
    assert not crossing.ok and crossing.plan is None and "re-planned waypoint 4 is refused" in crossing.message


def test_one_leaning_axis_fixes_the_vertical_rotor_plane_a_vertical_one_does_not():
    """Only one blade in view (the others lost to the frame's edges or the tower). By default two
    axes are needed; with `min_blades: 1` an axis leaning from vertical fixes the vertical plane
    through it, and a near-vertical one cannot tell the yaw."""
    planned = model(0.0, 90.0)  # blade 0 straight up, blades 1 and 2 at 210 and 330 deg
    truth = facing(planned, model(12.0).normal, 0.0)
    by_default = measure_rotor_plane(planned, CAMERA, views_around_hub_point(planned, truth, blades=[2]), CONFIG)
    assert not by_default.ok and "1 blade axes triangulated, 2 needed" in by_default.reason
    one = dataclasses.replace(CONFIG, min_blades=1)
    leaning = measure_rotor_plane(planned, CAMERA, views_around_hub_point(planned, truth, blades=[2]), one)
    assert leaning.ok and leaning.blades == (2,), leaning.reason
    assert math.degrees(leaning.yaw_change) == pytest.approx(12.0, abs=1.5)
    # seen from beside the hub point the upright blade is triangulated well, but tells no yaw
    beside = ((0.0, 0.0), (-0.8, 0.0), (0.8, 0.0))
    upright = measure_rotor_plane(planned, CAMERA, views_around_hub_point(planned, truth, blades=[0], at=beside),
                                  one)
    assert not upright.ok and "0 deg from vertical" in upright.reason and "strength 0.00" in upright.reason, \
        upright.reason
    # the refined plan keeps the wider doubt of a single axis
    config = PlanningConfig(rotor_plane_measurement=one)
    home = tuple(planned.hub + planned.normal * 10.0)
    first = plan_inspection(planned, config, home=home)
    refined = refine_plan(first, config, home, CAMERA, views_around_hub_point(planned, truth, blades=[2]), 4,
                          first.waypoints[3].position)
    assert refined.ok, refined.message
    assert math.degrees(refined.plan.turbine.facing_uncertainty) == pytest.approx(6.0)
