"""Long subprocesses that show they are alive: a benchmark's missions take 5-25 minutes each here."""

from __future__ import annotations

import subprocess
import time
from pathlib import Path
from typing import Sequence, Tuple


def run_with_progress(command: Sequence[str], log: Path, prefix: str, every_s: float = 30.0) -> Tuple[int, str]:
    """Run `command` with its stdout into `log` and its stderr into `log` with the suffix .err; its
    latest stdout line is printed after `prefix` at most every `every_s` seconds. Returns the exit
    status and the end of its stderr."""
    last = time.monotonic()
    with open(log, "w") as out, open(log.with_suffix(".err"), "w+") as err:
        process = subprocess.Popen(list(command), stdout=subprocess.PIPE, stderr=err, text=True, bufsize=1)
        for line in process.stdout:
            out.write(line)
            if time.monotonic() - last >= every_s and line.strip():
                last = time.monotonic()
                print(f"{prefix}{line.strip()}", flush=True)
        status = process.wait()
        err.seek(0)
        return status, err.read()[-2000:]
