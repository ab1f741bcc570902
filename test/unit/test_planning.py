"""Planning: back-projection, the waypoint pattern at every phase, safety checks, and the plan against
the simulator's true turbine."""

import dataclasses
import math

import numpy as np
import pytest

from wind_turbine_inspection.drones import load_adapter
from wind_turbine_inspection.geometry import PinholeCamera, Transform, TurbineModel
from wind_turbine_inspection.planning import (
    Observation,
    PlanningConfig,
    PlanRejected,
    WaypointKind,
    check_plan,
    estimate_turbine,
    load_planning_config,
    plan_inspection,
)
from wind_turbine_inspection.planning.config import RotorPlaneMeasurementConfig
from wind_turbine_inspection.planning.estimate import ObservationError, fit_phase
from wind_turbine_inspection.planning.plan import continued_plan
from wind_turbine_inspection.planning.rotor_plane import facing
from wind_turbine_inspection.schema import ConfigError
from wind_turbine_inspection.sim.detection_truth import detection_truth
from wind_turbine_inspection.sim.scenario import load_scenario
from wind_turbine_inspection.sim.trajectories import detection_pose
from wind_turbine_inspection.sim.world import build_world

IDEAL = PinholeCamera(640, 360, 400.0, 400.0, 320.0, 180.0)
MOUNT = Transform.from_xyz_rpy([0.0, 0.0, 0.0], (-math.pi / 2, 0.0, -math.pi / 2))


def paper_pattern(**values) -> PlanningConfig:
    """The paper's pattern: no close views after the hub (they have their own tests)."""
    return PlanningConfig(rotor_plane_measurement=RotorPlaneMeasurementConfig(fly=False), **values)


def camera_facing(yaw=math.pi, position=(10.0, 0.0, 6.0)):
    return Transform.from_xyz_yaw(position, yaw) @ MOUNT


def test_back_projection_puts_the_hub_at_d_along_the_pixel_ray():
    pose = camera_facing()  # at x = 10 looking along -x
    config = PlanningConfig(distance_to_hub=10.0, blade_length=3.0, rotor_plane="perpendicular")
    for uv in [(320.0, 180.0), (420.0, 130.0), (100.0, 300.0)]:
        obs = Observation(uv, (math.pi / 2, math.pi / 2 + 2.094, math.pi / 2 + 4.189))
        turbine = estimate_turbine(obs, IDEAL, pose, config)
        ray = pose.rotation.apply(IDEAL.rays([uv])[0])
        offset = turbine.hub - pose.translation
        assert np.linalg.norm(np.cross(offset, ray)) < 1e-9  # on the ray
        assert np.hypot(*offset[:2]) == pytest.approx(10.0)  # D horizontally
        sight = -offset[:2] / np.linalg.norm(offset[:2])
        assert turbine.normal[:2] @ sight == pytest.approx(1.0)  # the paper's plane faces the drone


def test_back_projection_undistorts_the_hub_pixel():
    camera = load_adapter("ardrone2").default_camera()  # strong distortion
    pose = camera_facing()
    true_hub = np.array([0.0, 2.0, 7.5])
    uv = camera.project(pose.inverse().apply(true_hub)[None, :])[0]
    obs = Observation(tuple(uv), (0.5, 0.5 + 2.094, 0.5 + 4.189))
    turbine = estimate_turbine(obs, camera, pose, PlanningConfig(blade_length=3.0),
                               takeoff_xy=pose.translation[:2])
    # D is horizontal from the camera here: the true hub is 10.2 m away, so compare directions
    direction = (turbine.hub - pose.translation) / np.linalg.norm(turbine.hub - pose.translation)
    expected = (true_hub - pose.translation) / np.linalg.norm(true_hub - pose.translation)
    assert direction @ expected == pytest.approx(1.0, abs=1e-9)


