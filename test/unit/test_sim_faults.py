"""The simulator's fault injection (issue 9): each fault acts in its window only, as documented."""

import numpy as np
import pytest

from wind_turbine_inspection.schema import ConfigError
from wind_turbine_inspection.sim.faults import FaultInjector, describe, fault_plan_from_mapping, runner_faults


def injector(*faults, seed=3):
    return FaultInjector(fault_plan_from_mapping({"faults": list(faults)}), seed=seed)


def test_camera_dropout_lasts_its_window():
    f = injector({"kind": "camera_dropout", "start_s": 10.0, "duration_s": 3.0})
    assert [f.camera_dropped(t) for t in (9.9, 10.0, 12.9, 13.0)] == [False, True, True, False]


def test_frame_drop_loses_about_its_fraction():
    f = injector({"kind": "frame_drop", "value": 0.2})
    dropped = np.mean([f.camera_dropped(k / 30.0) for k in range(3000)])
    assert 0.17 < dropped < 0.23


def test_brightness_and_noise_change_the_image_from_their_start():
    f = injector({"kind": "brightness", "start_s": 5.0, "value": 0.5}, {"kind": "image_noise", "start_s": 8.0,
                                                                         "value": 20.0})
    image = np.full((20, 30, 3), 200, np.uint8)
    assert f.corrupt(image, 1.0) is image
    assert np.all(f.corrupt(image, 6.0) == 100)
    noisy = f.corrupt(image, 9.0).astype(float)
    assert 90.0 < noisy.mean() < 110.0 and noisy.std() > 10.0


def test_state_silence_delay_and_battery():
    f = injector({"kind": "state_silent", "start_s": 2.0, "duration_s": 1.0}, {"kind": "cmd_delay", "value": 0.3},
                 {"kind": "battery", "start_s": 60.0, "value": 12.0})
    assert not f.state_silent(1.0) and f.state_silent(2.5) and not f.state_silent(3.5)
    assert f.cmd_delay(0.0) == 0.3
    assert f.battery(10.0, 80.0) == 80.0 and f.battery(61.0, 80.0) == 12.0 and f.battery(61.0, 5.0) == 5.0


def test_runner_faults_are_left_to_the_runner_and_described():
    plan = fault_plan_from_mapping({"faults": [{"kind": "kill_node", "node": "/slam", "start_s": 80},
                                               {"kind": "slam_lost", "start_s": 40, "duration_s": 3},
                                               {"kind": "frame_drop", "value": 0.1}]})
    assert [f.kind for f in runner_faults(plan)] == ["slam_lost", "kill_node"]
    assert "kill_node /slam at 80 s" in describe(plan)


@pytest.mark.parametrize("fault, key", [({"kind": "frame_drop", "value": 1.5}, "value"),
                                        ({"kind": "kill_node", "node": "slam"}, "node"),
                                        ({"kind": "battery", "value": -1}, "value"),
                                        ({"kind": "cmd_delay", "value": 9}, "value"),
                                        ({"kind": "camera_dropout", "start_s": -1}, "start_s"),
                                        ({"kind": "camera_dropout", "durasion_s": 1}, "durasion_s")])
def test_bad_fault_files_name_the_key(fault, key):
    with pytest.raises(ConfigError, match=key):
        fault_plan_from_mapping({"faults": [fault]})
