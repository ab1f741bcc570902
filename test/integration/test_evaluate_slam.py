"""evaluate_slam from the command line: a scored result with its plot and trajectory, and one clear
line with exit status 2 for bad arguments, a missing or corrupt bag and an unwritable output."""

import json
import subprocess

import pytest


def evaluate(*args, timeout=240):
    return subprocess.run(["rosrun", "wind_turbine_inspection", "evaluate_slam", *args], capture_output=True,
                          text=True, timeout=timeout)


@pytest.fixture(scope="module")
def hover_bag(tmp_path_factory):
    out = tmp_path_factory.mktemp("bags") / "hover.bag"
    result = subprocess.run(["rosrun", "wind_turbine_inspection", "record_dataset", "--scenario", "paper_sim",
                             "--trajectory", "hover", "--interface", "tum_sim", "--out", str(out), "--duration", "3",
                             "--camera-rate", "15", "--depth-rate", "15"], capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    return out


@pytest.mark.parametrize("mode", ["true", "scene", "constant"])
def test_scores_a_simulator_bag(tmp_path, hover_bag, mode):
    out = tmp_path / "result.json"
    result = evaluate("--bag", str(hover_bag), "--depth", mode, "--out", str(out), "--quiet")
    assert result.returncode == 0, result.stderr
    r = json.loads(out.read_text())
    for key in ("ate_se3_rmse_m", "ate_sim3_rmse_m", "scale", "scale_error", "rpe_frame", "rpe_1s", "lost_frames",
                "tracking_ms", "frames"):
        assert key in r, key
    assert set(r["tracking_ms"]) >= {"mean", "median", "p95"}
    assert r["depth_mode"] == mode and r["frames"] == 46 and r["lost_frames"] == 0
    assert r["ground_truth"]["topic"] == "/sim/ground_truth" and r["trajectory_frame"] == "base_link"
    if mode != "constant":
        assert r["ate_se3_rmse_m"] < 0.05
    if mode == "scene":  # the AR.Drone's navdata: altd the altimeter, rotX / rotY the attitude
        assert "navdata's altd (/ardrone/navdata)" in r["synthetic_depth"]["camera_height_source"]
        assert r["synthetic_depth"]["attitude"] == "navdata"
    assert (tmp_path / "result.png").stat().st_size > 10000
    assert len((tmp_path / "result.tum").read_text().splitlines()) >= 40


def test_bad_input_exits_2_with_one_line(tmp_path, hover_bag):
    corrupt = tmp_path / "corrupt.bag"
    corrupt.write_text("not a bag\n")
    out = str(tmp_path / "r.json")
    cases = [
        (["--bag", str(tmp_path / "none.bag"), "--out", out], "no such bag"),
        (["--bag", str(corrupt), "--out", out], "not a readable bag"),
        (["--bag", str(hover_bag), "--out", str(tmp_path / "no" / "r.json")], "cannot write"),
        (["--bag", str(hover_bag), "--out", out, "--depth", "magic"], "invalid choice"),
        (["--bag", str(hover_bag), "--out", out, "--depth", "constant", "--distance", "-3"], "positive"),
        (["--bag", str(hover_bag), "--out", out, "--depth-topic", "/none"], "no depth image topic /none"),
        (["--bag", str(hover_bag), "--out", out, "--gt-topic", "/none"], "no topic /none"),
        (["--bag", str(hover_bag), "--out", out, "--image-topic", "/sim/turbine"], "no sensor_msgs/Image"),
        (["--bag", str(hover_bag), "--out", out, "--blackout", "soon"], "START:DURATION"),
        (["--bag", str(hover_bag), "--out", out, "--navdata-topic", "/none"], "no ardrone_autonomy/Navdata topic"),
        (["--bag", str(hover_bag), "--out", out, "--height-source", "odometry"], "no driver odometry"),
        (["--out", out], "required"),
    ]
    for args, words in cases:
        result = evaluate(*args)
        assert result.returncode == 2, (args, result.stderr)
        assert result.stderr.count("\n") == 1 and words in result.stderr, (args, result.stderr)
    assert not (tmp_path / "r.json").exists()


@pytest.fixture(scope="module")
def bebop_bag(tmp_path_factory):
    out = tmp_path_factory.mktemp("bags") / "bebop.bag"
    result = subprocess.run(["rosrun", "wind_turbine_inspection", "record_dataset", "--scenario", "paper_sim",
                             "--trajectory", "inspection", "--interface", "bebop2", "--out", str(out), "--duration",
                             "4", "--camera-rate", "10", "--depth-rate", "2"], capture_output=True, text=True,
                            timeout=180)
    assert result.returncode == 0, result.stderr
    return out


def test_the_drivers_odometry_goes_to_the_tracker_unless_turned_off(tmp_path, bebop_bag):
    runs = {}
    for prior in ("auto", "off"):
        out = tmp_path / f"{prior}.json"
        result = evaluate("--bag", str(bebop_bag), "--depth", "scene", "--odometry-prior", prior, "--out", str(out),
                          "--quiet")
        assert result.returncode == 0, result.stderr
        runs[prior] = json.loads(out.read_text())
    with_odometry, without = runs["auto"], runs["off"]
    assert with_odometry["odometry_motion_prior"] is True and without["odometry_motion_prior"] is False
    # every frame but those before the first odometry sample (5 Hz) had it
    assert with_odometry["slam_offline"]["odometry_frames"] >= with_odometry["frames"] - 3
    assert without["slam_offline"]["odometry_frames"] == 0
    assert with_odometry["lost_frames"] == 0 and with_odometry["ate_se3_rmse_m"] < 0.05