@pytest.mark.parametrize("phase_deg", [0, 25, 60, 90, 133, 200, 281, 359])
def test_the_paper_s_altitude_first_legs_keep_the_standoff_with_back_off_transits(phase_deg):
    """The waypoint machine flies each leg vertically first, then horizontally: that L, not the
    straight line, must keep the standoff from every surface (the spinner stands out of the thin tips)."""
    turbine = TurbineModel(hub_height=6.0, blade_length=3.5, facing_yaw=0.0, phase=math.radians(phase_deg))
    plan = plan_inspection(turbine, paper_pattern(standoff=3.0, points_per_blade=2), home=(11.0, 0.0, 6.0))
    transits = [w for w in plan.waypoints if w.kind is WaypointKind.TRANSIT]
    assert len(transits) == 3 and not any(w.capture for w in transits)  # after each tip, out to the hub's depth
    blade_pattern = [WaypointKind.BLADE_MID, WaypointKind.BLADE_TIP, WaypointKind.HUB]
    assert [w.kind for w in plan.waypoints if w.kind is not WaypointKind.TRANSIT] == (
        [WaypointKind.HUB] + blade_pattern * 3 + [WaypointKind.HOME])
    def closest_on_the_legs(waypoints):
        closest = math.inf
        for a, b in zip(waypoints, waypoints[1:]):
            a, b = np.asarray(a.position), np.asarray(b.position)
            corner = np.array([a[0], a[1], b[2]])
            path = np.vstack([a + (corner - a) * s for s in np.linspace(0, 1, 60)]
                             + [corner + (b - corner) * s for s in np.linspace(0, 1, 60)])
            closest = min(closest, float(turbine.distance(path).min()))
        return closest

    # a sideways leg from the hub in to a mid point may graze the wide blade root by a centimetre or two
    assert closest_on_the_legs(plan.waypoints) >= 3.0 - 0.05
    without = plan_inspection(turbine, PlanningConfig(standoff=3.0, points_per_blade=2, back_off_transits=False),
                              home=(11.0, 0.0, 6.0))
    assert closest_on_the_legs(without.waypoints) <= closest_on_the_legs(plan.waypoints) + 1e-9
    if phase_deg == 90:  # a blade straight up: without the transit its tip -> hub leg passes the spinner at 2.72 m
        assert closest_on_the_legs(without.waypoints) < 3.0 - 0.25


@pytest.mark.parametrize("phase_deg", [0, 25, 60, 90, 133, 200, 281, 359])
def test_waypoint_pattern_for_phases_all_round(phase_deg):
    turbine = TurbineModel(hub_height=6.0, blade_length=3.5, facing_yaw=0.0, phase=math.radians(phase_deg))
    config = paper_pattern(standoff=3.0, points_per_blade=2, back_off_transits=False)
    plan = plan_inspection(turbine, config, home=(11.0, 0.0, 6.0))
    kinds = [w.kind for w in plan.waypoints]
    blade_pattern = [WaypointKind.BLADE_MID, WaypointKind.BLADE_TIP, WaypointKind.HUB]
    assert kinds == [WaypointKind.HUB] + blade_pattern * 3 + [WaypointKind.HOME]
    assert [w.blade for w in plan.waypoints[1:10]] == [0, 0, 0, 1, 1, 1, 2, 2, 2]
    assert [w.capture for w in plan.waypoints] == [True] + [True, True, False] * 3 + [False]
    for w in plan.waypoints[:-1]:
        p = np.asarray(w.position)
        assert turbine.distance(p[None, :])[0] == pytest.approx(3.0, abs=1e-6)  # the standoff from the surface
        assert abs(math.cos(w.yaw) + 1.0) < 1e-9  # facing the rotor (it faces +x)
    tip = np.asarray(plan.waypoints[2].position)
    assert tip == pytest.approx(turbine.blade_tip(0) + turbine.normal * (3.0 + turbine.blade_tip_chord / 2))
    mid = np.asarray(plan.waypoints[1].position)
    assert mid == pytest.approx(turbine.blade_point(0, 0.5) + turbine.normal * (3.0 + turbine.blade_chord(0.5) / 2))
    check_plan(plan, PlanningConfig(), home=(11.0, 0.0, 6.0), start=(11.0, 0.0, 6.0))


