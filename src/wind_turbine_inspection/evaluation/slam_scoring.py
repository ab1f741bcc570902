"""Scoring a SLAM trajectory against ground truth, ROS-free (evo underneath): the figures of issue 5.

- ATE: the estimate's positions against the reference's at the same stamps (the reference
  interpolated: linear in position, slerp in rotation), after an SE(3) alignment (Umeyama, no scale:
  the headline, since a metric SLAM must get the scale itself), and after a Sim(3) one beside it;
  the Sim(3) scale says how much too large the SLAM's map is (`scale` > 1) or too small.
- RPE: translation and rotation error of the relative motion over one frame and over one second.
- Per-frame errors (after the SE(3) alignment), for the plot and the recovery checks.

The estimate's frame (the SLAM map) and the reference's (e.g. the simulator's `world`) differ by a
rigid transform, which the alignment finds; so the estimate must be of the same body as the
reference (slam_offline's --extrinsic-from-tf writes base_link's trajectory).
"""

from __future__ import annotations

import dataclasses
import math
import os
from typing import Dict, Iterable, List, Optional, Sequence

import numpy as np
from scipy.spatial.transform import Rotation, Slerp


@dataclasses.dataclass(frozen=True)
class Poses:
    """Stamped poses: stamps (N,) s, xyz (N, 3) m, quat_xyzw (N, 4), stamps increasing."""

    stamps: np.ndarray
    xyz: np.ndarray
    quat_xyzw: np.ndarray

    def __post_init__(self):
        stamps = np.asarray(self.stamps, dtype=float).reshape(-1)
        xyz = np.asarray(self.xyz, dtype=float).reshape(-1, 3)
        quat = np.asarray(self.quat_xyzw, dtype=float).reshape(-1, 4)
        if not (len(stamps) == len(xyz) == len(quat)):
            raise ValueError(f"stamps, xyz and quaternions differ in length: {len(stamps)}, {len(xyz)}, {len(quat)}")
        if not (np.all(np.isfinite(stamps)) and np.all(np.isfinite(xyz)) and np.all(np.isfinite(quat))):
            raise ValueError("poses must be finite")
        if len(stamps) > 1 and not np.all(np.diff(stamps) > 0):
            raise ValueError("stamps must increase")
        norms = np.linalg.norm(quat, axis=1)
        if np.any(norms < 1e-9):
            raise ValueError("a quaternion is zero")
        object.__setattr__(self, "stamps", stamps)
        object.__setattr__(self, "xyz", xyz)
        object.__setattr__(self, "quat_xyzw", quat / norms[:, None])

    def __len__(self) -> int:
        return len(self.stamps)

    @classmethod
    def from_unsorted(cls, stamps: Sequence[float], xyz: Sequence, quat_xyzw: Sequence) -> Poses:
        """Sorted by stamp, a repeated stamp kept once (the first)."""
        stamps = np.asarray(stamps, dtype=float).reshape(-1)
        order = np.argsort(stamps, kind="stable")
        stamps = stamps[order]
        keep = np.ones(len(stamps), bool)
        keep[1:] = np.diff(stamps) > 0
        idx = order[keep]
        return cls(stamps[keep], np.asarray(xyz, dtype=float).reshape(-1, 3)[idx],
                   np.asarray(quat_xyzw, dtype=float).reshape(-1, 4)[idx])


def read_tum(path: str | os.PathLike) -> Poses:
    """A TUM trajectory file: `t x y z qx qy qz qw` per line, '#' comments."""
    rows = []
    with open(path, encoding="utf-8") as stream:
        for number, line in enumerate(stream, 1):
            text = line.strip()
            if not text or text.startswith("#"):
                continue
            parts = text.split()
            if len(parts) != 8:
                raise ValueError(f"{os.fspath(path)}:{number}: expected 8 numbers, got {len(parts)}")
            rows.append([float(p) for p in parts])
    data = np.array(rows, dtype=float).reshape(-1, 8)
    return Poses.from_unsorted(data[:, 0], data[:, 1:4], data[:, 4:8])


def write_tum(path: str | os.PathLike, poses: Poses) -> None:
    with open(path, "w", encoding="utf-8") as stream:
        for t, p, q in zip(poses.stamps, poses.xyz, poses.quat_xyzw):
            stream.write(f"{t:.9f} {p[0]:.6f} {p[1]:.6f} {p[2]:.6f} {q[0]:.9f} {q[1]:.9f} {q[2]:.9f} {q[3]:.9f}\n")


