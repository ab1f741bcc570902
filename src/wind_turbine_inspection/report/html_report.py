"""report.html: the page an inspector opens after a mission. Self-contained: the plots are drawn
with matplotlib and embedded (PNG data URIs), the photos as embedded thumbnails linking to the
full-size files beside the page.

Sections: the summary figures, the detection on the first frame, the plan and the flown path in
3D and in a frontal view (with what the close views at the hub measured of the rotor plane), SLAM
against ground truth on three axes with the RMSE, the state machine's timeline, and the photo
gallery grouped by blade (hub, mid, tip) with each photo's pose.
"""

from __future__ import annotations

import base64
import html
import io
import json
import math
import os
from pathlib import Path
from typing import Dict, List, Optional

import cv2
import numpy as np
import yaml

from wind_turbine_inspection.report.mission_log import read_mission_log
from wind_turbine_inspection.report.run_folder import write_bytes_atomic


def _figure_uri(figure) -> str:
    buffer = io.BytesIO()
    figure.savefig(buffer, format="png", dpi=90, bbox_inches="tight")
    import matplotlib.pyplot as plt

    plt.close(figure)
    return "data:image/png;base64," + base64.b64encode(buffer.getvalue()).decode()


def _thumbnail_uri(path: Path, width: int = 320) -> Optional[str]:
    image = cv2.imread(str(path), cv2.IMREAD_COLOR)
    if image is None:
        return None
    scale = width / image.shape[1]
    small = cv2.resize(image, (width, max(1, int(round(image.shape[0] * scale)))), interpolation=cv2.INTER_AREA)
    ok, jpeg = cv2.imencode(".jpg", small, [cv2.IMWRITE_JPEG_QUALITY, 85])
    return "data:image/jpeg;base64," + base64.b64encode(jpeg.tobytes()).decode() if ok else None


def _read_tum(path: Path) -> Optional[np.ndarray]:
    if not path.is_file():
        return None
    try:
        data = np.loadtxt(path, ndmin=2)
    except ValueError:
        return None
    return data if data.size and data.shape[1] == 8 else None


def _plots(folder: Path, summary: dict, plan: Optional[dict], world: Optional[dict]) -> Dict[str, str]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from wind_turbine_inspection.geometry import Transform

    out = {}
    truth = _read_tum(folder / "ground_truth.tum")
    estimate = _read_tum(folder / "slam_trajectory.tum")
    map_from_world = None
    if world is not None:
        map_from_world = Transform.from_xyz_yaw(world["takeoff"]["xyz"], world["takeoff"]["yaw"]).inverse()
    truth_map = map_from_world.apply(truth[:, 1:4]) if truth is not None and map_from_world is not None else None
    waypoints = np.array([w["position"] for w in plan["waypoints"]]) if plan else None

    # plan and flown path, 3D and frontal
    figure = plt.figure(figsize=(11, 4.6))
    ax3d = figure.add_subplot(1, 2, 1, projection="3d")
    front = figure.add_subplot(1, 2, 2)
    if world is not None and map_from_world is not None:
        from wind_turbine_inspection.evaluation.mission_evaluation import turbine_from_description

        turbine = turbine_from_description(world)
        hub = map_from_world.apply(turbine.hub)
        base = map_from_world.apply(np.asarray(turbine.base))
        for i in range(turbine.n_blades):
            tip = map_from_world.apply(turbine.blade_tip(i))
            ax3d.plot(*zip(hub, tip), color="0.3", linewidth=3)
            front.plot([hub[1], tip[1]], [hub[2], tip[2]], color="0.3", linewidth=3)
        ax3d.plot(*zip(base, hub), color="0.5", linewidth=4)
        front.plot([base[1], hub[1]], [base[2], hub[2]], color="0.5", linewidth=4, label="true turbine")
    if waypoints is not None:
        ax3d.plot(*waypoints.T, "o--", color="tab:orange", label="plan")
        front.plot(waypoints[:, 1], waypoints[:, 2], "o--", color="tab:orange", label="plan")
        for k, w in enumerate(waypoints):
            front.annotate(str(k), (w[1], w[2]), textcoords="offset points", xytext=(4, 4), fontsize=8)
    if truth_map is not None:
        ax3d.plot(*truth_map.T, color="tab:blue", linewidth=1, label="flown (ground truth)")
        front.plot(truth_map[:, 1], truth_map[:, 2], color="tab:blue", linewidth=1, label="flown (ground truth)")
    ax3d.set_xlabel("x (m)")
    ax3d.set_ylabel("y (m)")
    ax3d.set_zlabel("z (m)")
    ax3d.set_title("plan and flight, map frame")
    front.set_xlabel("y (m)")
    front.set_ylabel("z (m)")
    front.set_aspect("equal")
    front.invert_xaxis()  # as seen from the drone, facing +x
    front.set_title("frontal view (from the takeoff side)")
    front.legend(fontsize=8, loc="lower right")
    out["paths"] = _figure_uri(figure)

    # SLAM against ground truth, three axes
    figure, axes = plt.subplots(3, 1, figsize=(11, 6), sharex=True)
    if truth_map is not None:
        for k, name in enumerate("xyz"):
            axes[k].plot(truth[:, 0], truth_map[:, k], color="tab:blue", label="ground truth")
            if estimate is not None:
                axes[k].plot(estimate[:, 0], estimate[:, k + 1], "--", color="tab:red", label="SLAM")
            axes[k].set_ylabel(f"{name} (m)")
        axes[0].legend(fontsize=8)
    rmse = summary.get("slam_ate_rmse_m")
    axes[0].set_title(f"localisation against ground truth; ATE RMSE "
                      f"{'n/a' if rmse is None else f'{rmse:.3f} m'} ({summary.get('localisation', 'SLAM')})")
    axes[-1].set_xlabel("simulated time (s)")
    out["slam"] = _figure_uri(figure)

    # timeline of the state machine
    events = read_mission_log(folder)
    spans, current, since = [], "IDLE", None
    for e in events:
        if e["event"] == "transition" and "t" in e:
            for part in e["text"].split("; "):
                target = part.split(":")[0].split("->")[-1].strip()
                if since is not None:
                    spans.append((current, since, e["t"]))
                current, since = target, e["t"]
    end = max((e["t"] for e in events if "t" in e and e["event"] != "shutdown"), default=since or 0.0)
    if since is not None:
        spans.append((current, since, max(end, since + 0.1)))
    figure, ax = plt.subplots(figsize=(11, 2.6))
    names = []
    for state, start, stop in spans:
        if state not in names:
            names.append(state)
        ax.barh(names.index(state), stop - start, left=start, height=0.6)
    ax.set_yticks(range(len(names)))
    ax.set_yticklabels(names, fontsize=8)
    ax.set_xlabel("simulated time (s)")
    ax.set_title("mission state machine")
    out["timeline"] = _figure_uri(figure)
    return out


