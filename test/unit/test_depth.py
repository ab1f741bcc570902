"""Synthetic depth strategies (wind_turbine_inspection.depth): constant, init_only and scene, the
ground plane against the simulator's true depth, the turbine mask, the configuration, bad input."""

import dataclasses
import math
import time

import numpy as np
import pytest

from wind_turbine_inspection.depth import (
    MODES,
    Altimeter,
    ConstantDepth,
    DepthContext,
    GroundPlane,
    InitOnlyDepth,
    SceneDepth,
    SyntheticDepthConfig,
    TurbineMaskConfig,
    level_from_camera,
    load_synthetic_depth_config,
    make_strategy,
    synthetic_depth_config_from_mapping,
    turbine_mask,
    white_structure,
)
from wind_turbine_inspection.drones import load_adapter
from wind_turbine_inspection.geometry import PinholeCamera, Transform
from wind_turbine_inspection.paths import config_path
from wind_turbine_inspection.schema import ConfigError, read_yaml_mapping

CAMERA = PinholeCamera(640, 360, 374.6719, 374.6719, 320.5, 180.5)
CONFIG = SyntheticDepthConfig()
WITH_TURBINE = dataclasses.replace(CONFIG, turbine_depth=True)


def grey(camera=CAMERA, value=128):
    return np.full((camera.height, camera.width, 3), value, np.uint8)


@pytest.fixture(scope="module")
def takeoff_view():
    """The simulator's paper_sim takeoff view (1 m up, facing the hub 10 m away): image, true depth, labels."""
    from wind_turbine_inspection.sim.render import SceneRenderer
    from wind_turbine_inspection.sim.scenario import load_scenario
    from wind_turbine_inspection.sim.world import build_world

    scenario = load_scenario("paper_sim")
    world = build_world(scenario)
    adapter = load_adapter("tum_sim")
    camera = adapter.default_camera()
    renderer = SceneRenderer(scenario, camera, world=world)
    body = Transform.from_xyz_yaw(world.takeoff.translation + [0.0, 0.0, 1.0], world.takeoff.yaw)
    pose = body @ adapter.camera_mount()
    return {"camera": camera, "rgb": renderer.render(pose), "depth": renderer.render_depth(pose),
            "height": float(pose.translation[2]), "renderer": renderer, "world": world, "adapter": adapter}


# --- constant and init_only ------------------------------------------------------------------------

def test_constant_is_d_everywhere_on_every_frame():
    strategy = make_strategy("constant", dataclasses.replace(CONFIG, distance=7.5))
    assert isinstance(strategy, ConstantDepth)
    for initialised in (False, True):
        depth = strategy.depth_for(grey(), CAMERA, DepthContext(initialised=initialised))
        assert depth.dtype == np.float32 and depth.shape == (360, 640)
        assert np.all(depth == np.float32(7.5))
    assert strategy.needs_depth_after_init


def test_init_only_is_d_until_the_slam_has_a_map_then_nothing():
    strategy = make_strategy("init_only", CONFIG)
    assert isinstance(strategy, InitOnlyDepth)
    assert np.all(strategy.depth_for(grey(), CAMERA, DepthContext(initialised=False)) == np.float32(10.0))
    after = strategy.depth_for(grey(), CAMERA, DepthContext(initialised=True))
    assert after.dtype == np.float32 and np.all(np.isnan(after))
    assert not strategy.needs_depth_after_init


# --- the ground plane ------------------------------------------------------------------------------

def test_level_ground_plane_is_h_fy_over_v_minus_cy():
    ground = GroundPlane(max_depth=1000.0, min_depression_deg=0.0)
    depth = ground.depth(CAMERA, level_from_camera(), 1.5)
    v = np.arange(CAMERA.height, dtype=float)
    expected = np.where(v > CAMERA.cy, 1.5 * CAMERA.fy / np.maximum(v - CAMERA.cy, 1e-9), np.nan)
    for column in (0, 320, 639):
        below = v > CAMERA.cy + 0.5
        np.testing.assert_allclose(depth[below, column], expected[below], rtol=1e-5)
        assert np.all(np.isnan(depth[v <= CAMERA.cy, column]))  # the horizon and the sky


