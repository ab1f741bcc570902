"""bench/rotor_plane_closeup.py on paper_sim alone: the views rendered 1 m farther off (spread as
much) measure the plane, the JSON says which settings it ran with, and a setting that does not
exist or does not validate is refused with one line and exit 2."""

import json
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
BENCH = ROOT / "bench" / "rotor_plane_closeup.py"


def run(*args):
    return subprocess.run([sys.executable, str(BENCH), *args], capture_output=True, text=True, timeout=300)


def test_paper_sim_measured_from_views_farther_off(tmp_path):
    done = run("--out", str(tmp_path), "--scenarios", "0", "--standoff-margin", "1.0", "--set", "max_residual_deg=2.5")
    assert done.returncode == 0, done.stderr
    result = json.loads((tmp_path / "rotor_plane_closeup.json").read_text())
    assert result["summary"]["settings"] == {"max_residual_deg": 2.5}
    assert result["summary"]["standoff_margin_m"] == 1.0
    (row,) = result["rows"]
    assert row["scenario"] == "paper_sim" and row["ok"], row
    assert abs(row["measured_error_deg"]) < 1.5 and row["strength"] > 0.1, row


def test_bad_settings_are_refused_with_one_line(tmp_path):
    for setting in ("no_such_setting=1", "views=[[0, 0]]", "max_residual_deg"):
        done = run("--out", str(tmp_path), "--scenarios", "0", "--set", setting)
        assert done.returncode == 2, (setting, done.stdout, done.stderr)
        assert len(done.stderr.strip().splitlines()) == 1 and "--set" in done.stderr, done.stderr
    assert not (tmp_path / "rotor_plane_closeup.json").exists()
