"""Scoring turbine detections against labels: the figures of issue 4 (bench/detect_real.py,
bench/detect_sim.py) and the transforms that carry a label through a geometric or photometric change.

A label is what `../shared/datasets/real_turbine/labels.csv` holds per image (or what the
simulator's detection truth gives): the hub pixel, the blade angles in degrees (CCW from +u with v
down, 90 = up), and which blades are wholly visible. Angles are matched one to one, each labelled
blade to the nearest unused detected angle, so a missing blade counts as missing, not as the error to
its neighbour.
"""

from __future__ import annotations

import csv
import dataclasses
import functools
import math
import os
import zlib
from typing import Dict, List, Optional, Sequence, Tuple

import cv2
import numpy as np


@dataclasses.dataclass(frozen=True)
class Label:
    image: str  # the file's base name
    hub_uv: Optional[Tuple[float, float]]  # None: no turbine in the image (a negative)
    angles_deg: Tuple[float, ...] = ()
    fully_visible: Tuple[bool, ...] = ()


@dataclasses.dataclass(frozen=True)
class Score:
    """One image's detection against its label."""

    image: str
    labelled: bool  # the label shows a turbine
    detected: bool
    hub_error_px: float = math.nan
    angle_errors_deg: Tuple[float, ...] = ()  # per labelled blade that was matched
    blades_detected: int = 0
    blades_labelled: int = 0
    ms: float = math.nan


def load_labels(path: os.PathLike) -> List[Label]:
    """labels.csv: image,hub_u,hub_v,blade_angles_deg,blades_fully_visible[,note]; an empty hub is a negative."""
    labels = []
    with open(path, newline="") as stream:
        for row in csv.DictReader(stream):
            angles = tuple(float(a) for a in row.get("blade_angles_deg", "").split(";") if a.strip())
            visible = tuple(v.strip() == "1" for v in row.get("blades_fully_visible", "").split(";") if v.strip())
            hub = None
            if row.get("hub_u", "").strip() and row.get("hub_v", "").strip():
                hub = (float(row["hub_u"]), float(row["hub_v"]))
            labels.append(Label(row["image"], hub, angles, visible or (True,) * len(angles)))
    return labels


def angle_difference_deg(a: float, b: float) -> float:
    """|a - b| on the circle, degrees in [0, 180]."""
    return abs((a - b + 180.0) % 360.0 - 180.0)


def match_angles(labelled: Sequence[float], detected: Sequence[float]) -> List[Tuple[int, float]]:
    """(labelled index, error in degrees) for each labelled blade matched to its own detected blade:
    the closest pairs first, each angle used once."""
    pairs = sorted((angle_difference_deg(t, d), i, j) for i, t in enumerate(labelled) for j, d in enumerate(detected))
    used_t, used_d, matched = set(), set(), []
    for error, i, j in pairs:
        if i in used_t or j in used_d:
            continue
        used_t.add(i)
        used_d.add(j)
        matched.append((i, error))
    return sorted(matched)


def score_detection(label: Label, detected: bool, hub_uv, angles_deg: Sequence[float], ms: float = math.nan,
                    max_angle_error_deg: float = 20.0) -> Score:
    """A detected blade counts only when within `max_angle_error_deg` of a labelled one."""
    if label.hub_uv is None:
        return Score(label.image, False, bool(detected), ms=ms, blades_detected=len(angles_deg) if detected else 0)
    if not detected:
        return Score(label.image, True, False, blades_labelled=len(label.angles_deg), ms=ms)
    error = math.hypot(hub_uv[0] - label.hub_uv[0], hub_uv[1] - label.hub_uv[1])
    matched = match_angles(label.angles_deg, angles_deg)
    errors = tuple(e for _, e in matched)
    good = sum(1 for e in errors if e <= max_angle_error_deg)
    return Score(label.image, True, True, error, errors, good, len(label.angles_deg), ms)


def summarise(scores: Sequence[Score]) -> Dict[str, float]:
    """The issue's figures over a set of scored images (NaN where there is nothing to measure)."""
    positives = [s for s in scores if s.labelled]
    negatives = [s for s in scores if not s.labelled]
    found = [s for s in positives if s.detected]
    hub = np.array([s.hub_error_px for s in found], float)
    angles = np.array([e for s in found for e in s.angle_errors_deg], float)
    times = np.array([s.ms for s in scores if math.isfinite(s.ms)], float)

    def stat(values, q):
        return float(np.percentile(values, q)) if len(values) else math.nan

    return {
        "images": len(scores),
        "positives": len(positives),
        "negatives": len(negatives),
        "detection_rate": len(found) / len(positives) if positives else math.nan,
        "false_positive_rate": sum(s.detected for s in negatives) / len(negatives) if negatives else math.nan,
        "hub_median_px": stat(hub, 50),
        "hub_p90_px": stat(hub, 90),
        "hub_p95_px": stat(hub, 95),
        "angle_median_deg": stat(angles, 50),
        "angle_p90_deg": stat(angles, 90),
        "all_blades_rate": (sum(1 for s in positives if s.detected and s.blades_detected >= s.blades_labelled)
                            / len(positives)) if positives else math.nan,
        "ms_median": stat(times, 50),
        "ms_p95": stat(times, 95),
    }


