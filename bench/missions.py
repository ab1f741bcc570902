"""Benchmark: N whole missions on random scenarios (make bench-mission; issue 8: success >= 95 %, no
clearance violation in any run). Each run is `run_mission --scenario random --seed N` into
DIR/missions/seed_<N>/; the success rate and the distributions of the summary figures are printed,
written to DIR/missions.json and, with --doc, added as a row to the whole-missions table of
docs/benchmarks.md (above its marker line).

Run: .build/ws/devel/env.sh .build/venv/bin/python bench/missions.py --out .build/bench [--runs 20] [--first-seed 1]
     [--doc docs/benchmarks.md]
(--summarise aggregates the seed folders a stopped run left.) A mission takes 5-25 minutes here, so
run_mission's progress line is passed on every `--progress` seconds (30), and its whole output is
kept in DIR/missions/seed_<N>/run_mission.log.
"""

import argparse
import datetime
import json
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

from wind_turbine_inspection.progress import run_with_progress

FIGURES = ("max_waypoint_error_m", "min_clearance_m", "slam_ate_rmse_m", "duration_sim_s", "wall_s")
ROW_MARKER = "<!-- bench/missions.py: new rows go above this line -->"


def aggregate(summaries, args, runs_planned: int) -> dict:
    """The success rate, the clearance checks and the figures' distributions over the runs so far."""
    success = [bool(s.get("success")) for s in summaries]
    limit = args.standoff - args.clearance_margin
    violations = [s["seed"] for s in summaries if s.get("min_clearance_m") is not None and s["min_clearance_m"] < limit]
    unsafe = [s["seed"] for s in summaries
              if s.get("min_clearance_m") is not None and s["min_clearance_m"] < args.min_clearance]
    stats = {}
    for key in FIGURES:
        values = [s[key] for s in summaries if isinstance(s.get(key), (int, float))]
        if values:
            stats[key] = {"median": float(np.median(values)), "p95": float(np.percentile(values, 95)),
                          "min": float(np.min(values)), "max": float(np.max(values))}
    return {"runs": len(summaries), "runs_planned": runs_planned,
            "success_rate": sum(success) / len(success) if success else float("nan"), "clearance_limit_m": limit,
            "clearance_violations": violations, "min_clearance_m": args.min_clearance,
            "below_min_clearance": unsafe, "figures": stats,
            "failures": {s["seed"]: s.get("abort_reason") for s in summaries if not s.get("success")}}


def read_summary(out: Path, seed: int, stderr: str = "") -> dict:
    summary_path = out / "summary.json"
    summary = json.loads(summary_path.read_text()) if summary_path.is_file() else {
        "success": False, "abort_reason": stderr[-300:] or "no summary.json"}
    summary["seed"] = seed
    version = out / "code_version.txt"  # the bench's commit when this seed flew (a --summarise row names it)
    summary["code_version"] = version.read_text().strip() if version.is_file() else "unknown"
    return summary


def table_row(result: dict, summaries, command: str) -> str:
    """The row of docs/benchmarks.md's whole-missions table for these runs."""
    def seeds(listed):
        named = [f"seed {s['seed']}: {s['min_clearance_m']:.2f} m" for s in summaries if s["seed"] in listed]
        return f"{len(listed)} of {len(summaries)}" + (f" ({', '.join(named)})" if named else "")

    def pair(key, first, second, unit="m", digits=2):
        stat = result["figures"].get(key)
        return "-" if stat is None else f"{stat[first]:.{digits}f} / {stat[second]:.{digits}f} {unit}"

    ok = sum(bool(s.get("success")) for s in summaries)
    failed = "; ".join(f"seed {seed}: {reason}" for seed, reason in result["failures"].items())
    cells = [datetime.datetime.now().strftime("%Y-%m-%d %H:%M"), f"`{command}`", str(len(summaries)),
             f"**{ok}/{len(summaries)}**" + (f" ({failed})" if failed else ""),
             seeds(result["clearance_violations"]), seeds(result["below_min_clearance"]),
             pair("max_waypoint_error_m", "median", "max"), pair("min_clearance_m", "median", "min"),
             pair("slam_ate_rmse_m", "median", "max", digits=3), pair("wall_s", "median", "max", "s", 0)]
    return "| " + " | ".join(cells) + " |"


def add_row(doc: Path, row: str) -> bool:
    text = doc.read_text()
    if ROW_MARKER not in text:
        print(f"missions: {doc} has no line {ROW_MARKER}; not written", file=sys.stderr)
        return False
    doc.write_text(text.replace(ROW_MARKER, row + "\n" + ROW_MARKER, 1))
    return True


