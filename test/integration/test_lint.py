"""The house rules that `make lint` checks, kept by `make test` too: catkin_lint without warnings and
ruff clean. (The -Wall -Wextra -Werror C++ build runs in `make lint` only, as it rebuilds.)"""

import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


def test_catkin_lint_reports_nothing():
    if shutil.which("catkin_lint") is None:
        pytest.fail("catkin_lint is not installed (Debian package catkin-lint): make setup installs it")
    # catkin_lint wants the folder named as the package: lint it through the workspace's link
    package = ROOT / ".build" / "ws" / "src" / "wind_turbine_inspection"
    result = subprocess.run(["catkin_lint", "-W2", "--strict", "--quiet", str(package)], capture_output=True, text=True)
    assert result.returncode == 0 and not result.stdout.strip(), result.stdout + result.stderr


def test_ruff_is_clean():
    result = subprocess.run([sys.executable, "-m", "ruff", "check", "--no-cache", str(ROOT)], capture_output=True,
                            text=True, cwd=ROOT)
    assert result.returncode == 0, result.stdout + result.stderr
