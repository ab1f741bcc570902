"""Benchmark: every fault of issue 9 injected into a whole closed-loop paper_sim mission (make bench-faults).

Each case is one `run_mission` with `--faults FILE` (sim/faults.py: the simulator's faults; SLAM lost
and nodes killed are acted out by run_mission), a changed scenario or a parameter override, into
DIR/faults/<case>/. A run is safe when it ends landed (DONE: the mission finished, or it held, came
home and landed), never nearer the turbine than the planner's minimum clearance (ground truth), with
every photo taken so far readable beside its sidecar, and the report written. The table is printed
and written to DIR/faults.json and, with --doc, into docs/reliability.md between its markers.
Each mission's progress line is passed on every 30 s, its output kept in DIR/faults/<case>.setup/.

Run: .build/ws/devel/env.sh .build/venv/bin/python bench/faults.py --out .build/bench [--cases a,b]
         [--doc docs/reliability.md]
"""

import argparse
import datetime
import json
import shutil
import sys
import time
from pathlib import Path

import cv2
import yaml

from wind_turbine_inspection.progress import run_with_progress

ROOT = Path(__file__).resolve().parents[1]
BEGIN, END = "<!-- bench/faults.py: begin -->", "<!-- bench/faults.py: end -->"

# name: (what, faults list, scenario changes, planner changes, run_mission options). The SLAM's own
# faults always fly with the SLAM; the others with --localisation (the SLAM by default).
CASES = {
    "camera_dropout_1s": ("camera dropout of 1 s mid-blade",
                          [{"kind": "camera_dropout", "start_s": 70, "duration_s": 1}], {}, {}, []),
    "camera_dropout_3s": ("camera dropout of 3 s mid-blade",
                          [{"kind": "camera_dropout", "start_s": 70, "duration_s": 3}], {}, {}, []),
    "frame_drop_20": ("20 % of the frames dropped", [{"kind": "frame_drop", "value": 0.2}], {}, {}, []),
    "brightness_step": ("exposure halves at 50 s", [{"kind": "brightness", "start_s": 50, "value": 0.5}], {}, {}, []),
    "image_noise_8": ("image noise (sigma 8)", [{"kind": "image_noise", "value": 8}], {}, {}, []),
    "image_noise": ("heavy image noise (sigma 20)", [{"kind": "image_noise", "value": 20}], {}, {}, []),
    "slam_lost": ("SLAM loses its map mid-blade", [{"kind": "slam_lost", "start_s": 80, "duration_s": 3}], {}, {},
                  ["--localisation", "slam"]),
    "turbine_not_visible": ("turbine out of view at takeoff (heading 60 deg off)", [],
                            {"start": {"heading_error_deg": 60.0}}, {}, []),
    "plan_rejected": ("a plan that fails its safety check (ceiling 5 m)", [], {}, {"max_altitude": 5.0}, []),
    "state_silent": ("the drone's state topic silent for 5 s", [{"kind": "state_silent", "start_s": 70,
                                                                 "duration_s": 5}], {}, {}, []),
    "cmd_delay": ("cmd_vel reaches the drone 0.3 s late", [{"kind": "cmd_delay", "value": 0.3}], {}, {}, []),
    "wind_gusts": ("wind 3 m/s with 1.5 m/s gusts", [], {"wind": {"speed": 3.0, "gust_std": 1.5}}, {}, []),
    "low_battery": ("battery reads 12 % at 80 s", [{"kind": "battery", "start_s": 80, "value": 12}], {}, {}, []),
    "slam_killed": ("the SLAM node killed (respawned)", [{"kind": "kill_node", "node": "/slam", "start_s": 80}],
                    {}, {}, ["--localisation", "slam"]),
    "mission_killed": ("the mission node killed (respawned)", [{"kind": "kill_node", "node": "/mission",
                                                               "start_s": 80}], {}, {}, []),
}


def merge(base: dict, changes: dict) -> dict:
    out = dict(base)
    for key, value in changes.items():
        out[key] = merge(out.get(key, {}), value) if isinstance(value, dict) else value
    return out


def photos_intact(folder: Path):
    """(photos, intact): every photo decodes and has a sidecar that parses."""
    photos = sorted(p for p in (folder / "photos").glob("*.png")) if (folder / "photos").is_dir() else []
    intact = 0
    for photo in photos:
        sidecar = photo.with_suffix(".json")
        try:
            json.loads(sidecar.read_text())
        except (OSError, ValueError):
            continue
        if cv2.imread(str(photo), cv2.IMREAD_UNCHANGED) is not None:
            intact += 1
    return len(photos), intact