def git_commit() -> str:
    result = subprocess.run(["git", "-C", str(Path(__file__).resolve().parent), "describe", "--always", "--dirty"],
                            capture_output=True, text=True)
    return result.stdout.strip() or "unknown commit"


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--out", required=True, type=Path)
    parser.add_argument("--runs", type=int, default=20)
    parser.add_argument("--first-seed", type=int, default=1)
    parser.add_argument("--standoff", type=float, default=3.0, help="the planner's standoff, for the clearance check")
    parser.add_argument("--clearance-margin", type=float, default=0.3)
    # run_mission's own default (900 s) is for a user at a quiet machine; the long random missions fly
    # 450-530 s of simulated time, and a busy machine runs them at half speed (seed 14, 2026-12-21)
    parser.add_argument("--timeout", type=float, default=2400.0, help="wall seconds a mission may take")
    parser.add_argument("--min-clearance", type=float, default=1.5,
                        help="the planner's min_clearance (config/planning.yaml)")
    parser.add_argument("--summarise", action="store_true",
                        help="only aggregate the seed_<N>/ folders already in --out (a run that was stopped)")
    parser.add_argument("--doc", type=Path, help="add the result as a row of this markdown file's missions table")
    parser.add_argument("--progress", type=float, default=30.0, help="seconds between the missions' progress lines")
    args = parser.parse_args()
    command = " ".join(["bench/missions.py", "--out", str(args.out)] + (
        ["--summarise"] if args.summarise else ["--runs", str(args.runs), "--first-seed", str(args.first_seed)]))
    version = git_commit()
    folder = args.out / "missions"
    folder.mkdir(parents=True, exist_ok=True)
    summaries = []
    started = time.monotonic()
    if args.summarise:
        seeds = sorted(int(p.name.split("_")[1]) for p in folder.glob("seed_*") if (p / "summary.json").is_file())
        summaries = [read_summary(folder / f"seed_{seed}", seed) for seed in seeds]
    for k in range(0 if args.summarise else args.runs):
        seed = args.first_seed + k
        out = folder / f"seed_{seed}"
        out.mkdir(parents=True, exist_ok=True)
        (out / "code_version.txt").write_text(version + "\n")
        _, stderr = run_with_progress(["rosrun", "wind_turbine_inspection", "run_mission", "--scenario", "random",
                                    "--seed", str(seed), "--out", str(out), "--timeout", str(args.timeout)],
                                   out / "run_mission.log", f"missions: seed {seed} ({k + 1}/{args.runs}): ",
                                   args.progress)
        summary = read_summary(out, seed, stderr)
        summaries.append(summary)
        ok = sum(bool(s.get("success")) for s in summaries)
        print(f"missions: seed {seed}: {'success' if summary.get('success') else 'FAILED'} "
              f"(clearance {summary.get('min_clearance_m')}, waypoint error {summary.get('max_waypoint_error_m')}, "
              f"{summary.get('abort_reason') or ''}); {ok}/{len(summaries)} so far, "
              f"{time.monotonic() - started:.0f} s elapsed", flush=True)
        # after every run, so a stopped benchmark still leaves its figures
        (args.out / "missions.json").write_text(json.dumps(aggregate(summaries, args, args.runs), indent=2) + "\n")
    if not summaries:
        print("missions: no runs", file=sys.stderr)
        return 2
    result = aggregate(summaries, args, len(summaries) if args.summarise else args.runs)
    (args.out / "missions.json").write_text(json.dumps(result, indent=2) + "\n")
    print(f"missions: success {round(result['success_rate'] * len(summaries))}/{len(summaries)} "
          f"({100 * result['success_rate']:.0f} %), clearance below {result['clearance_limit_m']:g} m (standoff - "
          f"margin) in runs {result['clearance_violations'] or 'none'}, below the planner's {args.min_clearance:g} m "
          f"in runs {result['below_min_clearance'] or 'none'}")
    for key, stat in result["figures"].items():
        print(f"  {key}: median {stat['median']:.3f}, p95 {stat['p95']:.3f}, min {stat['min']:.3f}, "
              f"max {stat['max']:.3f}")
    versions = sorted({s["code_version"] for s in summaries})
    if args.doc and add_row(args.doc, table_row(result, summaries, f"{command} at {', '.join(versions)}")):
        print(f"missions: a row added to {args.doc}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
