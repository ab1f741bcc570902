"""The detector's cost in machine instructions a frame, counted by valgrind's callgrind.

On a shared machine CPU time wanders by up to 2 x within minutes (benchmarks.md, sessions 20-22), so
a change of a few percent cannot be timed; the count of instructions does not wander (two runs agree
to 0.1 %). It is not the time (memory stalls and branch misses are not in it): it tells whether a
change removed work, and where the work is.

    .build/ws/devel/env.sh .build/venv/bin/python bench/detect_instructions.py --config sim 'FRAMES/tum_sim*.png'
    ... bench/detect_instructions.py --config outdoor ../shared/datasets/real_turbine/images/*.jpg --top 20

FRAMES: views cached by `bench/detect_sim.py --frames FRAMES`. The detector runs twice under
callgrind: over the set-up alone (imports, the configuration, the images read, one detection), and
with one pass over the images after it; the difference over the image count is the figure. Needs
valgrind (`make setup` installs it). Exit status 2 when it cannot run.
"""

import argparse
import collections
import glob
import os
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

_LINE = re.compile(r"\s*([\d,]+) \([^)]*\)\s+(.*)")


def fail(message: str) -> None:
    print(f"detect_instructions: {message}", file=sys.stderr)
    sys.exit(2)


def worker(config: str, paths, passes: int) -> None:
    """What runs under valgrind: the set-up, then `passes` passes of detections over the images."""
    import cv2

    cv2.setNumThreads(1)
    from wind_turbine_inspection.detection import TurbineDetector, load_detector_config

    images = [cv2.cvtColor(cv2.imread(path), cv2.COLOR_BGR2RGB) for path in paths]
    detector = TurbineDetector(load_detector_config(config))
    detector.detect(images[0])
    for _ in range(passes):
        for image in images:
            detector.detect(image)


def counted(config: str, paths, passes: int, out: Path) -> int:
    """The instructions callgrind counted over a worker run (its output kept in `out`)."""
    command = ["valgrind", "--tool=callgrind", f"--callgrind-out-file={out}", sys.executable, __file__,
               "--worker", str(passes), "--config", config, *paths]
    environment = dict(os.environ, PYTHONHASHSEED="0", OMP_NUM_THREADS="1")
    run = subprocess.run(command, capture_output=True, text=True, env=environment)
    if run.returncode != 0:
        fail(f"the detector failed under valgrind (exit {run.returncode}):\n{run.stderr[-2000:]}")
    for line in out.read_text(errors="replace").splitlines():
        if line.startswith(("summary:", "totals:")):
            return int(line.split()[1])
    fail(f"callgrind wrote no total in {out}")


def per_function(out: Path) -> collections.Counter:
    """Instructions by function (exclusive), from callgrind_annotate."""
    text = subprocess.run(["callgrind_annotate", "--threshold=100", str(out)], capture_output=True, text=True).stdout
    table = collections.Counter()
    for line in text.splitlines():
        match = _LINE.match(line)
        if match and "PROGRAM TOTALS" not in match.group(2):
            table[match.group(2)] += int(match.group(1).replace(",", ""))
    return table


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("images", nargs="+", help="image files or glob patterns")
    parser.add_argument("--config", default="sim", help="a detection configuration (name or YAML file)")
    parser.add_argument("--top", type=int, default=0, help="also list the N functions that cost most a frame")
    parser.add_argument("--worker", type=int, default=None, help=argparse.SUPPRESS)
    args = parser.parse_args()
    paths = sorted({path for pattern in args.images for path in (glob.glob(pattern) or [pattern])})
    if args.worker is not None:
        worker(args.config, paths, args.worker)
        return 0
    missing = [path for path in paths if not Path(path).is_file()]
    if missing or not paths:
        fail(f"no such image: {missing[0] if missing else args.images[0]}")
    if shutil.which("valgrind") is None:
        fail("valgrind is not installed (make setup installs it)")
    with tempfile.TemporaryDirectory() as scratch:
        outs = [Path(scratch) / f"callgrind.{passes}" for passes in (0, 1)]
        print(f"detect_instructions: the set-up alone, then one pass over {len(paths)} images "
              f"(valgrind: a minute or more each)", flush=True)
        totals = [counted(args.config, paths, passes, out) for passes, out in zip((0, 1), outs)]
        print(f"detect_instructions: {args.config}: {(totals[1] - totals[0]) / len(paths) / 1e6:.2f} M instructions "
              f"a frame over {len(paths)} images")
        if args.top > 0:
            before, after = (per_function(out) for out in outs)
            costs = {name: (after[name] - before.get(name, 0)) / len(paths) / 1e6 for name in after}
            for name, cost in sorted(costs.items(), key=lambda item: -item[1])[: args.top]:
                print(f"  {cost:7.2f} M  {name[:140]}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