# --- transforms that carry the label along ----------------------------------------------------------

@dataclasses.dataclass(frozen=True)
class ImageTransform:
    """A similarity (rotation about the image centre, scale, shift), optional mirror, a new size, a tree
    line (`foliage`: the sky in the image's bottom share turned to sunlit leaves), clouds over the sky
    (`clouds`), and photometric changes: an exposure gain, a gamma, a colour cast (per-channel gains:
    white balance), a saturation (a blend with the luma, as colour jitter makes it), haze (a blend
    towards white), defocus (Gaussian blur), sensor noise and JPEG compression, applied in that order.

    The image keeps its size; content moved outside is lost and the uncovered border is filled with
    the reflected image (`border` "reflect"), black ("black": cv2.warpAffine's default, as most tools
    fill it) or grey ("grey": 114, as YOLO's letterbox pads). The noise is seeded by `seed`, so a
    transform gives the same image every run.
    """

    name: str
    rotation_deg: float = 0.0  # CCW on the screen
    scale: float = 1.0
    shift_px: Tuple[float, float] = (0.0, 0.0)
    mirror: bool = False  # left-right
    border: str = "reflect"  # the uncovered border: "reflect", "black" or "grey"
    resize: float = 1.0  # the output image's size, times the input's (a camera of another resolution)
    gain: float = 1.0  # exposure: pixel values times this, clipped
    gamma: float = 1.0  # out = 255 (in / 255) ** gamma
    channel_gains: Tuple[float, float, float] = (1.0, 1.0, 1.0)  # R, G, B
    saturation: float = 1.0  # 0: grey (the luma), 1: as it is
    haze: float = 0.0  # share of white blended in
    blur_sigma: float = 0.0  # px
    noise_sigma: float = 0.0  # grey levels, Gaussian, per channel
    jpeg_quality: int = 0  # 0: none
    foliage: float = 0.0  # share of the height, from the bottom, where the sky becomes leaves (a ragged line)
    clouds: float = 0.0  # share of the image where soft white clouds cover the sky
    seed: int = 0

    def __post_init__(self):
        if self.border not in ("reflect", "black", "grey"):
            raise ValueError(f"ImageTransform {self.name}: border must be reflect, black or grey, not {self.border!r}")
        for share in ("foliage", "clouds"):
            if not 0.0 <= getattr(self, share) <= 1.0:
                raise ValueError(f"ImageTransform {self.name}: {share} must be within 0..1, not {getattr(self, share)}")

    def matrix(self, width: int, height: int) -> np.ndarray:
        centre = ((width - 1) / 2.0, (height - 1) / 2.0)
        m = cv2.getRotationMatrix2D(centre, self.rotation_deg, self.scale)
        m[:, 2] += self.shift_px
        if self.mirror:
            flip = np.array([[-1.0, 0.0, width - 1.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]])
            m = (np.vstack([m, [0.0, 0.0, 1.0]]) @ flip)[:2]
        return m

    def apply(self, image: np.ndarray, label: Label) -> Tuple[np.ndarray, Label]:
        height, width = image.shape[:2]
        m = self.matrix(width, height)
        out = image
        if not np.allclose(m, [[1, 0, 0], [0, 1, 0]]):
            border = cv2.BORDER_REFLECT_101 if self.border == "reflect" else cv2.BORDER_CONSTANT
            fill = (114, 114, 114) if self.border == "grey" else (0, 0, 0)
            out = cv2.warpAffine(image, m, (width, height), flags=cv2.INTER_LINEAR, borderMode=border,
                                 borderValue=fill)
        if self.resize != 1.0:
            size = (max(1, int(round(width * self.resize))), max(1, int(round(height * self.resize))))
            out = cv2.resize(out, size, interpolation=cv2.INTER_AREA if self.resize < 1.0 else cv2.INTER_LINEAR)
            # pixel centres: x_out = (x_in + 0.5) * (new size / old size) - 0.5, per axis
            m = np.diag([size[0] / width, size[1] / height]) @ m
            m[:, 2] += [0.5 * size[0] / width - 0.5, 0.5 * size[1] / height - 0.5]
        if self.foliage > 0.0:
            out = _with_foliage(out, self.foliage, self.seed)
        if self.clouds > 0.0:
            out = _with_clouds(out, self.clouds, self.seed)
        out = self._photometric(out)
        if label.hub_uv is None:
            return out, label
        hub = m @ np.array([label.hub_uv[0], label.hub_uv[1], 1.0])
        angles = []
        for a in label.angles_deg:
            if self.mirror:
                a = 180.0 - a
            angles.append((a + self.rotation_deg) % 360.0)
        return out, dataclasses.replace(label, hub_uv=(float(hub[0]), float(hub[1])), angles_deg=tuple(angles))

    def _photometric(self, image: np.ndarray) -> np.ndarray:
        out = image
        gains = np.asarray(self.channel_gains, np.float32) * self.gain
        if self.gamma != 1.0 or self.haze > 0.0 or self.saturation != 1.0 or not np.allclose(gains, 1.0):
            value = out.astype(np.float32) * gains
            if self.gamma != 1.0:
                value = 255.0 * (np.clip(value, 0, 255) / 255.0) ** self.gamma
            if self.saturation != 1.0:
                clipped = np.clip(value, 0, 255)
                luma = (clipped @ np.array([0.299, 0.587, 0.114], np.float32))[..., None]
                value = luma + self.saturation * (clipped - luma)
            if self.haze > 0.0:
                value = (1.0 - self.haze) * value + self.haze * 255.0
            out = np.clip(value, 0, 255).astype(np.uint8)  # truncated, as the standard set's gains always were
        if self.blur_sigma > 0.0:
            out = cv2.GaussianBlur(out, (0, 0), self.blur_sigma)
        if self.noise_sigma > 0.0:
            noise = np.random.default_rng(self.seed).normal(0.0, self.noise_sigma, out.shape)
            out = np.clip(np.rint(out + noise), 0, 255).astype(np.uint8)
        if self.jpeg_quality > 0:
            ok, data = cv2.imencode(".jpg", out, [cv2.IMWRITE_JPEG_QUALITY, int(self.jpeg_quality)])
            if ok:
                out = cv2.imdecode(data, cv2.IMREAD_UNCHANGED)
        return out


