"""The rotor plane measured again from a mission's close views, blade by blade: what each view saw.

A mission keeps its close views in <run>/views/ (PNG, and a JSON sidecar with the camera pose and
camera_info) and logs the refinement; plan.yaml holds the flown plan's rotor (hub, normal, blade
angles, length). This rebuilds the model the planner measured against (for a refined plan, turned
back by the yaw it measured), segments the views as the detector does and measures them as the
planner did, printing per view and blade the predicted axis and the line found (or why none), per
blade the planes' angle and lean, and the result; with --out, the views' masks with the predicted
and the found lines drawn.

Run: .build/ws/devel/env.sh .build/venv/bin/python bench/rotor_plane_from_run.py RUN_DIR [--out DIR]
     [--detection sim] [--planning FILE] [--drone bebop2]
"""

import argparse
import json
import math
import sys
from pathlib import Path
from types import SimpleNamespace

import cv2
import numpy as np
import yaml

from wind_turbine_inspection.detection import load_detector_config
from wind_turbine_inspection.detection.blade_axes import close_mask
from wind_turbine_inspection.detection.segmentation import segment
from wind_turbine_inspection.drones import load_adapter
from wind_turbine_inspection.geometry import PinholeCamera, Transform, rotate_xy
from wind_turbine_inspection.planning import load_planning_config
from wind_turbine_inspection.planning.estimate import turbine_from_plane
from wind_turbine_inspection.planning.rotor_plane import (
    CloseView,
    axis_from_planes,
    camera_tilt,
    line_counts,
    lines_in_view,
    measure_rotor_plane,
    view_plane,
)
from wind_turbine_inspection.report.mission_log import read_mission_log


def fail(message: str) -> int:
    print(f"rotor_plane_from_run: {message}", file=sys.stderr)
    return 2


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("run", type=Path)
    parser.add_argument("--out", type=Path, help="write the views' masks with the lines drawn here")
    parser.add_argument("--detection", default="sim", help="the detector configuration whose segmentation to use")
    parser.add_argument("--planning", default=None, help="the planning configuration (default planning.yaml)")
    parser.add_argument("--drone", default=None, help="the drone whose default camera to take when the views' "
                                                      "sidecars have no camera_info (runs before they kept it)")
    args = parser.parse_args()
    plan_path = args.run / "plan.yaml"
    if not plan_path.is_file():
        return fail(f"no {plan_path}")
    plan = yaml.safe_load(plan_path.read_text())
    if "rotor_normal" not in plan:
        return fail(f"{plan_path} has no rotor (written before session 15?)")
    events = read_mission_log(args.run)
    views_logged = [e for e in events if e.get("event") == "view" and e.get("file")]
    refinements = [e for e in events if e.get("event") == "refinement"]
    if not views_logged:
        return fail(f"{args.run} logs no close views")
    config = load_planning_config(args.planning)
    settings = config.rotor_plane_measurement
    normal = np.asarray(plan["rotor_normal"], dtype=float)
    if refinements and refinements[-1].get("success") and refinements[-1].get("yaw_change_deg") is not None:
        back = -math.radians(refinements[-1]["yaw_change_deg"])  # plan.yaml holds the refined rotor
        normal = np.array([*rotate_xy(float(normal[0]), float(normal[1]), back), 0.0])
    turbine = turbine_from_plane(plan["hub"], normal, [math.radians(a) for a in plan["blade_angles_deg"]],
                                 float(plan["blade_length"]), config, math.radians(config.rotor_yaw_margin_deg))
    segmentation = load_detector_config(args.detection).segmentation
    views, masks, cameras = [], [], []
    for event in views_logged:
        sidecar = json.loads((args.run / "views" / event["file"]).with_suffix(".json").read_text())
        if "camera_info" in sidecar:
            camera = PinholeCamera.from_camera_info(SimpleNamespace(**sidecar["camera_info"]))
        elif args.drone:
            camera = load_adapter(args.drone).default_camera()
        else:
            return fail(f"{event['file']}'s sidecar has no camera_info: give --drone")
        rgb = cv2.cvtColor(cv2.imread(str(args.run / "views" / event["file"])), cv2.COLOR_BGR2RGB)
        pose = sidecar["camera_pose"]
        camera_pose = Transform.from_xyz_quaternion(pose["position"], pose["orientation_xyzw"])
        mask = segment(rgb, segmentation)
        views.append(CloseView(camera_pose, mask))
        masks.append(close_mask(mask, settings.close_px))
        cameras.append(camera)
    camera = cameras[0]
    print(f"rotor_plane_from_run: {len(views)} views; the model faces {math.degrees(turbine.facing_yaw):.1f} deg, "
          f"blades at {', '.join(f'{math.degrees(a):.0f}' for a in turbine.blade_angles)} deg")
    lines = []
    for k, (view, mask) in enumerate(zip(views, masks)):
        seen = []
        drawn = cv2.cvtColor(mask, cv2.COLOR_GRAY2BGR)
        for i, (p, line) in enumerate(zip(*lines_in_view(turbine, camera, view, settings))):
            used = line_counts(line, settings)
            seen.append(line if used else None)
            if p is None:
                what = "not predicted in view (or along the tower)"
            elif line is None:
                what = f"predicted at {math.degrees(p.angle):.1f} deg: no line"
            else:
                what = (f"predicted at {math.degrees(p.angle):.1f} deg, line at {math.degrees(line.angle):.1f} deg, "
                        f"rms {line.rms_px:.2f} px" + ("" if used else " (too far off a line)"))
            print(f"  view {k} (tilt {math.degrees(camera_tilt(view.camera_pose)):.2f} deg) blade {i}: {what}")
            for item, colour in ((p, (0, 200, 255)), (line, (0, 255, 0) if used else (0, 0, 255))):
                if item is None:
                    continue
                origin = np.asarray(item.origin_uv if item is p else item.point_uv, dtype=float)
                direction = np.array([math.cos(item.angle), -math.sin(item.angle)])
                a, b = origin - 600 * direction, origin + 600 * direction
                cv2.line(drawn, tuple(int(v) for v in a), tuple(int(v) for v in b), colour, 1)
        lines.append(seen)
        if args.out:
            args.out.mkdir(parents=True, exist_ok=True)
            cv2.imwrite(str(args.out / f"view_{k}.png"), drawn)
    for i in range(turbine.n_blades):
        planes = [view_plane(camera, v.camera_pose, seen[i]) for v, seen in zip(views, lines) if seen[i] is not None]
        if len(planes) < 2:
            print(f"  blade {i}: seen in {len(planes)} view(s)")
            continue
        axis, spread = axis_from_planes(np.array(planes))
        lean = math.degrees(math.acos(min(1.0, abs(float(axis[2])))))
        print(f"  blade {i}: {len(planes)} views, planes {math.degrees(math.asin(spread)):.1f} deg apart, axis "
              f"{lean:.0f} deg from vertical")
    result = measure_rotor_plane(turbine, camera, views, settings)
    print(f"rotor_plane_from_run: {'used' if result.ok else 'not used'}: {result.reason}")
    if refinements:
        print(f"rotor_plane_from_run: in flight: {refinements[-1].get('message')}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