def test_fit_phase_averages_evenly_spaced_blades():
    assert math.degrees(fit_phase([math.radians(a) for a in (91, 209, 331)], 3)) == pytest.approx(90.333, abs=1e-3)
    # blades are unlabelled: any of the three equivalent phases will do
    phase = math.degrees(fit_phase([math.radians(a) for a in (359, 119, 241)], 3))
    assert (phase - 359.667 + 60.0) % 120.0 - 60.0 == pytest.approx(0.0, abs=1e-3)


@pytest.mark.parametrize("obs, words", [
    (Observation((320.0, 180.0), (1.0, 2.0)), "2 blades"),
    (Observation((math.nan, 180.0), (1.0, 3.0, 5.0)), "NaN"),
    (Observation((320.0, 180.0), (1.0, math.inf, 5.0)), "NaN"),
])
def test_bad_detections_make_no_turbine(obs, words):
    with pytest.raises(ObservationError, match=words):
        estimate_turbine(obs, IDEAL, camera_facing(), PlanningConfig(blade_length=3.0))


def test_no_length_anywhere_is_refused():
    obs = Observation((320.0, 180.0), (1.0, 3.0, 5.0))
    with pytest.raises(ObservationError, match="no blade length"):
        estimate_turbine(obs, IDEAL, camera_facing(), PlanningConfig())


def test_safety_checks_name_the_waypoint():
    turbine = TurbineModel(hub_height=6.0, blade_length=3.5, facing_yaw=0.0, phase=math.pi / 2)
    home = (11.0, 0.0, 6.0)
    plan = plan_inspection(turbine, PlanningConfig(standoff=1.0, min_clearance=0.5), home=home)
    with pytest.raises(PlanRejected, match=r"waypoint 0: .* from the hub, less than the 1.5 m clearance"):
        check_plan(plan, PlanningConfig(standoff=3.0, min_clearance=1.5), home=home)
    low = TurbineModel(hub_height=4.0, blade_length=3.5, facing_yaw=0.0, phase=-math.pi / 2)
    with pytest.raises(PlanRejected, match="below the 1 m minimum") as err:
        check_plan(plan_inspection(low, paper_pattern(), home=home), PlanningConfig(), home=home)
    assert err.value.waypoint == 2  # the tip of blade 0, pointing down: 0.5 m above the ground
    with pytest.raises(PlanRejected, match="outside the 5 m geofence"):
        check_plan(plan_inspection(turbine, PlanningConfig(), home=home), PlanningConfig(geofence_radius=5.0),
                   home=home)
    # a transit through the rotor: from behind the turbine to the front
    with pytest.raises(PlanRejected, match="the transit to it passes"):
        check_plan(plan_inspection(turbine, PlanningConfig(), home=home), PlanningConfig(), home=home,
                   start=(-5.0, 0.0, 6.0))


def test_config_file_and_bad_values():
    config = load_planning_config()
    assert config.standoff == 3.0 and config.points_per_blade == 2
    with pytest.raises(ConfigError):
        PlanningConfig(min_clearance=5.0).validate()


def observe(world, camera, pose):
    truth = detection_truth(world.turbine, camera, pose)
    assert truth.rotor_in_view
    return Observation(tuple(truth.hub_uv), tuple(truth.blade_angles), tuple(truth.blade_lengths_px))


def detection_view(scenario):
    """(world, camera, the drone's position and the camera's pose there, the true detection) at the
    scenario's detection view, with the Bebop 2 camera."""
    world = build_world(load_scenario(scenario))
    adapter = load_adapter("bebop2")
    camera = adapter.default_camera()
    position, yaw = detection_pose(world)
    pose = Transform.from_xyz_yaw(position, yaw) @ adapter.camera_mount()
    return world, camera, position, pose, observe(world, camera, pose)


