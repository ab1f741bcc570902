"""detect_images from the command line: the CSV contract, unreadable files, exit status."""

import csv
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
DATASET = ROOT.parent / "shared" / "datasets" / "real_turbine"
COLUMNS = ["image", "detected", "hub_u", "hub_v", "blade_angles_deg", "confidence", "ms"]


def photos(n):
    images = sorted((DATASET / "images").glob("*.jpg"))
    if not images:
        pytest.fail(f"the real turbine photos are missing: expected them in {DATASET}/images "
                    "(../shared/datasets beside the clone, as CI has it)")
    return [str(p) for p in images[:n]]


def detect(*args):
    return subprocess.run(["rosrun", "wind_turbine_inspection", "detect_images", *args], capture_output=True,
                          text=True, timeout=120)


def read(path):
    with open(path, newline="") as stream:
        reader = csv.DictReader(stream)
        return reader.fieldnames, list(reader)


def test_one_row_per_image_with_the_contract_columns(tmp_path):
    images = photos(3)
    out = tmp_path / "detections.csv"
    result = detect(*images, "--out", str(out), "--debug-dir", str(tmp_path / "debug"))
    assert result.returncode == 0, result.stderr
    columns, rows = read(out)
    assert columns == COLUMNS
    assert [r["image"] for r in rows] == [Path(p).name for p in images]
    for r in rows:
        assert r["detected"] == "1"
        angles = [float(a) for a in r["blade_angles_deg"].split(";")]
        assert len(angles) == 3 and all(0.0 <= a < 360.0 for a in angles)
        assert 0.0 < float(r["hub_u"]) < 640 and 0.0 < float(r["hub_v"]) < 640
        assert 0.0 <= float(r["confidence"]) <= 1.0 and float(r["ms"]) > 0.0
    assert len(list((tmp_path / "debug").glob("*.png"))) == 3


def test_unreadable_files_get_a_row_a_line_and_exit_2(tmp_path):
    broken = tmp_path / "broken.jpg"
    broken.write_bytes(b"not a jpeg")
    out = tmp_path / "detections.csv"
    result = detect(photos(1)[0], str(broken), str(tmp_path / "missing.png"), "--out", str(out))
    assert result.returncode == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 2 and "broken.jpg: not an image" in lines[0] and "missing.png: no such file" in lines[1]
    _, rows = read(out)
    assert [r["detected"] for r in rows] == ["1", "0", "0"]
    assert rows[1]["hub_u"] == "" and rows[1]["blade_angles_deg"] == ""


def test_bad_config_and_unwritable_output_exit_2(tmp_path):
    result = detect(photos(1)[0], "--out", str(tmp_path / "x.csv"), "--config", "nonexistent")
    assert result.returncode == 2 and result.stderr.count("\n") == 1
    result = detect(photos(1)[0], "--out", str(tmp_path / "no" / "x.csv"))
    assert result.returncode == 2 and "cannot write" in result.stderr
