"""The simulator's camera renderer: geometry through the exact camera model, depth, determinism,
texture for SLAM, blade angles at any phase, defects, and bad input."""

import dataclasses
import math

import cv2
import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from wind_turbine_inspection.drones import load_adapter
from wind_turbine_inspection.geometry import Transform
from wind_turbine_inspection.sim.detection_truth import defect_frame, detection_truth
from wind_turbine_inspection.sim.render import BLADE, DEFECT, GROUND, HUB, SCENERY, SKY, SceneRenderer
from wind_turbine_inspection.sim.render.textures import build_textures
from wind_turbine_inspection.sim.scenario import load_scenario
from wind_turbine_inspection.sim.world import build_world

DRONES = ("bebop2", "ardrone2", "tum_sim")


def look_at(eye, target, pixel=None, camera=None) -> Transform:
    """world_from_camera (optical frame, no roll) looking from eye so that target shows at `pixel`."""
    eye, target = np.asarray(eye, float), np.asarray(target, float)
    forward = (target - eye) / np.linalg.norm(target - eye)
    right = np.cross(forward, [0.0, 0.0, 1.0])
    right /= np.linalg.norm(right)
    down = np.cross(forward, right)
    rotation = Rotation.from_matrix(np.column_stack([right, down, forward]))
    if pixel is not None:
        ray = exact_rays(camera, np.asarray([pixel], float))[0]
        align, _ = Rotation.align_vectors([[0.0, 0.0, 1.0]], [ray / np.linalg.norm(ray)])
        rotation = rotation * align
    return Transform(rotation, eye)


def exact_rays(camera, pixels):
    """Normalised rays (z = 1) through distorted pixels, iterated to convergence."""
    criteria = (cv2.TERM_CRITERIA_COUNT | cv2.TERM_CRITERIA_EPS, 200, 1e-12)
    xy = cv2.undistortPointsIter(np.asarray(pixels, float).reshape(-1, 1, 2), camera.K, camera.D, None, None,
                                 criteria).reshape(-1, 2)
    return np.column_stack([xy, np.ones(len(xy))])


@pytest.fixture(scope="module")
def paper_sim():
    return load_scenario("paper_sim")


@pytest.fixture(scope="module")
def renderers(paper_sim):
    """One renderer per camera on the paper_sim world, without sensor noise (exact pixel checks)."""
    scenario = dataclasses.replace(paper_sim, lighting=dataclasses.replace(paper_sim.lighting, noise_std=0.0))
    world = build_world(scenario)
    return {name: SceneRenderer(scenario, load_adapter(name).default_camera(), world) for name in DRONES}


def takeoff_view(world, drone, height):
    """The camera pose of `drone` standing `height` m above its takeoff spot (facing the turbine)."""
    climb = Transform.from_xyz_rpy([0.0, 0.0, height], [0.0, 0.0, 0.0])
    return world.takeoff @ climb @ load_adapter(drone).camera_mount()


# --- geometry through the camera model ---------------------------------------------------------


@pytest.mark.parametrize("drone", DRONES)
@pytest.mark.parametrize("where", [(0.5, 0.5), (0.85, 0.8), (0.12, 0.15)], ids=["centre", "lower_right", "upper_left"])
def test_rendered_hub_is_where_the_camera_model_projects_it(paper_sim, drone, where):
    red = dataclasses.replace(paper_sim, turbine=dataclasses.replace(paper_sim.turbine, colour=(230, 30, 30)),
                              lighting=dataclasses.replace(paper_sim.lighting, noise_std=0.0))
    world = build_world(red)
    camera = load_adapter(drone).default_camera()
    renderer = SceneRenderer(red, camera, world)
    hub = world.turbine.hub
    pixel = (where[0] * (camera.width - 1), where[1] * (camera.height - 1))
    pose = look_at(hub + np.array([9.0, 2.0, 0.5]), hub, pixel, camera)
    truth = detection_truth(world.turbine, camera, pose)
    assert truth.hub_uv == pytest.approx(pixel, abs=1e-6)  # the test's own aim is right
    labels = renderer.render_labels(pose)
    vs, us = np.nonzero(labels == HUB)
    assert len(us) > 100
    assert np.hypot(us.mean() - truth.hub_uv[0], vs.mean() - truth.hub_uv[1]) < 1.0
    u, v = np.round(truth.hub_uv).astype(int)
    r, g, b = renderer.render(pose)[v, u].astype(int)
    assert r > g + 40 and r > b + 40  # the turbine's red, in the rendered image itself
    # the ray through the hub centre meets the spinner hub_radius before the centre (a tessellated sphere)
    hub_camera = pose.inverse().apply(hub)
    expected = hub_camera[2] * (1.0 - world.turbine.hub_radius / np.linalg.norm(hub_camera))
    assert renderer.render_depth(pose)[v, u] == pytest.approx(expected, abs=0.05)