def _sky(rgb: np.ndarray) -> np.ndarray:
    """Where the sky is: Otsu's bluer class of b* (cv2's), and blue."""
    b_star = cv2.cvtColor(rgb, cv2.COLOR_RGB2Lab)[..., 2]
    split, _ = cv2.threshold(b_star, 0, 255, cv2.THRESH_BINARY | cv2.THRESH_OTSU)
    return (b_star <= split) & (b_star < 120)


def _with_clouds(rgb: np.ndarray, share: float, seed: int) -> np.ndarray:
    """The image with soft white clouds (a few octaves of smooth noise, the densest `share` of the image,
    a little bluish and shaded where thick) blended over its sky: in front of the turbine nowhere. The
    layout is the seed's and the image's (each photo its own clouds, the same every run)."""
    height, width = rgb.shape[:2]
    rng = np.random.default_rng([seed, zlib.crc32(np.ascontiguousarray(rgb[::16, ::16]).tobytes())])
    field = np.zeros((height, width), np.float32)
    for cells, weight in ((6, 1.0), (12, 0.5), (24, 0.25), (48, 0.125)):
        field += weight * cv2.resize(rng.random((cells, cells)).astype(np.float32), (width, height),
                                     interpolation=cv2.INTER_CUBIC)
    level = np.quantile(field, 1.0 - share)
    density = np.clip((field - level) / (0.25 * float(np.ptp(field)) + 1e-6), 0.0, 1.0)
    density *= _sky(rgb)  # behind the turbine: its edges stay as they are
    grey = 1.0 - 0.2 * density  # thicker, greyer
    cloud = np.stack([225.0 * grey, 230.0 * grey, 240.0 * grey], axis=2)
    out = rgb.astype(np.float32) * (1.0 - density[..., None]) + cloud * density[..., None]
    return np.clip(out, 0, 255).astype(np.uint8)


def _with_foliage(rgb: np.ndarray, share: float, seed: int) -> np.ndarray:
    """The image with its sky below a ragged line at `share` of the height from the bottom replaced by
    sunlit leaves (green to yellow-green discs on a dark canopy): the turbine in front of it stays."""
    height, width = rgb.shape[:2]
    wiggle, leaves = _tree_line(height, width, seed)
    below = np.arange(height)[:, None] >= (height * (1.0 - share) + wiggle)[None, :]
    out = rgb.copy()
    replaced = below & _sky(rgb)
    out[replaced] = leaves[replaced]
    return out


