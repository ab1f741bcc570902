"""The output folder of one run (output/<timestamp>/, with output/latest pointing at it), and atomic
writes into it, so that an interrupted run never leaves a half-written file behind."""

from __future__ import annotations

import datetime
import json
import math
import os
from pathlib import Path
from typing import Any, Optional


def create_run_folder(base: os.PathLike, now: Optional[datetime.datetime] = None) -> Path:
    """Make base/<YYYYmmdd-HHMMSS>/ (suffixed -2, -3 ... if taken) and point base/latest at it."""
    base = Path(base)
    base.mkdir(parents=True, exist_ok=True)
    stamp = (now or datetime.datetime.now()).strftime("%Y%m%d-%H%M%S")
    folder, n = base / stamp, 1
    while True:
        try:
            folder.mkdir()
            break
        except FileExistsError:
            n += 1
            folder = base / f"{stamp}-{n}"
    point_latest(base, folder)
    return folder


def point_latest(base: Path, folder: Path) -> None:
    """Replace base/latest with a relative link to folder, atomically (a reader never sees none)."""
    link = base / "latest"
    tmp = base / f".latest.{os.getpid()}"
    if tmp.is_symlink() or tmp.exists():
        tmp.unlink()
    tmp.symlink_to(folder.name)
    os.replace(tmp, link)


def write_bytes_atomic(path: os.PathLike, data: bytes) -> None:
    """Write to a temporary name, fsync, rename over the target, fsync the folder."""
    path = Path(path)
    tmp = path.with_name(f".{path.name}.tmp{os.getpid()}")
    with open(tmp, "wb") as stream:
        stream.write(data)
        stream.flush()
        os.fsync(stream.fileno())
    os.replace(tmp, path)
    fd = os.open(path.parent, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def json_safe(value: Any) -> Any:
    """The same data with NaN and infinity as None (JSON has no such numbers) and numpy scalars as Python's."""
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {k: json_safe(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [json_safe(v) for v in value]
    if hasattr(value, "item") and hasattr(value, "dtype"):  # numpy scalar
        return json_safe(value.item())
    return value


def write_json_atomic(path: os.PathLike, data: Any) -> None:
    write_bytes_atomic(path, (json.dumps(data, indent=2, sort_keys=False, allow_nan=False) + "\n").encode())