def test_far_ground_and_rays_near_the_horizon_get_no_depth():
    ground = GroundPlane(max_depth=20.0, min_depression_deg=3.0)
    depth = ground.depth(CAMERA, level_from_camera(), 1.0)
    finite = depth[np.isfinite(depth)]
    assert finite.max() <= 20.0
    rows = np.flatnonzero(np.isfinite(depth[:, 320]))
    # the first row with depth is at least 3 degrees below the horizon (and 20 m: 1 / tan(2.9 deg))
    assert math.degrees(math.atan((rows[0] - CAMERA.cy) / CAMERA.fy)) >= 2.86


def test_a_camera_pitched_down_sees_the_ground_nearer():
    ground = GroundPlane(max_depth=1000.0, min_depression_deg=0.0)
    pitch = math.radians(10.0)
    rotation = level_from_camera(body_pitch=pitch)  # nose down (REP-103 pitch is positive down)
    camera = PinholeCamera(640, 360, 374.6719, 374.6719, 320.0, 180.0)  # the optical axis on pixel (320, 180)
    depth = ground.depth(camera, rotation, 2.0)
    # the optical axis points 10 degrees down: the centre pixel meets the ground at 2 / sin(10 deg) along
    # the ray, at optical depth exactly that (the ray is the axis)
    assert depth[180, 320] == pytest.approx(2.0 / math.sin(pitch), rel=2e-3)
    # a rotated camera: check every below-horizon pixel against the ray intersection
    rays, _ = ground.rays(camera)
    world_rays = rays @ rotation.T
    t = 2.0 / -world_rays[..., 2]
    ok = world_rays[..., 2] < -1e-3
    np.testing.assert_allclose(depth[ok], t[ok], rtol=1e-4)


def test_ground_plane_matches_the_simulators_true_depth(takeoff_view):
    v = takeoff_view
    strategy = SceneDepth(dataclasses.replace(CONFIG, turbine_depth=False))
    depth = strategy.depth_for(v["rgb"], v["camera"], DepthContext(camera_height=v["height"]))
    true = v["depth"]
    both = np.isfinite(depth) & np.isfinite(true)
    rel = np.abs(depth[both] - true[both]) / true[both]
    assert both.sum() > 0.3 * depth.size  # the ground fills most of the lower half
    assert np.mean(rel < 1e-3) > 0.97  # exact on the grass; off on the tower's base and trees only
    assert np.all(np.isnan(depth[: int(v["camera"].cy) - 1]))  # nothing above the horizon


def test_ground_plane_through_a_distorted_lens_matches_the_simulator():
    from wind_turbine_inspection.sim.render import SceneRenderer
    from wind_turbine_inspection.sim.scenario import load_scenario
    from wind_turbine_inspection.sim.world import build_world

    scenario = load_scenario("paper_sim")
    world = build_world(scenario)
    adapter = load_adapter("bebop2")
    camera = adapter.default_camera()
    assert camera.is_distorted
    renderer = SceneRenderer(scenario, camera, world=world)
    # far from the turbine, looking away from it: ground and sky only
    body = Transform.from_xyz_yaw(world.takeoff.translation + [5.0, 0.0, 2.0], 0.0)
    pose = body @ adapter.camera_mount()
    true = renderer.render_depth(pose)
    rotation = level_from_camera([math.radians(a) for a in adapter.config.frames.camera_mount_rpy_deg])
    depth = GroundPlane(max_depth=30.0).depth(camera, rotation, float(pose.translation[2]))
    both = np.isfinite(depth) & np.isfinite(true)
    assert both.sum() > 0.3 * depth.size
    rel = np.abs(depth[both] - true[both]) / true[both]
    assert np.mean(rel < 2e-3) > 0.97  # the rest: trees standing on the ground


# --- the turbine mask ------------------------------------------------------------------------------

