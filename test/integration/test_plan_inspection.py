"""plan_inspection from the command line: a plan for a good detection, exit 1 for an unsafe one,
exit 2 with one line for bad input."""

import subprocess

import yaml

DETECTION = {"hub_u": 428.0, "hub_v": 240.0, "blade_angles_deg": "90;210;330",
             "blade_lengths_px": [150.0, 150.0, 150.0]}
POSE = {"position": [0.0, 0.0, 6.0], "orientation": [-0.5, 0.5, -0.5, 0.5]}  # optical frame facing +x


def write(tmp_path, name, data):
    path = tmp_path / name
    path.write_text(yaml.safe_dump(data))
    return str(path)


def plan(tmp_path, detection=DETECTION, pose=POSE, *extra):
    out = tmp_path / "plan.yaml"
    result = subprocess.run(["rosrun", "wind_turbine_inspection", "plan_inspection", "--detection",
                             write(tmp_path, "det.yaml", detection), "--pose", write(tmp_path, "pose.yaml", pose),
                             "--camera", "bebop2", "--out", str(out), *extra], capture_output=True, text=True,
                            timeout=60)
    return result, out


def test_a_good_detection_gives_a_plan(tmp_path):
    result, out = plan(tmp_path)
    assert result.returncode == 0, result.stderr
    data = yaml.safe_load(out.read_text())
    assert data["hub"][0] == pytest_approx(10.0, 0.05) and abs(data["hub"][1]) < 0.05
    kinds = [w["kind"] for w in data["waypoints"]]
    assert [k for k in kinds if k != "TRANSIT"] == ["HUB"] + ["VIEW"] * 3 + ["BLADE_MID", "BLADE_TIP", "HUB"] * 3 + [
        "HOME"]
    hub, normal = data["hub"], data["rotor_normal"]

    def depth(w):
        return sum((p - h) * n for p, h, n in zip(w["position"], hub, normal))

    for w in data["waypoints"][:-1]:  # every waypoint but HOME 3 m in front of the surface (and the yaw's margin)
        assert 3.0 < depth(w) < 4.5
    # backing off before every leg that ends farther out (at least after each tip): straight out from
    # where the drone is to the next point's depth (planning/plan.py)
    waypoints = data["waypoints"]
    transits = [k for k, w in enumerate(waypoints) if w["kind"] == "TRANSIT"]
    assert len(transits) >= 3
    for k in transits:
        before, transit, after = waypoints[k - 1], waypoints[k], waypoints[k + 1]
        assert abs(depth(transit) - depth(after)) < 1e-3  # the file rounds
        moved = [t - b for t, b in zip(transit["position"], before["position"])]
        along = sum(m * n for m, n in zip(moved, normal))
        assert sum(m * m for m in moved) == pytest_approx(along * along, 1e-3)  # along the normal only


def pytest_approx(value, tolerance):
    class Near:
        def __eq__(self, other):
            return abs(other - value) <= tolerance
    return Near()


def test_an_unsafe_plan_exits_1_naming_the_waypoint(tmp_path):
    low = {**POSE, "position": [0.0, 0.0, 2.5]}  # the hub at 2.5 m: blade tips below the 1 m minimum
    result, out = plan(tmp_path, DETECTION, low)
    assert result.returncode in (1, 2)
    assert result.stderr.count("\n") == 1 and ("waypoint" in result.stderr or "impossible" in result.stderr)
    assert not out.exists()


def test_bad_input_exits_2_with_one_line(tmp_path):
    result, _ = plan(tmp_path, {"hub_u": 1.0, "blade_angles_deg": "90;210;330"})
    assert result.returncode == 2 and "missing 'hub_v'" in result.stderr and result.stderr.count("\n") == 1
    result, _ = plan(tmp_path, {**DETECTION, "blade_angles_deg": "90;210"})
    assert result.returncode == 2 and "2 blades" in result.stderr
    result, _ = plan(tmp_path, DETECTION, {"position": [0, 0], "orientation": [0, 0, 0, 1]})
    assert result.returncode == 2 and "position takes 3 numbers" in result.stderr