@functools.lru_cache(maxsize=8)
def _tree_line(height: int, width: int, seed: int) -> Tuple[np.ndarray, np.ndarray]:
    """The tree line's wiggle about its height (px a column) and its leaves (an RGB image): the same for
    every photo of one size and seed, so drawn once (some 7000 discs a 640 x 640 photo)."""
    rng = np.random.default_rng(seed)
    wiggle = 20.0 * np.sin(np.arange(width) / 23.0 + seed) + rng.normal(0.0, 4.0, width)
    leaves = np.empty((height, width, 3), np.float32)
    leaves[:] = (40.0, 70.0, 25.0)  # the canopy's shade
    for _ in range(height * width // 60):
        lit = rng.random()
        colour = (60.0 + 140.0 * lit, 90.0 + 130.0 * lit, 20.0 + 60.0 * lit)
        cv2.circle(leaves, (int(rng.integers(0, width)), int(rng.integers(0, height))), int(rng.integers(2, 7)),
                   colour, -1)
    leaves = np.clip(cv2.GaussianBlur(leaves, (0, 0), 0.8), 0, 255).astype(np.uint8)
    wiggle.setflags(write=False)
    leaves.setflags(write=False)
    return wiggle, leaves


def standard_transforms() -> List[ImageTransform]:
    """The robustness set of bench/detect_real.py: every image under each of these."""
    return [
        ImageTransform("identity"),
        ImageTransform("rotate+30", rotation_deg=30.0),
        ImageTransform("rotate-45", rotation_deg=-45.0),
        ImageTransform("rotate+90", rotation_deg=90.0),
        ImageTransform("scale0.7", scale=0.7),
        ImageTransform("scale1.2", scale=1.2, shift_px=(0.0, -60.0)),
        ImageTransform("shift", shift_px=(-80.0, -120.0)),
        ImageTransform("mirror", mirror=True),
        ImageTransform("darker", gain=0.6),
        ImageTransform("brighter", gain=1.15),
    ]


def stress_transforms() -> List[ImageTransform]:
    """Changes the detector was never tuned on (bench/detect_real.py --transforms stress): other
    rotations, scales and shifts, combinations, and the photometric changes of other cameras and days
    (exposure, gamma, white balance, haze, defocus, noise, compression). Issue 4 scores the detector on
    unseen photos under such changes; these say how far its tuning carries."""
    return [
        ImageTransform("rotate+180", rotation_deg=180.0),
        ImageTransform("rotate+135", rotation_deg=135.0),
        ImageTransform("rotate-90", rotation_deg=-90.0),
        ImageTransform("rotate+12", rotation_deg=12.0),
        ImageTransform("resize0.5", resize=0.5),
        ImageTransform("resize0.75", resize=0.75),
        ImageTransform("resize1.5", resize=1.5),
        ImageTransform("scale1.4", scale=1.4, shift_px=(0.0, -120.0)),
        ImageTransform("shift+", shift_px=(110.0, -200.0)),
        ImageTransform("mirror-rot60", rotation_deg=-60.0, scale=0.85, mirror=True),
        ImageTransform("rotate+30-black", rotation_deg=30.0, border="black"),
        ImageTransform("rotate-45-black", rotation_deg=-45.0, border="black"),
        ImageTransform("scale0.6-black", scale=0.6, border="black"),
        ImageTransform("scale0.4-black", scale=0.4, border="black"),  # a far rotor
        ImageTransform("shift-black", shift_px=(-80.0, -120.0), border="black"),
        ImageTransform("rotate-20-grey", rotation_deg=-20.0, border="grey"),
        ImageTransform("gain0.45", gain=0.45),
        ImageTransform("gain1.3", gain=1.3),
        # 1.4 and 1.5: the steps to 1.6, where the sky round the sun clips to the turbine's white
        ImageTransform("gain1.4", gain=1.4),
        ImageTransform("gain1.5", gain=1.5),
        ImageTransform("gain1.6", gain=1.6),
        ImageTransform("gain0.3-rot-30", gain=0.3, rotation_deg=-30.0),
        ImageTransform("gamma0.6", gamma=0.6),
        ImageTransform("gamma1.6", gamma=1.6),
        ImageTransform("warm", channel_gains=(1.12, 1.0, 0.85)),
        ImageTransform("cool", channel_gains=(0.88, 1.0, 1.12)),
        ImageTransform("saturation0.5", saturation=0.5),
        ImageTransform("haze0.3", haze=0.3),
        ImageTransform("blur1.5", blur_sigma=1.5),
        ImageTransform("noise6", noise_sigma=6.0, seed=1),
        ImageTransform("jpeg25", jpeg_quality=25),
        # the sunlit leaves: a tree line behind the tower, and up to the lower blades
        ImageTransform("foliage0.2", foliage=0.2, seed=2),
        ImageTransform("foliage0.3", foliage=0.3, seed=3),
        # clouds: white as the turbine in b*, behind blades and tower
        ImageTransform("clouds0.3", clouds=0.3, seed=5),
    ]