def test_turbine_mask_finds_the_tower_and_not_the_clouds(takeoff_view):
    v = takeoff_view
    ground = GroundPlane()
    below = ground.below_horizon(v["camera"], level_from_camera())
    mask = turbine_mask(v["rgb"], below, CONFIG.turbine)
    assert mask.sum() > 2000
    true = v["depth"][mask]
    true = true[np.isfinite(true)]
    # the tower, nacelle and hub are 9.7-11 m away; cloud pixels beside the nacelle hang on
    assert np.mean(np.abs(true - 10.0) < 1.5) > 0.95
    assert np.mean(np.isfinite(v["depth"][mask])) > 0.9


def test_turbine_mask_rejects_clouds_grey_ground_and_flowers():
    rgb = np.zeros((360, 640, 3), np.uint8)
    rgb[:180] = (90, 140, 220)  # blue sky
    rgb[180:] = (60, 130, 50)  # grass
    rgb[40:90, 100:260] = (235, 235, 235)  # a cloud, above the horizon only
    rgb[250:254, 400:404] = (240, 240, 240)  # a flower on the grass
    below = GroundPlane().below_horizon(CAMERA, level_from_camera())
    assert not turbine_mask(rgb, below).any()
    gravel = rgb.copy()
    gravel[180:] = (150, 150, 150)  # a grey ground: too wide to be a tower
    gravel[60:230, 300:316] = (230, 230, 230)
    assert not turbine_mask(gravel, below).any()
    tower = rgb.copy()
    tower[60:230, 300:316] = (230, 230, 230)  # a white tower standing on the grass
    mask = turbine_mask(tower, below)
    assert mask[100:220, 302:314].all()
    assert not mask[40:90, 100:260].any()


def test_turbine_mask_checks_its_input():
    below = np.zeros((360, 640), bool)
    with pytest.raises(ValueError):
        turbine_mask(np.zeros((360, 640), np.uint8), below)
    with pytest.raises(ValueError):
        turbine_mask(grey(), np.zeros((10, 10), bool))


def test_white_structure_is_the_smooth_white_not_the_grass_or_rough_gravel():
    rng = np.random.default_rng(5)
    rgb = np.zeros((360, 640, 3), np.uint8)
    rgb[:180] = (90, 140, 220)  # blue sky
    rgb[180:] = (60, 130, 50)  # grass
    rgb[120:360, 300:316] = (230, 230, 230)  # a white tower on it
    rgb[250:300, 100:200] = rng.integers(110, 200, (50, 100, 1), dtype=np.uint8)  # rough grey gravel
    rgb[330:332, 500:502] = (240, 240, 240)  # a speck of white on the grass
    mask = white_structure(rgb)
    assert mask[130:350, 300:316].all()
    assert mask[200:300, 297:299].all() and not mask[200:300, 290:294].any()  # its outline, grown by 4 px
    assert not mask[250:300, 105:195].any() and not mask[325:337, 495:507].any()
    assert not mask[200:360, :250].any() and not mask[:180, :280].any()  # grass, sky
    with pytest.raises(ValueError):
        white_structure(np.zeros((360, 640), np.uint8))


# --- the scene mode --------------------------------------------------------------------------------

def test_the_ground_plane_skips_the_tower_and_lower_blades_near_the_rotor(takeoff_view):
    """At the hub's height 4 m before the rotor the lower blades and the tower cover much of the view
    below the horizon, a few metres away, where the ground plane behind them is 13-30 m away."""
    v = takeoff_view
    hub = v["world"].turbine.hub
    body = Transform.from_xyz_yaw(hub + 4.0 * np.array([math.cos(v["world"].takeoff.yaw + math.pi),
                                                         math.sin(v["world"].takeoff.yaw + math.pi), 0.0]),
                                  v["world"].takeoff.yaw)
    pose = body @ v["adapter"].camera_mount()
    rgb, truth = v["renderer"].render(pose), v["renderer"].render_depth(pose)
    ctx = DepthContext(initialised=True, camera_height=float(pose.translation[2]), height_is_live=True)

    def right_share(config):
        depth = make_strategy("scene", config).depth_for(rgb, v["camera"], ctx)
        valid = np.isfinite(depth) & np.isfinite(truth)
        assert valid.sum() > 5000  # the ground either side of the turbine
        return float(np.mean(np.abs(depth[valid] - truth[valid]) < 0.1 * truth[valid]))

    assert right_share(CONFIG) > 0.99  # 0.998 here
    assert right_share(dataclasses.replace(CONFIG, ground_skips_structure=False)) < 0.9  # 0.775: what it was

