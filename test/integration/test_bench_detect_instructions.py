"""bench/detect_instructions.py from the command line: what it refuses (a count takes minutes under
valgrind: the commands in docs/benchmarks.md)."""

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def test_a_missing_image_is_refused_in_one_line(tmp_path):
    missing = tmp_path / "none.png"
    result = subprocess.run([sys.executable, str(ROOT / "bench" / "detect_instructions.py"), str(missing)],
                            capture_output=True, text=True, timeout=120)
    assert result.returncode == 2
    assert result.stderr.strip().splitlines() == [f"detect_instructions: no such image: {missing}"]
