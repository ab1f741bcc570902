"""Photos with sidecars and the mission log: atomic, whole, never overwritten, NaN-free."""

import json
import math

import cv2
import numpy as np
import pytest

from wind_turbine_inspection.report.mission_log import MissionLog, read_mission_log
from wind_turbine_inspection.report.photos import PhotoStore


def image():
    rgb = np.zeros((40, 60, 3), np.uint8)
    rgb[:10, :20] = (255, 0, 0)  # a red block top-left: shows which way the photo was turned
    return rgb


def test_photos_are_lossless_with_their_sidecar(tmp_path):
    store = PhotoStore(tmp_path)
    path = store.save(image(), {"kind": "BLADE_TIP", "blade": 1, "waypoint": 4, "stamp": 12.5,
                                "slam_pose": {"position": [1.0, math.nan, 3.0]}})
    assert path.name == "000_blade_tip_blade1.png"
    back = cv2.cvtColor(cv2.imread(str(path)), cv2.COLOR_BGR2RGB)
    assert np.array_equal(back, image())
    sidecar = json.loads(path.with_suffix(".json").read_text())
    assert sidecar["waypoint"] == 4 and sidecar["slam_pose"]["position"] == [1.0, None, 3.0]
    assert (sidecar["width"], sidecar["height"], sidecar["rotation_deg"]) == (60, 40, 0)
    assert sorted(p.name for p in path.parent.iterdir()) == ["000_blade_tip_blade1.json", "000_blade_tip_blade1.png"]


def test_an_inverted_mount_is_turned_upright(tmp_path):
    path = PhotoStore(tmp_path, rotation_deg=180).save(image(), {"kind": "HUB"})
    back = cv2.cvtColor(cv2.imread(str(path)), cv2.COLOR_BGR2RGB)
    assert np.array_equal(back, image()[::-1, ::-1])  # the red block now bottom-right
    with pytest.raises(ValueError):
        PhotoStore(tmp_path, rotation_deg=45)


def test_a_restarted_mission_appends_photos(tmp_path):
    PhotoStore(tmp_path).save(image(), {"kind": "HUB"})
    second = PhotoStore(tmp_path).save(image(), {"kind": "HUB"})
    assert second.name.startswith("001_")
    with pytest.raises(ValueError):
        PhotoStore(tmp_path).save(np.zeros((0, 0, 3), np.uint8), {})


def test_the_close_views_are_kept_apart_from_the_photos(tmp_path):
    PhotoStore(tmp_path).save(image(), {"kind": "HUB"})
    view = PhotoStore(tmp_path, subfolder="views").save(image(), {"kind": "view", "waypoint": 1})
    assert view.parent == tmp_path / "views" and view.name == "000_view.png"
    assert [p.name for p in (tmp_path / "photos").glob("*.png")] == ["000_hub.png"]


def test_the_log_keeps_every_event_and_survives_a_torn_line(tmp_path):
    log = MissionLog(tmp_path)
    log.append("transition", text="IDLE -> TAKEOFF: start", t=0.0)
    log.append("photo", waypoint=2, error=math.inf)
    log.close()
    with open(tmp_path / "mission_log.jsonl", "a") as stream:
        stream.write('{"event": "trans')  # the line a crash cut short
    events = read_mission_log(tmp_path)
    assert [e["event"] for e in events] == ["transition", "photo"] and events[1]["error"] is None
