"""Benchmark of the outdoor detector on the real photographs (../shared/datasets/real_turbine):
detection rate, hub error, blade-angle error, all-blades rate and time, on the images as they are and
under geometric and photometric transforms that carry the labels along (the camera hardly moves in
these frames, so the untransformed set alone would reward a detector that learned where the hub is).

Targets (issue 4, untransformed and over all transforms): detection >= 95 %, hub median <= 6 px and
p90 <= 15 px, angle median <= 3 deg, all three blades >= 90 %; LSD <= 8 ms and Hough <= 5 ms per
640x640 image (median, one core: the issue asks it of a 640 x 360 frame, so this holds the photos to
more). The exit status is 1 if a target is missed.

    .build/ws/devel/env.sh .build/venv/bin/python bench/detect_real.py --config outdoor --out .build/bench
    .build/ws/devel/env.sh .build/venv/bin/python bench/detect_real.py --config outdoor --overlays .build/bench/real
"""

import os

# one core: the numeric libraries read these when they are first imported
for _variable in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_variable, "1")

import argparse  # noqa: E402
import datetime  # noqa: E402
import json  # noqa: E402
import math  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import cv2  # noqa: E402

from wind_turbine_inspection.detection import TurbineDetector, load_detector_config  # noqa: E402
from wind_turbine_inspection.evaluation.detection_scoring import (  # noqa: E402
    load_labels,
    score_detection,
    standard_transforms,
    stress_transforms,
    summarise,
)

cv2.setNumThreads(1)
DATASET = Path(__file__).resolve().parents[1].parent / "shared" / "datasets" / "real_turbine"
TARGETS = {"detection_rate": (">=", 0.95), "hub_median_px": ("<=", 6.0), "hub_p90_px": ("<=", 15.0),
           "angle_median_deg": ("<=", 3.0), "all_blades_rate": (">=", 0.90)}
TIME_TARGET_MS = {"lsd": 8.0, "hough": 5.0, "hough_p": 5.0}
PROGRESS_EVERY_S = 3.0


def misses(summary: dict) -> list:
    out = []
    for key, (sense, bound) in TARGETS.items():
        value = summary[key]
        ok = value >= bound if sense == ">=" else value <= bound
        if not (math.isfinite(value) and ok):
            out.append(f"{key} {value:.3f} (target {sense} {bound})")
    return out


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--config", default="outdoor", help="detector configuration (name or YAML path)")
    parser.add_argument("--dataset", type=Path, default=DATASET, help="folder with images/ and labels.csv")
    parser.add_argument("--out", type=Path, help="write real_<config>.json and the per-image CSV here")
    parser.add_argument("--overlays", type=Path, help="write each untransformed image's debug overlay here")
    parser.add_argument("--transforms", choices=("all", "none", "stress"), default="all",
                        help="all: the 10 standard sets; none: the photos as they are; stress: the photos as they "
                             "are and 35 changes the detector was not tuned on (reported, not held to the targets)")
    args = parser.parse_args(argv)
    labels_path = args.dataset / "labels.csv"
    if not labels_path.is_file():
        print(f"detect_real: no labels at {labels_path}", file=sys.stderr)
        return 2
    config = load_detector_config(args.config)
    detector = TurbineDetector(config)
    labels = load_labels(labels_path)
    transforms = {"all": standard_transforms(), "none": standard_transforms()[:1],
                  "stress": standard_transforms()[:1] + stress_transforms()}[args.transforms]
    images = {}
    for label in labels:
        image = cv2.imread(str(args.dataset / "images" / label.image), cv2.IMREAD_COLOR)
        if image is None:
            print(f"detect_real: cannot read {label.image}", file=sys.stderr)
            return 2
        images[label.image] = cv2.cvtColor(image, cv2.COLOR_BGR2RGB)
    if args.overlays:
        args.overlays.mkdir(parents=True, exist_ok=True)
    print(f"detect_real: {len(labels)} images x {len(transforms)} transforms, config {args.config} "
          f"({detector.method})", flush=True)
    detector.detect(next(iter(images.values())))  # warm-up (OpenCV allocations)
    per_transform, rows, all_scores = {}, [], []
    last_report = time.monotonic()
    for t_index, transform in enumerate(transforms):
        scores = []
        for label in labels:
            image, moved = transform.apply(images[label.image], label)
            detection = detector.detect(image)
            score = score_detection(moved, detection.found, detection.hub_uv, detection.blade_angles_deg,
                                    detection.elapsed_ms)
            scores.append(score)
            rows.append((transform.name, label.image, int(detection.found), score.hub_error_px,
                         ";".join(f"{e:.2f}" for e in score.angle_errors_deg), score.blades_detected,
                         detection.elapsed_ms))
            if args.overlays and transform.name == "identity":
                overlay = detector.debug_image(image, detection)
                cv2.imwrite(str(args.overlays / label.image.replace(".jpg", ".png")),
                            cv2.cvtColor(overlay, cv2.COLOR_RGB2BGR))
            if time.monotonic() - last_report >= PROGRESS_EVERY_S:
                print(f"  {transform.name}: {len(scores)}/{len(labels)} images "
                      f"(transform {t_index + 1}/{len(transforms)})", flush=True)
                last_report = time.monotonic()
        per_transform[transform.name] = summarise(scores)
        all_scores.extend(scores)
        s = per_transform[transform.name]
        print(f"  {transform.name:10s} detected {100 * s['detection_rate']:5.1f} %  hub median "
              f"{s['hub_median_px']:5.2f} px p90 {s['hub_p90_px']:6.2f} px  angle median "
              f"{s['angle_median_deg']:5.2f} deg  3 blades {100 * s['all_blades_rate']:5.1f} %  "
              f"{s['ms_median']:5.2f} ms", flush=True)
    overall = summarise(all_scores)
    identity = per_transform["identity"]
    failures = [f"identity: {m}" for m in misses(identity)]
    if args.transforms != "stress":  # the stress set is measured, not held to the targets
        failures += [f"all transforms: {m}" for m in misses(overall)]
    time_target = TIME_TARGET_MS.get(config.lines.method, 8.0)
    if not identity["ms_median"] <= time_target:
        failures.append(f"time {identity['ms_median']:.2f} ms (target <= {time_target} ms)")
    print(f"detect_real: all transforms: detected {100 * overall['detection_rate']:.1f} %, hub median "
          f"{overall['hub_median_px']:.2f} px, p90 {overall['hub_p90_px']:.2f} px, angle median "
          f"{overall['angle_median_deg']:.2f} deg, 3 blades {100 * overall['all_blades_rate']:.1f} %, "
          f"{overall['ms_median']:.2f} ms median")
    if args.out:
        args.out.mkdir(parents=True, exist_ok=True)
        name = Path(args.config).stem + ("_stress" if args.transforms == "stress" else "")
        result = {"date": datetime.date.today().isoformat(), "config": args.config, "method": detector.method,
                  "per_transform": per_transform, "overall": overall, "failures": failures}
        (args.out / f"real_{name}.json").write_text(json.dumps(result, indent=2))
        with open(args.out / f"real_{name}.csv", "w") as stream:
            stream.write("transform,image,detected,hub_error_px,angle_errors_deg,blades,ms\n")
            for row in rows:
                stream.write(",".join(str(x) for x in row) + "\n")
    for failure in failures:
        print(f"detect_real: MISSED {failure}")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
