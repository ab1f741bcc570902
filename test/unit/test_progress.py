"""progress.run_with_progress: a long subprocess's progress passed on now and then, all of its output kept."""

import sys

from wind_turbine_inspection.progress import run_with_progress


def test_progress_is_passed_on_now_and_then_and_the_output_is_kept(tmp_path, capsys):
    script = ("import sys, time\n"
              "for i in range(6):\n"
              "    print('t =', i, flush=True)\n"
              "    time.sleep(0.12)\n"
              "print('run_mission: a failure', file=sys.stderr)\n"
              "sys.exit(3)\n")
    status, stderr = run_with_progress([sys.executable, "-c", script], tmp_path / "run_mission.log",
                                       "missions: seed 3 (1/1): ", every_s=0.2)
    shown = [line for line in capsys.readouterr().out.splitlines() if line.startswith("missions: seed 3 (1/1): t =")]
    assert 1 <= len(shown) < 6  # passed on, but not every line
    assert (tmp_path / "run_mission.log").read_text().count("t =") == 6
    assert status == 3
    assert "a failure" in stderr and "a failure" in (tmp_path / "run_mission.err").read_text()