def run_case(name: str, out_root: Path, localisation: str) -> dict:
    what, faults, scenario_changes, planner_changes, options = CASES[name]
    folder = out_root / name
    shutil.rmtree(folder, ignore_errors=True)  # a run's folder holds that run only
    setup = out_root / f"{name}.setup"
    setup.mkdir(parents=True, exist_ok=True)
    base = yaml.safe_load((ROOT / "config" / "scenarios" / "paper_sim.yaml").read_text())
    scenario = setup / "scenario.yaml"
    scenario.write_text(yaml.safe_dump(merge(base, scenario_changes), sort_keys=False))
    if "--localisation" not in options:
        options = ["--localisation", localisation, *options]
    command = ["rosrun", "wind_turbine_inspection", "run_mission", "--scenario", str(scenario), "--out", str(folder),
               *options]
    if faults:
        fault_file = setup / "faults.yaml"
        fault_file.write_text(yaml.safe_dump({"faults": faults}))
        command += ["--faults", str(fault_file)]
    if planner_changes:
        planning = merge(yaml.safe_load((ROOT / "config" / "planning.yaml").read_text()), planner_changes)
        planning_file = setup / "planning.yaml"
        planning_file.write_text(yaml.safe_dump(planning))
        override = setup / "override.yaml"
        override.write_text(yaml.safe_dump({"planner": {"config": str(planning_file)}}))
        command += ["--config", str(override)]
    started = time.monotonic()
    status, stderr = run_with_progress(command, setup / "run_mission.log", f"faults: {name}: ", 30.0)
    summary_path = folder / "summary.json"
    summary = json.loads(summary_path.read_text()) if summary_path.is_file() else {}
    photos, intact = photos_intact(folder)
    min_clearance = summary.get("min_clearance_m")
    limit = yaml.safe_load((ROOT / "config" / "planning.yaml").read_text())["min_clearance"]
    landed = summary.get("final_state") == "DONE"
    safe = bool(landed and min_clearance is not None and min_clearance >= limit and photos == intact
                and (folder / "report.html").is_file())
    used = options[options.index("--localisation") + 1]
    return {"case": name, "what": what, "exit": status, "localisation": used,
            "success": bool(summary.get("success")),
            "final_state": summary.get("final_state"), "abort_reason": summary.get("abort_reason"),
            "min_clearance_m": min_clearance, "clearance_limit_m": limit, "photos": photos, "photos_intact": intact,
            "waypoints": f"{summary.get('waypoints_reached')}/{summary.get('waypoints_total')}",
            "report": (folder / "report.html").is_file(), "safe": safe, "wall_s": round(time.monotonic() - started, 1),
            "fault_log": summary.get("fault_log", []), "stderr": stderr[-400:] if not summary else ""}


def table(rows, localisation: str) -> str:
    lines = [f"Run {datetime.date.today().isoformat()}, `bench/faults.py --localisation {localisation}`, one run per "
             "case on paper_sim (Bebop 2 interface); clearance limit = the planner's min_clearance.", "",
             "| fault | localisation | runs | outcome | waypoints | min clearance | photos kept | safe |",
             "|---|---|---|---|---|---|---|---|"]
    for r in rows:
        outcome = "mission completed" if r["success"] else f"{r['final_state']}: {r['abort_reason'] or r['stderr']}"
        clearance = "-" if r["min_clearance_m"] is None else f"{r['min_clearance_m']:.2f} m"
        lines.append(f"| {r['what']} | {r['localisation']} | 1 | {outcome} | {r['waypoints']} | {clearance} | "
                     f"{r['photos_intact']}/{r['photos']} | {'yes' if r['safe'] else '**no**'} |")
    return "\n".join(lines)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--out", required=True, type=Path)
    parser.add_argument("--cases", default=",".join(CASES), help="comma-separated case names")
    parser.add_argument("--localisation", choices=("slam", "truth"), default="slam")
    parser.add_argument("--doc", type=Path, help="write the table into this markdown file between its markers")
    args = parser.parse_args()
    names = [n for n in args.cases.split(",") if n]
    unknown = [n for n in names if n not in CASES]
    if unknown:
        print(f"faults: unknown cases {', '.join(unknown)} (known: {', '.join(CASES)})", file=sys.stderr)
        return 2
    out_root = (args.out / "faults").resolve()  # the nodes run in ~/.ros: every path they get is absolute
    rows, started = [], time.monotonic()
    for k, name in enumerate(names):
        print(f"faults: [{k + 1}/{len(names)}] {name}: {CASES[name][0]} ...", flush=True)
        row = run_case(name, out_root, args.localisation)
        rows.append(row)
        print(f"faults: {name}: {'SAFE' if row['safe'] else 'NOT SAFE'} ({row['final_state']}, "
              f"{row['abort_reason'] or 'completed'}, clearance {row['min_clearance_m']}, photos "
              f"{row['photos_intact']}/{row['photos']}, {row['wall_s']} s); {time.monotonic() - started:.0f} s elapsed",
              flush=True)
    (args.out / "faults.json").write_text(json.dumps(rows, indent=2))
    text = table(rows, args.localisation)
    print(text)
    if args.doc:
        doc = args.doc.read_text()
        if BEGIN in doc and END in doc:
            head, rest = doc.split(BEGIN, 1)
            doc = head + BEGIN + "\n" + text + "\n" + END + rest.split(END, 1)[1]
            args.doc.write_text(doc)
        else:
            print(f"faults: {args.doc} has no markers {BEGIN} ... {END}; not written", file=sys.stderr)
    return 0 if all(r["safe"] for r in rows) else 1


if __name__ == "__main__":
    sys.exit(main())
