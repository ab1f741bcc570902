"""report.html in a real headless browser (Debian's Chromium through Selenium): it loads, every image
resolves, every section is there; the screenshot is kept as a test artefact."""

import json
import math
import os
import shutil
from pathlib import Path

import numpy as np
import pytest
import yaml

from wind_turbine_inspection.report.html_report import write_report
from wind_turbine_inspection.report.mission_log import MissionLog
from wind_turbine_inspection.report.photos import PhotoStore
from wind_turbine_inspection.report.summary import new_summary, write_summary
from wind_turbine_inspection.sim.dataset import world_description
from wind_turbine_inspection.sim.scenario import load_scenario
from wind_turbine_inspection.sim.world import build_world

ARTIFACTS = Path(os.environ.get("WTI_TEST_ARTIFACTS", "/tmp/wind_turbine_inspection_test_artifacts"))


def run_folder(folder: Path) -> Path:
    """A small but complete run, written the way run_mission and the mission write theirs."""
    world = build_world(load_scenario("paper_sim"))
    description = world_description(world)
    (folder / "world.json").write_text(json.dumps(description))
    summary = new_summary("paper_sim", 1)
    summary.update(success=True, waypoints_total=3, waypoints_reached=3, photos=2, min_clearance_m=2.6,
                   max_waypoint_error_m=0.08, defects_total=3, defects_photographed=1, duration_sim_s=40.0,
                   wall_s=12.0)
    write_summary(folder, summary)
    plan = {"frame_id": "map", "waypoints": [
        {"kind": "HUB", "blade": -1, "capture": True, "position": [7.0, 0.0, 6.0], "yaw_deg": 180.0},
        {"kind": "BLADE_TIP", "blade": 0, "capture": True, "position": [7.0, 0.0, 9.5], "yaw_deg": 180.0},
        {"kind": "HOME", "blade": -1, "capture": False, "position": [0.0, 0.0, 6.0], "yaw_deg": 180.0}]}
    (folder / "plan.yaml").write_text(yaml.safe_dump(plan))
    t = np.linspace(0, 40, 200)
    rows = np.column_stack([t, 11.08 - 4 * np.sin(t / 40 * math.pi), np.zeros_like(t), 6 * np.minimum(t / 10, 1),
                            np.zeros((200, 3)), np.ones(200)])
    np.savetxt(folder / "ground_truth.tum", rows, fmt="%.6f")
    log = MissionLog(folder)
    log.append("start", t=0.0)
    for k, text in enumerate(["IDLE -> TAKEOFF: start", "TAKEOFF -> CLIMB: confirmed", "CLIMB -> DETECT: up",
                              "DETECT -> PLAN: 3", "PLAN -> INSPECT: plan", "INSPECT -> LAND: done",
                              "LAND -> DONE: landed"]):
        log.append("transition", text=text, t=5.0 * k)
    log.append("refinement", success=True, message="rotor plane measured: yaw -1.4 deg from 2 blades", t=21.0)
    log.close()
    store = PhotoStore(folder)
    rng = np.random.default_rng(0)
    for kind, blade in (("HUB", -1), ("BLADE_TIP", 0)):
        store.save(rng.integers(0, 255, (120, 200, 3), dtype=np.uint8),
                   {"kind": kind, "blade": blade, "waypoint": 0, "slam_pose": {"position": [7.0, 0.0, 6.0]}})
    import cv2

    cv2.imwrite(str(folder / "detection.png"), rng.integers(0, 255, (90, 160, 3), dtype=np.uint8))
    return folder


def browser():
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    chromium, driver = shutil.which("chromium"), shutil.which("chromedriver")
    if not (chromium and driver):
        pytest.fail("Debian's chromium and chromium-driver are needed for this test (make setup installs them)")
    options = webdriver.ChromeOptions()
    options.binary_location = chromium
    for flag in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
                 "--disable-background-networking", "--disable-component-update", "--disable-sync",
                 "--no-first-run", "--window-size=1280,2400"):
        options.add_argument(flag)
    return webdriver.Chrome(service=Service(driver), options=options)


def test_the_report_loads_with_every_image_in_a_real_browser(tmp_path):
    folder = run_folder(tmp_path)
    path = write_report(folder)
    page = browser()
    try:
        page.get(path.as_uri())
        assert "Inspection report" in page.title
        text = page.find_element("tag name", "body").text
        for section in ("Summary", "Detection on the first frame", "Plan and flight", "Localisation", "Timeline",
                        "Photos", "Hub", "Blade 0", "Rotor plane from the close views at the hub: plan refined "
                        "(rotor plane measured: yaw -1.4 deg from 2 blades)"):
            assert section in text, f"the report lacks {section!r}"
        images = page.execute_script(
            "return Array.from(document.images).map(i => [i.alt, i.complete, i.naturalWidth]);")
        assert len(images) >= 6  # detection, three plots, two photos
        broken = [alt for alt, complete, width in images if not complete or width == 0]
        assert not broken, f"images that did not resolve: {broken}"
        links = page.execute_script("return Array.from(document.querySelectorAll('a')).map(a => a.href);")
        assert links and all(Path(link[len("file://"):]).is_file() for link in links)
        ARTIFACTS.mkdir(parents=True, exist_ok=True)
        page.save_screenshot(str(ARTIFACTS / "report.png"))
    finally:
        page.quit()