def _fmt(value) -> str:
    if value is None:
        return "&ndash;"
    if isinstance(value, float):
        return f"{value:.3f}" if math.isfinite(value) else "&ndash;"
    return html.escape(str(value))


def write_report(folder: os.PathLike, world: Optional[dict] = None) -> Path:
    """Write <folder>/report.html from the run's files; returns its path."""
    folder = Path(folder)
    summary = json.loads((folder / "summary.json").read_text()) if (folder / "summary.json").is_file() else {}
    plan = yaml.safe_load((folder / "plan.yaml").read_text()) if (folder / "plan.yaml").is_file() else None
    if world is None and (folder / "world.json").is_file():
        world = json.loads((folder / "world.json").read_text())
    plots = _plots(folder, summary, plan, world)

    rows = "".join(f"<tr><th>{html.escape(k)}</th><td>{_fmt(summary.get(k))}</td></tr>"
                   for k in ("success", "scenario", "seed", "waypoints_total", "waypoints_reached", "photos",
                             "slam_ate_rmse_m", "max_waypoint_error_m", "min_clearance_m", "defects_total",
                             "defects_photographed", "duration_sim_s", "wall_s", "abort_reason"))
    detection = folder / "detection.png"
    detection_html = (f'<img alt="detection on the first frame" src="{_thumbnail_uri(detection, 640)}">'
                      if detection.is_file() else "<p>No detection image was saved.</p>")

    # the rotor plane measured from the close views at the hub, and whether the blades were re-planned
    refinements = [e for e in read_mission_log(folder) if e.get("event") == "refinement"]
    refinement_html = "".join(
        f"<p>Rotor plane from the close views at the hub: <b>{'plan refined' if e.get('success') else 'not used'}"
        f"</b> ({html.escape(str(e.get('message', '')))})</p>" for e in refinements) \
        or "<p>The plan was not refined from close views.</p>"

    groups: Dict[str, List[str]] = {}
    for sidecar_path in sorted((folder / "photos").glob("*.json")):
        meta = json.loads(sidecar_path.read_text())
        image = sidecar_path.with_suffix(".png")
        uri = _thumbnail_uri(image)
        if uri is None:
            continue
        blade = meta.get("blade", -1)
        group = "Hub" if blade is None or blade < 0 else f"Blade {blade}"
        pose = meta.get("slam_pose") or {}
        position = ", ".join(f"{v:.2f}" for v in pose.get("position", [])) or "&ndash;"
        caption = (f"{html.escape(meta.get('kind', ''))} &middot; waypoint {meta.get('waypoint')} &middot; "
                   f"pose ({position}) m")
        groups.setdefault(group, []).append(
            f'<figure><a href="photos/{html.escape(image.name)}"><img alt="{html.escape(image.name)}" '
            f'src="{uri}"></a><figcaption>{caption}</figcaption></figure>')
    gallery = "".join(f"<h3>{html.escape(g)}</h3><div class=gallery>{''.join(items)}</div>"
                      for g, items in sorted(groups.items())) or "<p>No photos.</p>"
    verdict = "success" if summary.get("success") else "failed"
    page = f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>Inspection report: {_fmt(summary.get('scenario'))}</title>
<style>
body {{ font-family: sans-serif; margin: 2em auto; max-width: 1100px; color: #222; }}
table {{ border-collapse: collapse; }} th, td {{ text-align: left; padding: 2px 12px; border-bottom: 1px solid #ddd; }}
.verdict {{ font-weight: bold; color: {'#1a7f37' if summary.get('success') else '#b42318'}; }}
img {{ max-width: 100%; }} .gallery {{ display: flex; flex-wrap: wrap; gap: 12px; }}
figure {{ margin: 0; width: 320px; }} figcaption {{ font-size: 0.8em; color: #555; }}
</style></head><body>
<h1>Wind turbine inspection: <span class="verdict">{verdict}</span></h1>
<h2>Summary</h2><table>{rows}</table>
<h2>Detection on the first frame</h2>{detection_html}
<h2>Plan and flight</h2>{refinement_html}<img alt="plan and flown path" src="{plots['paths']}">
<h2>Localisation</h2><img alt="SLAM against ground truth" src="{plots['slam']}">
<h2>Timeline</h2><img alt="state machine timeline" src="{plots['timeline']}">
<h2>Photos</h2>{gallery}
</body></html>
"""
    path = folder / "report.html"
    write_bytes_atomic(path, page.encode())
    return path
