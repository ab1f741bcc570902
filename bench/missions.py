"""Benchmark: N whole missions on random scenarios (make bench-mission; issue 8: success >= 95 %, no
clearance violation in any run). Each run is `run_mission --scenario random --seed N` into
DIR/missions/seed_<N>/; the success rate and the distributions of the summary figures are printed
and written to DIR/missions.json.

Run: .build/ws/devel/env.sh .build/venv/bin/python bench/missions.py --out .build/bench [--runs 20] [--first-seed 1]
"""

import argparse
import json
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

FIGURES = ("max_waypoint_error_m", "min_clearance_m", "slam_ate_rmse_m", "duration_sim_s", "wall_s")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--out", required=True, type=Path)
    parser.add_argument("--runs", type=int, default=20)
    parser.add_argument("--first-seed", type=int, default=1)
    parser.add_argument("--standoff", type=float, default=3.0, help="the planner's standoff, for the clearance check")
    parser.add_argument("--clearance-margin", type=float, default=0.3)
    parser.add_argument("--min-clearance", type=float, default=1.5, help="the planner's min_clearance (config/planning.yaml)")
    args = parser.parse_args()
    folder = args.out / "missions"
    folder.mkdir(parents=True, exist_ok=True)
    summaries = []
    started = time.monotonic()
    for k in range(args.runs):
        seed = args.first_seed + k
        out = folder / f"seed_{seed}"
        result = subprocess.run(["rosrun", "wind_turbine_inspection", "run_mission", "--scenario", "random",
                                 "--seed", str(seed), "--out", str(out)], capture_output=True, text=True)
        summary_path = out / "summary.json"
        if summary_path.is_file():
            summary = json.loads(summary_path.read_text())
        else:
            summary = {"success": False, "abort_reason": result.stderr[-300:]}
        summary["seed"] = seed
        summaries.append(summary)
        ok = sum(bool(s.get("success")) for s in summaries)
        print(f"missions: seed {seed}: {'success' if summary.get('success') else 'FAILED'} "
              f"(clearance {summary.get('min_clearance_m')}, waypoint error {summary.get('max_waypoint_error_m')}, "
              f"{summary.get('abort_reason') or ''}); {ok}/{len(summaries)} so far, "
              f"{time.monotonic() - started:.0f} s elapsed", flush=True)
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
    result = {"runs": len(summaries), "success_rate": sum(success) / len(success), "clearance_limit_m": limit,
              "clearance_violations": violations, "min_clearance_m": args.min_clearance,
              "below_min_clearance": unsafe, "figures": stats,
              "failures": {s["seed"]: s.get("abort_reason") for s in summaries if not s.get("success")}}
    (args.out / "missions.json").write_text(json.dumps(result, indent=2) + "\n")
    print(f"missions: success {sum(success)}/{len(success)} ({100 * result['success_rate']:.0f} %), "
          f"clearance below {limit:g} m (standoff - margin) in runs {violations or 'none'}, below the planner's "
          f"{args.min_clearance:g} m in runs {unsafe or 'none'}")
    for key, s in stats.items():
        print(f"  {key}: median {s['median']:.3f}, p95 {s['p95']:.3f}, min {s['min']:.3f}, max {s['max']:.3f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