@pytest.mark.parametrize("scenario", ["paper_sim", "random:1", "random:4", "random:7"])
def test_with_the_true_d_the_plan_meets_the_true_turbine(scenario):
    """Issue 6: hub within 2 % of D, every waypoint's clearance to the true blades within 0.2 m of the
    standoff (the estimate's accuracy: without the margin for the yaw's doubt, which the test below
    checks)."""
    world, camera, position, pose, true = detection_view(scenario)
    d = world.scenario.start.distance_to_hub
    config = PlanningConfig(distance_to_hub=d, rotor_plane="fit", rotor_yaw_margin_deg=0.0, fitted_yaw_margin_deg=0.0)
    takeoff = world.takeoff.translation[:2]
    turbine = estimate_turbine(true, camera, pose, config, takeoff_xy=takeoff)
    assert np.linalg.norm(turbine.hub - world.turbine.hub) < 0.02 * d
    plan = plan_inspection(turbine, config, home=position)
    truth = world.turbine
    for w in plan.waypoints:
        if w.kind in (WaypointKind.BLADE_MID, WaypointKind.BLADE_TIP):
            clearance = float(truth.distances(np.asarray(w.position)[None, :])[f"blade{w.blade}"][0])
            assert abs(clearance - config.standoff) < 0.2, (w, clearance)


def test_one_blade_length_far_off_keeps_the_papers_plane():
    """A tip lost (or run on into clutter) makes one length 30 % off: no plane explains that, and the
    fit must not turn the rotor for it (a bench mission planned a tip waypoint 0.9 m from its blade on
    a yaw fitted 28 deg the wrong way). The true lengths still give the true yaw of a yawed rotor."""
    for scenario in ("paper_sim", "random:1"):
        world, camera, _, pose, true = detection_view(scenario)
        config = PlanningConfig(distance_to_hub=world.scenario.start.distance_to_hub, rotor_plane="fit")
        takeoff = world.takeoff.translation[:2]
        fitted = estimate_turbine(true, camera, pose, config, takeoff_xy=takeoff)
        assert abs(math.degrees(fitted.facing_yaw - world.turbine.facing_yaw)) < 1.5, scenario
    world, camera, _, pose, true = detection_view("paper_sim")
    config = PlanningConfig(distance_to_hub=world.scenario.start.distance_to_hub, rotor_plane="fit")
    paper = estimate_turbine(true, camera, pose, dataclasses.replace(config, rotor_plane="perpendicular"))
    for k in range(3):
        for factor in (0.7, 1.3):
            lengths = list(true.blade_lengths_px)
            lengths[k] *= factor
            wrong = Observation(true.hub_uv, true.blade_angles, tuple(lengths))
            turbine = estimate_turbine(wrong, camera, pose, config)
            assert turbine.facing_yaw == pytest.approx(paper.facing_yaw, abs=1e-9), (k, factor)


def test_the_standoff_holds_for_a_rotor_yawed_within_the_estimates_doubt():
    """The paper's plane on a rotor that really faces 12 deg away (the doubt is 15 deg): every blade
    point keeps the standoff from the real blades (without the margin a tip 3 m across came 0.6 m
    nearer); the hub point, on the yaw's axis, is where it always was."""
    config = PlanningConfig(standoff=3.0, rotor_plane="perpendicular")
    estimate = TurbineModel(hub_height=8.0, blade_length=4.5, facing_yaw=0.0, phase=math.radians(30.0),
                            facing_uncertainty=math.radians(config.rotor_yaw_margin_deg))
    plan = plan_inspection(estimate, config)
    flat = plan_inspection(dataclasses.replace(estimate, facing_uncertainty=0.0), config)
    assert plan.waypoints[0].position == pytest.approx(flat.waypoints[0].position)
    for yaw_deg in (-12.0, 12.0):
        real = dataclasses.replace(estimate, facing_yaw=math.radians(yaw_deg), facing_uncertainty=0.0)
        for with_margin, p in ((True, plan), (False, flat)):
            blades = [w for w in p.waypoints if w.kind in (WaypointKind.BLADE_MID, WaypointKind.BLADE_TIP)]
            nearest = min(float(real.distance(np.asarray(w.position)[None, :])[0]) for w in blades)
            if with_margin:
                assert nearest > config.standoff - 0.05, (yaw_deg, nearest)
            else:
                assert nearest < config.standoff - 0.4, (yaw_deg, nearest)  # what the margin is for