def interpolate(reference: Poses, stamps: Iterable[float], max_gap: float = 0.1) -> tuple:
    """(Poses of the reference at those stamps that lie between two reference poses at most
    `max_gap` s apart, or within 1 ms of one; the boolean mask of the stamps kept)."""
    stamps = np.asarray(list(stamps), dtype=float)
    keep = np.zeros(len(stamps), bool)
    if len(reference) == 0 or len(stamps) == 0:
        return None, keep
    ref_t = reference.stamps
    idx = np.searchsorted(ref_t, stamps)
    lo = np.clip(idx - 1, 0, len(ref_t) - 1)
    hi = np.clip(idx, 0, len(ref_t) - 1)
    near = np.minimum(np.abs(ref_t[lo] - stamps), np.abs(ref_t[hi] - stamps)) <= 1e-3
    inside = (stamps >= ref_t[0]) & (stamps <= ref_t[-1]) & ((ref_t[hi] - ref_t[lo]) <= max_gap)
    keep = near | inside
    if not keep.any():
        return None, keep
    t = np.clip(stamps[keep], ref_t[0], ref_t[-1])
    xyz = np.column_stack([np.interp(t, ref_t, reference.xyz[:, k]) for k in range(3)])
    if len(ref_t) == 1:
        quat = np.repeat(reference.quat_xyzw, len(t), axis=0)
    else:
        quat = Slerp(ref_t, Rotation.from_quat(reference.quat_xyzw))(t).as_quat()
    return Poses(t, xyz, quat), keep


def stats(values: Iterable[float]) -> Dict[str, Optional[float]]:
    """mean, median, p95, max, rmse of the finite values; None when there are none."""
    v = np.asarray([x for x in values if x is not None and math.isfinite(x)], dtype=float)
    if len(v) == 0:
        return {"mean": None, "median": None, "p95": None, "max": None, "rmse": None}
    return {"mean": float(np.mean(v)), "median": float(np.median(v)), "p95": float(np.percentile(v, 95)),
            "max": float(np.max(v)), "rmse": float(np.sqrt(np.mean(v ** 2)))}


def _evo(poses: Poses):
    from evo.core.trajectory import PoseTrajectory3D

    wxyz = np.column_stack([poses.quat_xyzw[:, 3], poses.quat_xyzw[:, :3]])
    return PoseTrajectory3D(positions_xyz=poses.xyz.copy(), orientations_quat_wxyz=wxyz, timestamps=poses.stamps.copy())


def _rpe(reference, estimate, delta_frames: int) -> Dict[str, Optional[float]]:
    from evo.core import metrics

    out: Dict[str, Optional[float]] = {"delta_frames": int(delta_frames)}
    if reference.num_poses <= delta_frames:
        out.update({"translation_rmse_m": None, "translation_mean_m": None, "rotation_rmse_deg": None})
        return out
    for relation, key, unit in ((metrics.PoseRelation.translation_part, "translation", "m"),
                                (metrics.PoseRelation.rotation_angle_deg, "rotation", "deg")):
        rpe = metrics.RPE(relation, delta=delta_frames, delta_unit=metrics.Unit.frames, all_pairs=False)
        rpe.process_data((reference, estimate))
        s = rpe.get_all_statistics()
        out[f"{key}_rmse_{unit}"] = float(s["rmse"])
        if key == "translation":
            out[f"{key}_mean_{unit}"] = float(s["mean"])
    return out


@dataclasses.dataclass
class Score:
    figures: dict  # JSON-ready
    stamps: np.ndarray  # the matched stamps
    estimate_aligned_xyz: np.ndarray  # SE(3)-aligned estimate at those stamps
    reference_xyz: np.ndarray
    errors: np.ndarray  # per matched stamp, m, after the SE(3) alignment