def test_depth_of_the_ground_is_the_analytic_plane_depth(renderers):
    renderer = renderers["bebop2"]
    camera = renderer.camera
    world = renderer.world
    pose = world.takeoff @ Transform.from_xyz_rpy([0.0, 0.0, 1.0], [0.0, 0.35, 0.3]) @ load_adapter(
        "bebop2").camera_mount()
    depth = renderer.render_depth(pose)
    labels = renderer.render_labels(pose)
    vs, us = np.nonzero(labels == GROUND)
    rng = np.random.default_rng(0)
    pick = rng.choice(len(us), 200, replace=False)
    pixels = np.column_stack([us[pick], vs[pick]]).astype(float)
    rays = exact_rays(camera, pixels) @ pose.rotation.as_matrix().T  # world directions with optical z = 1
    expected = -pose.translation[2] / rays[:, 2]
    assert depth[vs[pick], us[pick]] == pytest.approx(expected, rel=1e-4)
    assert depth.dtype == np.float32 and depth.shape == (camera.height, camera.width)


def test_sky_has_no_depth_and_the_blade_centre_has_the_blades(renderers):
    renderer = renderers["ardrone2"]
    camera, turbine = renderer.camera, renderer.world.turbine
    pose = look_at(turbine.hub + turbine.normal * 8.0 + np.array([0.0, 0.0, 1.0]), turbine.hub)
    depth = renderer.render_depth(pose)
    labels = renderer.render_labels(pose)
    assert (labels == SKY).sum() > 1000
    assert np.isnan(depth[labels == SKY]).all()
    # everything else has a depth, but for the ground seen beyond the ring of scenery (over low hills)
    ring_reach = renderer.scenario.environment.horizon_distance + np.hypot(*pose.translation[:2])
    assert np.isfinite(depth[(labels != SKY) & (labels != GROUND)]).all()
    ground = labels == GROUND
    assert (np.isnan(depth[ground]) | (depth[ground] <= ring_reach)).all()
    assert np.isnan(depth[ground]).mean() < 0.01
    camera_from_world = pose.inverse()
    for i in range(turbine.n_blades):
        point = turbine.blade_point(i, 0.5) + turbine.normal * (0.1 * turbine.blade_root_chord)  # the plate
        pixel = camera.project(camera_from_world.apply(point)[None, :])[0]
        u, v = np.round(pixel).astype(int)
        assert labels[v, u] in (BLADE, DEFECT)  # paper_sim has a crack half-way along blade 1
        # the ray through the pixel's centre meets the blade plate's plane
        ray = exact_rays(camera, [[u, v]])[0]
        normal = camera_from_world.rotation.apply(turbine.normal)
        plane_point = camera_from_world.apply(point)
        assert depth[v, u] == pytest.approx((normal @ plane_point) / (normal @ ray), abs=1e-3)


# --- determinism ---------------------------------------------------------------------------------


def test_same_scenario_pose_and_frame_give_identical_bytes(paper_sim):
    camera = load_adapter("bebop2").default_camera()
    world = build_world(paper_sim)
    pose = takeoff_view(world, "bebop2", 3.0)
    a = SceneRenderer(paper_sim, camera).render(pose, time_s=2.0, frame_index=7)
    b = SceneRenderer(paper_sim, camera).render(pose, time_s=2.0, frame_index=7)
    assert a.dtype == np.uint8 and a.shape == (camera.height, camera.width, 3) and a.flags.c_contiguous
    assert a.tobytes() == b.tobytes()
    c = SceneRenderer(paper_sim, camera).render(pose, time_s=2.0, frame_index=8)
    assert 0.5 < np.abs(a.astype(int) - c).mean() < 4.0  # only the sensor noise differs


def test_another_seed_gives_other_textures(paper_sim):
    other = dataclasses.replace(paper_sim, seed=paper_sim.seed + 1)
    mine = build_textures(paper_sim.environment, paper_sim.lighting, paper_sim.seed)
    theirs = build_textures(other.environment, other.lighting, other.seed)
    assert mine is build_textures(paper_sim.environment, paper_sim.lighting, paper_sim.seed)  # cached
    for a, b in ((mine.ground.levels[0], theirs.ground.levels[0]), (mine.ring.rgb, theirs.ring.rgb),
                 (mine.sky.image, theirs.sky.image)):
        assert a.shape == b.shape and np.abs(a.astype(int) - b).mean() > 2.0


def test_ground_texture_tiles_without_a_seam(paper_sim):
    ground = build_textures(paper_sim.environment, paper_sim.lighting, paper_sim.seed).ground.levels[0].astype(int)
    across_seam = np.abs(ground[:, 0] - ground[:, -1]).mean() + np.abs(ground[0] - ground[-1]).mean()
    inside = np.abs(ground[:, 100] - ground[:, 101]).mean() + np.abs(ground[100] - ground[101]).mean()
    assert across_seam < 1.5 * inside


