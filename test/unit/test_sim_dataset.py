"""A scripted flight as a stream of samples: rates, order, headers, determinism."""

import numpy as np
import pytest

from wind_turbine_inspection.drones import load_adapter
from wind_turbine_inspection.sim.dataset import EPOCH, DatasetOptions, dataset_samples
from wind_turbine_inspection.sim.scenario import load_scenario
from wind_turbine_inspection.sim.sim_config import load_sim_config
from wind_turbine_inspection.sim.trajectories import make_trajectory
from wind_turbine_inspection.sim.world import build_world

SCENARIO = load_scenario("paper_sim")


def samples(interface="bebop2", **options):
    adapter = load_adapter(interface)
    trajectory = make_trajectory("hover", build_world(SCENARIO))
    return list(dataset_samples(SCENARIO, adapter, load_sim_config(), trajectory,
                                DatasetOptions(duration=1.0, camera_rate_hz=10.0, depth_rate_hz=5.0, **options)))


def test_streams_rates_and_order():
    stream = samples()
    kinds = [s.kind for s in stream]
    assert kinds[0] == "static"
    assert kinds.count("camera") == kinds.count("detection_truth") == 11  # 0.0, 0.1, ..., 1.0 s
    assert kinds.count("depth") == 6
    assert kinds.count("ground_truth") == 101
    assert kinds.count("odometry") == 6  # the Bebop's 5 Hz
    assert "navdata" not in kinds  # the Bebop's state comes without an altimeter
    stamps = [s.stamp for s in stream]
    assert stamps == sorted(stamps) and stamps[0] == EPOCH
    camera_stamps = {s.stamp for s in stream if s.kind == "camera"}
    assert all(s.stamp in camera_stamps for s in stream if s.kind == "depth")
    image = next(s.data for s in stream if s.kind == "camera")
    assert image.shape == (480, 856, 3) and image.dtype == np.uint8
    truth = next(s.data for s in stream if s.kind == "detection_truth")
    assert truth.rotor_in_view  # the hover view sees the whole rotor


def test_same_scenario_same_bytes():
    a = [s.data for s in samples() if s.kind == "camera"]
    b = [s.data for s in samples() if s.kind == "camera"]
    assert all(np.array_equal(x, y) for x, y in zip(a, b))
    assert not np.array_equal(a[0], a[1])  # noise and wander differ frame to frame


def test_tum_sim_has_no_odometry_and_an_ideal_camera():
    stream = samples("tum_sim")
    assert not any(s.kind == "odometry" for s in stream)
    assert next(s.data for s in stream if s.kind == "camera").shape == (360, 640, 3)


@pytest.mark.parametrize("interface", ["tum_sim", "ardrone2"])
def test_the_ardrone_navdata_carries_the_altimeter(interface):
    world = build_world(SCENARIO)
    climb = make_trajectory("inspection", world)
    stream = list(dataset_samples(SCENARIO, load_adapter(interface), load_sim_config(), climb,
                                  DatasetOptions(duration=12.0, camera_rate_hz=1.0, depth_rate_hz=0.0)))
    navdata = [s for s in stream if s.kind == "navdata"]
    assert len(navdata) == 61  # the simulator's state rate, 5 Hz, as sim_node sends it
    ground = world.takeoff.translation[2]
    for sample in navdata[::10]:
        body, body_velocity, height, t = sample.data
        assert height == pytest.approx(body.translation[2] - ground) and t == pytest.approx(sample.stamp - EPOCH)
    heights = [s.data[2] for s in navdata]
    assert heights[0] == pytest.approx(1.0, abs=0.01) and heights[-1] > heights[0] + 2.0  # the takeoff, the climb


@pytest.mark.parametrize("options, words", [(dict(depth_rate_hz=-1.0), "depth rate"),
                                             (dict(duration=-2.0), "duration"),
                                             (dict(camera_rate_hz=-5.0), "camera rate")])
def test_bad_options_are_refused(options, words):
    with pytest.raises(ValueError, match=words):
        DatasetOptions(**options)