def score_trajectory(estimate: Poses, reference: Poses, camera_rate_hz: Optional[float] = None,
                     max_gap: float = 0.1) -> Score:
    """ATE (SE(3) and Sim(3)), scale, RPE over 1 frame and 1 s. Raises ValueError with fewer than 3
    matched poses."""
    from evo.core import metrics

    matched, keep = interpolate(reference, estimate.stamps, max_gap)
    if matched is None or len(matched) < 3:
        raise ValueError(f"only {0 if matched is None else len(matched)} of the {len(estimate)} estimated poses "
                         "have ground truth at their stamps")
    from evo.core.geometry import GeometryException

    est = Poses(estimate.stamps[keep], estimate.xyz[keep], estimate.quat_xyzw[keep])
    ref_traj = _evo(matched)
    est_se3 = _evo(est)
    est_sim3 = _evo(est)
    try:
        est_se3.align(ref_traj, correct_scale=False)
        _, _, s = est_sim3.align(ref_traj, correct_scale=True)
        alignment = "umeyama"
    except GeometryException:
        # a straight-line flight (a climb) leaves the rotation about the line open: align the first
        # poses instead (stricter), and take the scale from the path lengths
        est_se3.align_origin(ref_traj)
        est_sim3.align_origin(ref_traj)
        # the least-squares scale about the first pose
        e = est_sim3.positions_xyz - est_sim3.positions_xyz[0]
        r = matched.xyz - matched.xyz[0]
        s = float(np.sum(e * r) / np.sum(e * e)) if np.sum(e * e) > 0 else float("nan")
        if math.isfinite(s) and s > 0:
            from evo.core import lie_algebra as lie

            origin = est_sim3.positions_xyz[0].copy()
            est_sim3.scale(s)  # about the map's origin; then back onto the first pose
            est_sim3.transform(lie.se3(np.eye(3), origin - est_sim3.positions_xyz[0]))
        alignment = "first pose (degenerate: a straight line), least-squares scale about it"
    ape = metrics.APE(metrics.PoseRelation.translation_part)
    ape.process_data((ref_traj, est_se3))
    se3 = ape.get_all_statistics()
    errors = np.asarray(ape.error, dtype=float)
    ape_sim3 = metrics.APE(metrics.PoseRelation.translation_part)
    ape_sim3.process_data((ref_traj, est_sim3))
    sim3 = ape_sim3.get_all_statistics()
    scale = 1.0 / float(s) if s > 0 else float("nan")  # how much larger the SLAM's map is than the world
    rate = camera_rate_hz
    if rate is None and len(est) > 1:
        rate = (len(est) - 1) / (est.stamps[-1] - est.stamps[0])
    per_second = max(1, int(round(rate))) if rate and math.isfinite(rate) else 1
    path_length = float(np.sum(np.linalg.norm(np.diff(matched.xyz, axis=0), axis=1)))
    figures = {
        "alignment": alignment,
        "matched_poses": int(len(est)),
        "estimated_poses": int(len(estimate)),
        "ate_se3_m": {k: float(se3[k]) for k in ("rmse", "mean", "median", "max", "std")},
        "ate_sim3_m": {k: float(sim3[k]) for k in ("rmse", "mean", "median", "max", "std")},
        "scale": scale,
        "scale_error": abs(scale - 1.0),
        "rpe_frame": _rpe(ref_traj, _evo(est), 1),
        "rpe_1s": _rpe(ref_traj, _evo(est), per_second),
        "path_length_m": path_length,
        "duration_s": float(est.stamps[-1] - est.stamps[0]),
    }
    return Score(figures, est.stamps.copy(), est_se3.positions_xyz.copy(), matched.xyz.copy(), errors)


def error_at(score: Score, stamp: float, window: float = 0.0) -> Optional[float]:
    """The SE(3)-aligned error at the first matched stamp >= `stamp` (the largest within `window` s after)."""
    idx = np.flatnonzero(score.stamps >= stamp - 1e-9)
    if len(idx) == 0:
        return None
    first = score.stamps[idx[0]]
    within = idx[score.stamps[idx] <= first + window + 1e-9]
    return float(np.max(score.errors[within]))


def plot_trajectories(path: str | os.PathLike, score: Score, title: str = "", lost_stamps: Sequence[float] = ()
                      ) -> None:
    """The paper's figure 6: x, y, z of the SLAM (SE(3)-aligned) and of the ground truth against time,
    and the error below; LOST frames marked."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = score.stamps - score.stamps[0]
    fig, axes = plt.subplots(4, 1, figsize=(9, 9), sharex=True)
    for k, (ax, name) in enumerate(zip(axes[:3], "xyz")):
        ax.plot(t, score.reference_xyz[:, k], "-", color="black", lw=1.5, label="ground truth")
        ax.plot(t, score.estimate_aligned_xyz[:, k], "--", color="tab:red", lw=1.2, label="SLAM (SE(3)-aligned)")
        ax.set_ylabel(f"{name} (m)")
        ax.grid(True, alpha=0.3)
    axes[0].legend(loc="best", fontsize=8)
    axes[3].plot(t, score.errors, "-", color="tab:blue", lw=1.0)
    axes[3].set_ylabel("error (m)")
    axes[3].set_xlabel("time (s)")
    axes[3].grid(True, alpha=0.3)
    lost = np.asarray(list(lost_stamps), dtype=float) - score.stamps[0]
    for ax in axes:
        for x in lost:
            ax.axvline(x, color="orange", alpha=0.15, lw=1)
    ate = score.figures["ate_se3_m"]["rmse"]
    fig.suptitle(f"{title}  ATE SE(3) {ate:.3f} m, Sim(3) {score.figures['ate_sim3_m']['rmse']:.3f} m, "
                 f"scale {score.figures['scale']:.3f}", fontsize=10)
    fig.tight_layout()
    fig.savefig(os.fspath(path), dpi=100)
    plt.close(fig)


def summary_line(figures: dict) -> str:
    ate = figures["ate_se3_m"]["rmse"]
    return (f"ATE SE(3) {ate:.4f} m, Sim(3) {figures['ate_sim3_m']['rmse']:.4f} m, scale {figures['scale']:.4f}, "
            f"RPE/frame {figures['rpe_frame']['translation_rmse_m'] or float('nan'):.4f} m")


def lost_stamps_of(per_frame: List[dict]) -> List[float]:
    return [f["stamp"] for f in per_frame if f.get("state") == "LOST"]