def test_the_close_views_follow_the_first_hub_point_at_its_depth():
    turbine = TurbineModel(hub_height=6.0, blade_length=3.5, facing_yaw=0.0, phase=math.pi / 2)
    config = PlanningConfig()  # the views as configured by default: at the hub point, 0.8 m below, above
    plan = plan_inspection(turbine, config, home=(11.0, 0.0, 6.0))
    kinds = [w.kind for w in plan.waypoints]
    assert kinds[:5] == [WaypointKind.HUB] + [WaypointKind.VIEW] * 3 + [WaypointKind.BLADE_MID]
    assert kinds.count(WaypointKind.VIEW) == 3
    hub = np.asarray(plan.waypoints[0].position)
    offsets = [np.asarray(w.position) - hub for w in plan.waypoints[1:4]]
    assert [tuple(np.round(o, 9)) for o in offsets] == [(0.0, 0.0, 0.0), (0.0, 0.0, -0.8), (0.0, 0.0, 0.8)]
    assert not any(w.capture for w in plan.waypoints[1:4])  # frames for the measurement, not photos
    assert all(w.yaw == plan.waypoints[0].yaw for w in plan.waypoints[1:4])
    check_plan(plan, config, home=(11.0, 0.0, 6.0), start=(11.0, 0.0, 6.0))
    # the blade pattern after them is the paper's
    paper = plan_inspection(turbine, paper_pattern(), home=(11.0, 0.0, 6.0))
    assert [w.position for w in plan.waypoints[4:]] == [w.position for w in paper.waypoints[1:]]


def test_a_continued_plan_keeps_what_was_flown_and_replans_the_blades_on_the_turned_rotor():
    """The plan faced the line of sight; the rotor faces 12 deg away. Re-planned after the views on
    the measured plane (4 deg of doubt), every blade point keeps the standoff from the true rotor,
    where the first plan's tip points come nearer than its 3.6 m (3 m + the doubt's margin)."""
    true = TurbineModel(hub_height=6.0, blade_length=3.5, facing_yaw=math.radians(12.0), phase=math.pi / 2,
                        facing_uncertainty=math.radians(4.0))
    believed = facing(true, [1.0, 0.0, 0.0], math.radians(15.0))  # the same hub, facing +x
    assert believed.hub == pytest.approx(true.hub)
    config = PlanningConfig()
    home = (11.0, 0.0, 6.0)
    first = plan_inspection(believed, config, home=home)
    resume = 4  # after the hub and three views
    refined = continued_plan(first, facing(believed, true.normal, math.radians(4.0)), config, home, resume)
    assert refined.waypoints[:resume] == first.waypoints[:resume]
    assert [w.kind for w in refined.waypoints[resume:resume + 3]] == [WaypointKind.BLADE_MID, WaypointKind.BLADE_TIP,
                                                                       WaypointKind.TRANSIT]
    assert WaypointKind.VIEW not in [w.kind for w in refined.waypoints[resume:]]
    assert refined.waypoints[-1].kind is WaypointKind.HOME
    blade_points = [w for w in refined.waypoints[resume:] if w.kind in (WaypointKind.BLADE_MID, WaypointKind.BLADE_TIP)]
    assert len(blade_points) == 6
    assert np.min(true.distance(np.array([w.position for w in blade_points]))) >= 3.0 - 1e-6
    facing_rotor = math.atan2(-true.normal[1], -true.normal[0])
    assert all(abs(math.remainder(w.yaw - facing_rotor, 2 * math.pi)) < 1e-9 for w in blade_points)
    first_blades = [w for w in first.waypoints if w.kind in (WaypointKind.BLADE_MID, WaypointKind.BLADE_TIP)]
    assert np.min(true.distance(np.array([w.position for w in first_blades]))) < 3.0 + 3.5 * math.sin(math.radians(15))
    check_plan(dataclasses.replace(refined, waypoints=refined.waypoints[resume:]), config, home=home,
               start=first.waypoints[resume - 1].position)
    with pytest.raises(ValueError, match="resume index"):
        continued_plan(first, believed, config, home, len(first.waypoints) + 1)