def test_scene_before_initialisation_d_on_the_turbine_ground_below_nothing_above(takeoff_view):
    v = takeoff_view
    strategy = make_strategy("scene", WITH_TURBINE)
    assert isinstance(strategy, SceneDepth)
    depth = strategy.depth_for(v["rgb"], v["camera"], DepthContext(camera_height=v["height"]))
    mask = turbine_mask(v["rgb"], strategy.ground.below_horizon(v["camera"], level_from_camera()), CONFIG.turbine)
    assert mask.any() and np.all(depth[mask] == np.float32(10.0))
    valid = np.isfinite(depth) & np.isfinite(v["depth"])
    rel = np.abs(depth[valid] - v["depth"][valid]) / v["depth"][valid]
    assert np.mean(rel < 0.1) > 0.97  # right wherever it gives depth (the paper's D is wrong on 90 %)
    sky = ~np.isfinite(v["depth"])
    assert np.mean(np.isfinite(depth[sky])) < 0.01  # a few cloud pixels beside the nacelle
    default = make_strategy("scene", CONFIG).depth_for(v["rgb"], v["camera"], DepthContext(camera_height=v["height"]))
    assert not np.isfinite(default[sky]).any()  # the default: the ground plane alone
    assert np.all(np.isnan(default[mask]) | (default[mask] != np.float32(10.0)))


def test_scene_after_initialisation_gives_nothing_or_the_live_ground(takeoff_view):
    v = takeoff_view
    ctx = DepthContext(initialised=True, camera_height=v["height"], height_is_live=True)
    plain = make_strategy("scene", dataclasses.replace(CONFIG, ground_after_init=False))
    assert not plain.needs_depth_after_init
    assert np.all(np.isnan(plain.depth_for(v["rgb"], v["camera"], ctx)))
    live = make_strategy("scene", CONFIG)  # the default: the live ground plane after initialisation
    assert live.config.ground_after_init and not live.config.turbine_depth
    assert live.needs_depth_after_init
    depth = live.depth_for(v["rgb"], v["camera"], ctx)
    mask = turbine_mask(v["rgb"], live.ground.below_horizon(v["camera"], level_from_camera()), CONFIG.turbine)
    assert np.all(np.isnan(depth[mask]))  # the turbine is no longer at D
    assert np.isfinite(depth).mean() > 0.3
    stale = dataclasses.replace(ctx, height_is_live=False)  # a height known only at takeoff: not after it
    assert np.all(np.isnan(live.depth_for(v["rgb"], v["camera"], stale)))


def test_scene_without_a_height_gives_only_the_turbine_or_nothing(takeoff_view):
    v = takeoff_view
    depth = make_strategy("scene", WITH_TURBINE).depth_for(v["rgb"], v["camera"], DepthContext())
    finite = depth[np.isfinite(depth)]
    assert len(finite) > 0 and np.all(finite == np.float32(10.0))
    assert np.all(np.isnan(make_strategy("scene", CONFIG).depth_for(v["rgb"], v["camera"], DepthContext())))


def test_scene_is_fast_enough_for_30_hz_at_856x480():
    camera = load_adapter("bebop2").default_camera()
    rng = np.random.default_rng(3)
    rgb = rng.integers(0, 255, (camera.height, camera.width, 3), dtype=np.uint8)
    strategy = make_strategy("scene", CONFIG)
    ctx = DepthContext(camera_height=1.1)
    strategy.depth_for(rgb, camera, ctx)  # rays and the attitude's table are computed once
    started = time.perf_counter()
    for _ in range(10):
        strategy.depth_for(rgb, camera, ctx)
    per_frame_ms = (time.perf_counter() - started) * 100.0
    assert per_frame_ms < 25.0  # about 4 ms here; 33 ms is the budget at 30 Hz, shared with the node's I/O


# --- input checks and configuration ----------------------------------------------------------------