# --- texture for SLAM ----------------------------------------------------------------------------


@pytest.mark.parametrize("drone", ["bebop2", "tum_sim"])
def test_takeoff_view_has_orb_features_on_the_ground_and_the_far_scenery(paper_sim, drone):
    camera = load_adapter(drone).default_camera()
    world = build_world(paper_sim)
    renderer = SceneRenderer(paper_sim, camera, world)
    pose = takeoff_view(world, drone, 1.0)
    grey = cv2.cvtColor(renderer.render(pose), cv2.COLOR_RGB2GRAY)
    keypoints = cv2.ORB_create(1000).detect(grey, None)
    labels = renderer.render_labels(pose)
    seen = np.array([labels[min(int(round(k.pt[1])), camera.height - 1), min(int(round(k.pt[0])), camera.width - 1)]
                     for k in keypoints])
    assert len(keypoints) >= 300
    assert (seen == GROUND).sum() >= 100
    assert (seen == SCENERY).sum() >= 10


# --- blades and the rotor ------------------------------------------------------------------------


@pytest.mark.parametrize("phase_deg", [0.0, 17.0, 45.0, 90.0, 133.3, 200.0, 301.5])
@pytest.mark.parametrize("rotor_yaw_deg", [0.0, 30.0])
@pytest.mark.parametrize("drone", ["tum_sim", "bebop2"])
def test_blade_angles_match_the_phase_for_a_camera_facing_the_rotor(paper_sim, renderers, phase_deg, rotor_yaw_deg,
                                                                    drone):
    scenario = dataclasses.replace(paper_sim, turbine=dataclasses.replace(
        paper_sim.turbine, phase_deg=phase_deg, rotor_yaw_deg=rotor_yaw_deg))
    world = build_world(scenario)
    turbine = world.turbine
    camera = renderers[drone].camera
    pose = look_at(turbine.hub + turbine.normal * 12.0, turbine.hub)
    truth = detection_truth(turbine, camera, pose)
    for i, angle in enumerate(truth.blade_angles):
        phase = math.radians(phase_deg + 120.0 * i)
        # the Bebop's pixels are not square (fx != fy): its image angles differ from the rotor's by up to 0.6 deg
        expected = math.atan2(camera.fy * math.sin(phase), camera.fx * math.cos(phase)) % (2.0 * math.pi)
        difference = (angle - expected + math.pi) % (2.0 * math.pi) - math.pi
        assert abs(math.degrees(difference)) < 0.5
        assert 0.0 <= angle < 2.0 * math.pi
    assert truth.rotor_in_view and truth.hub_in_view
    assert truth.distance_to_hub == pytest.approx(12.0)
    # the rendered blades lie along those angles
    renderer = SceneRenderer(scenario, camera, world)
    labels = renderer.render_labels(pose)
    for angle, length in zip(truth.blade_angles, truth.blade_lengths_px):
        for fraction in (0.3, 0.6, 0.9):
            u = truth.hub_uv[0] + fraction * length * math.cos(angle)
            v = truth.hub_uv[1] - fraction * length * math.sin(angle)
            assert labels[int(round(v)), int(round(u))] in (BLADE, HUB)


def test_rotor_in_view_from_the_takeoff_spot_at_hub_height_and_not_when_facing_away(renderers):
    renderer = renderers["bebop2"]
    world = renderer.world
    pose = takeoff_view(world, "bebop2", world.turbine.hub_height)
    truth = detection_truth(world.turbine, renderer.camera, pose)
    assert truth.rotor_in_view and truth.hub_in_view
    assert truth.distance_to_hub == pytest.approx(world.distance_to_hub, abs=0.2)
    away = world.takeoff @ Transform.from_xyz_rpy([0, 0, world.turbine.hub_height], [0, 0, math.pi]) @ load_adapter(
        "bebop2").camera_mount()
    turned = detection_truth(world.turbine, renderer.camera, away)
    assert not turned.rotor_in_view and not turned.hub_in_view
    assert np.isnan(turned.hub_uv).all() and turned.distance_to_hub < 0


# --- defects -------------------------------------------------------------------------------------


