"""bench/detect_real.py from the command line: the photos as they are, its JSON and CSV (the
transform sets take minutes: make bench, or the commands in docs/benchmarks.md)."""

import csv
import json
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
DATASET = ROOT.parent / "shared" / "datasets" / "real_turbine"


def test_the_real_photo_bench_writes_its_figures(tmp_path):
    if not (DATASET / "labels.csv").is_file():
        pytest.fail(f"the real turbine photos are missing: {DATASET} (../shared/datasets beside the clone)")
    result = subprocess.run([sys.executable, str(ROOT / "bench" / "detect_real.py"), "--transforms", "none",
                             "--out", str(tmp_path)], capture_output=True, text=True, timeout=600)
    assert result.returncode in (0, 1), result.stderr  # 1: a target missed (the time, on a slow machine)
    data = json.loads((tmp_path / "real_outdoor.json").read_text())
    identity = data["per_transform"]["identity"]
    assert identity["images"] == 53
    assert identity["detection_rate"] >= 0.95 and identity["hub_median_px"] <= 6.0
    assert [f for f in data["failures"] if not f.startswith("time")] == []
    with open(tmp_path / "real_outdoor.csv", newline="") as stream:
        rows = list(csv.DictReader(stream))
    assert len(rows) == 53 and {r["transform"] for r in rows} == {"identity"}


def test_an_unknown_transform_set_is_refused():
    result = subprocess.run([sys.executable, str(ROOT / "bench" / "detect_real.py"), "--transforms", "most"],
                            capture_output=True, text=True, timeout=120)
    assert result.returncode == 2 and "invalid choice" in result.stderr