@pytest.mark.parametrize("mode", MODES)
def test_every_mode_refuses_images_it_cannot_read(mode):
    strategy = make_strategy(mode, CONFIG)
    ctx = DepthContext(camera_height=1.0)
    for bad in (np.zeros((360, 640), np.uint8), np.zeros((360, 640, 3), np.float32), grey(value=1)[:100],
                np.zeros((360, 640, 4), np.uint8)):
        with pytest.raises(ValueError):
            strategy.depth_for(bad, CAMERA, ctx)


def test_context_checks_height_and_rotation():
    for height in (0.0, -1.0, math.nan, math.inf):
        with pytest.raises(ValueError):
            DepthContext(camera_height=height)
    with pytest.raises(ValueError):
        DepthContext(level_from_camera=np.eye(3) * 2.0)
    with pytest.raises(ValueError):
        DepthContext(level_from_camera=np.eye(2))
    assert np.allclose(DepthContext().rotation(), level_from_camera())
    # the nominal optical mount: the optical axis is level forward, image down is world down
    r = level_from_camera()
    assert np.allclose(r @ [0, 0, 1], [1, 0, 0]) and np.allclose(r @ [0, 1, 0], [0, 0, -1])


def test_unknown_mode_and_bad_values_are_refused_by_name():
    with pytest.raises(ValueError, match="unknown synthetic depth mode"):
        make_strategy("magic", CONFIG)
    with pytest.raises(ConfigError, match="synthetic_depth.distance"):
        synthetic_depth_config_from_mapping({"distance": -1.0})
    with pytest.raises(ConfigError, match="synthetic_depth.turbine.scale"):
        synthetic_depth_config_from_mapping({"turbine": {"scale": 5.0}})
    with pytest.raises(ConfigError, match="unknown key"):
        synthetic_depth_config_from_mapping({"distanse": 10.0})
    with pytest.raises(ConfigError, match="mode"):
        synthetic_depth_config_from_mapping({"mode": "everywhere"})


def test_the_shipped_file_holds_the_defaults():
    assert load_synthetic_depth_config() == SyntheticDepthConfig()
    shipped = read_yaml_mapping(config_path("slam_node.yaml"))
    assert set(shipped["synthetic_depth"]) == {f.name for f in dataclasses.fields(SyntheticDepthConfig)}
    assert set(shipped["synthetic_depth"]["turbine"]) == {f.name for f in dataclasses.fields(TurbineMaskConfig)}
    assert load_synthetic_depth_config(distance=12.0).distance == 12.0


# --- the altimeter (the synthetic_depth_node's height source) ---------------------------------------

def test_altimeter_height_at_a_stamp_and_settling():
    altimeter = Altimeter(settle_s=0.5, settle_m=0.05)
    assert altimeter.at(0.0) == (None, False, None)
    for i in range(5):  # climbing at 1 m/s, readings at 5 Hz
        assert altimeter.add(0.2 * i, 0.5 + 0.2 * i, vz=1.0, roll_pitch=(0.01, -0.02))
    height, settled, roll_pitch = altimeter.at(0.9)
    assert height == pytest.approx(1.3 + 0.1) and not settled and roll_pitch == (0.01, -0.02)
    assert altimeter.at(2.5)[0] is None  # the newest reading is more than 1 s old
    for i in range(5, 10):  # hovering at 1.4 m
        altimeter.add(0.2 * i, 1.4 + 0.01 * (i % 2))
    height, settled, _ = altimeter.at(1.8)
    assert height == pytest.approx(1.41) and settled


def test_altimeter_ignores_non_finite_readings_and_restarts_when_time_goes_back():
    altimeter = Altimeter()
    assert not altimeter.add(math.nan, 1.0)
    assert not altimeter.add(1.0, math.inf)
    assert not altimeter.add(1.0, 1.0, vz=math.nan)
    assert altimeter.at(1.0)[0] is None
    altimeter.add(10.0, 2.0)
    altimeter.add(1.0, 1.0)  # a bag played again from the start
    assert altimeter.readings == [(1.0, 1.0, 0.0)]
    with pytest.raises(ValueError):
        Altimeter(settle_s=0.0)
    with pytest.raises(ValueError):
        Altimeter(settle_m=-1.0)