def test_visible_defects_change_the_pixels_at_their_place(paper_sim):
    quiet = dataclasses.replace(paper_sim, lighting=dataclasses.replace(paper_sim.lighting, noise_std=0.0))
    clean = dataclasses.replace(quiet, turbine=dataclasses.replace(quiet.turbine, defects=()))
    world = build_world(quiet)
    camera = load_adapter("bebop2").default_camera()
    turbine = world.turbine
    pose = look_at(turbine.hub + turbine.normal * 9.0, turbine.hub)
    truth = detection_truth(turbine, camera, pose, quiet.turbine.defects)
    assert len(truth.defects) == 3 and all(d.visible for d in truth.defects)
    with_defects = SceneRenderer(quiet, camera, world).render(pose).astype(int)
    without = SceneRenderer(clean, camera, world).render(pose).astype(int)
    for defect in truth.defects:
        u, v = np.round(defect.uv).astype(int)
        assert np.abs(with_defects[v, u] - without[v, u]).sum() > 30, defect
        size = quiet.turbine.defects[defect.index].size
        centre = defect_frame(turbine, quiet.turbine.defects[defect.index])[0]
        assert defect.pixels_across == pytest.approx(size * camera.fx / pose.inverse().apply(centre)[2], rel=0.15)
    # from behind the rotor the front-face defects are not visible
    behind = look_at(turbine.hub - turbine.normal * 6.0, turbine.hub)
    assert not any(d.visible for d in detection_truth(turbine, camera, behind, quiet.turbine.defects).defects)


# --- the sensor ----------------------------------------------------------------------------------


def test_exposure_drifts_with_time_only_when_configured():
    scenario = load_scenario("paper_real")  # exposure_changes: 0.1
    quiet = dataclasses.replace(scenario, lighting=dataclasses.replace(scenario.lighting, noise_std=0.0))
    world = build_world(quiet)
    renderer = SceneRenderer(quiet, load_adapter("tum_sim").default_camera(), world)
    pose = takeoff_view(world, "tum_sim", 1.0)
    means = [renderer.render(pose, time_s=t).mean() for t in (0.0, 5.0, 11.0, 17.0)]
    assert max(means) - min(means) > 2.0
    steady = dataclasses.replace(quiet, lighting=dataclasses.replace(quiet.lighting, exposure_changes=0.0))
    renderer = SceneRenderer(steady, load_adapter("tum_sim").default_camera(), world)
    assert renderer.render(pose, time_s=0.0).tobytes() == renderer.render(pose, time_s=11.0).tobytes()


def test_motion_blur_smears_a_turning_camera(paper_sim):
    blurred = dataclasses.replace(paper_sim, lighting=dataclasses.replace(paper_sim.lighting, motion_blur=True,
                                                                           noise_std=0.0))
    world = build_world(blurred)
    camera = load_adapter("tum_sim").default_camera()
    renderer = SceneRenderer(blurred, camera, world)
    start = takeoff_view(world, "tum_sim", 1.0)
    turned = world.takeoff @ Transform.from_xyz_rpy([0, 0, 1.0], [0, 0, 0.08]) @ load_adapter("tum_sim").camera_mount()
    sharp = renderer.render(turned)  # first frame: no previous pose, no blur
    renderer.render(start)
    smeared = renderer.render(turned)

    def sharpness(image):
        return cv2.Laplacian(cv2.cvtColor(image, cv2.COLOR_RGB2GRAY), cv2.CV_64F).var()

    assert sharpness(smeared) < 0.7 * sharpness(sharp)


# --- bad input -----------------------------------------------------------------------------------


@pytest.mark.parametrize("pose", [
    Transform(Rotation.identity(), np.array([np.nan, 0.0, 1.0])),
    Transform.from_xyz_rpy([10.0, 0.0, 1.0], [np.nan, 0.0, 0.0]),
], ids=["nan_translation", "nan_rotation"])
def test_a_non_finite_pose_is_rejected_with_a_clear_message(renderers, pose):
    renderer = renderers["tum_sim"]
    with pytest.raises(ValueError, match="non-finite"):
        renderer.render(pose)
    with pytest.raises(ValueError, match="non-finite"):
        renderer.render_depth(pose)
    with pytest.raises(ValueError, match="non-finite"):
        detection_truth(renderer.world.turbine, renderer.camera, pose)


def test_a_non_finite_time_is_rejected(renderers):
    renderer = renderers["tum_sim"]
    with pytest.raises(ValueError, match="finite"):
        renderer.render(takeoff_view(renderer.world, "tum_sim", 1.0), time_s=float("inf"))


def test_a_landed_drone_sees_the_world_from_just_above_the_ground():
    """base_link on the ground puts the camera at z = 0 (or below, for a mount under the body)."""
    scenario = load_scenario("paper_sim")
    camera = load_adapter("bebop2").default_camera()
    renderer = SceneRenderer(scenario, camera)
    world = build_world(scenario)
    mount = load_adapter("bebop2").camera_mount()
    for z in (0.0, -0.05):
        pose = Transform.from_xyz_yaw(world.takeoff.translation + [0.0, 0.0, z], world.takeoff.yaw) @ mount
        rgb = renderer.render(pose)
        depth = renderer.render_depth(pose)
        assert rgb.shape == (480, 856, 3) and np.isfinite(depth).any()
