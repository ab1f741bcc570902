"""Inspection photos: each saved as a lossless PNG with a JSON sidecar, written atomically (temporary
name, fsync, rename), so an aborted mission keeps every photo taken so far, whole."""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any, Dict

import cv2
import numpy as np

from wind_turbine_inspection.report.run_folder import json_safe, write_bytes_atomic


class PhotoStore:
    """`store.save(rgb, metadata)` -> the PNG's path, in <folder>/<subfolder>/ (photos/; the mission
    keeps its close views for the rotor plane in views/)."""

    def __init__(self, folder: os.PathLike, rotation_deg: int = 0, subfolder: str = "photos"):
        if rotation_deg % 90 != 0:
            raise ValueError(f"photo rotation must be a multiple of 90 degrees, got {rotation_deg}")
        self.folder = Path(folder) / subfolder
        self.folder.mkdir(parents=True, exist_ok=True)
        self.rotation = (rotation_deg // 90) % 4
        self.count = len(list(self.folder.glob("*.png")))  # a restarted mission appends, never overwrites

    def save(self, rgb: np.ndarray, metadata: Dict[str, Any]) -> Path:
        if rgb.ndim != 3 or rgb.shape[2] != 3 or rgb.dtype != np.uint8 or rgb.size == 0:
            raise ValueError(f"a photo must be an HxWx3 uint8 image, got {rgb.dtype} {rgb.shape}")
        # a camera mounted upside down (the paper's GoPro) is turned back here; counter-clockwise turns
        upright = np.rot90(rgb, k=-self.rotation) if self.rotation else rgb
        ok, png = cv2.imencode(".png", cv2.cvtColor(np.ascontiguousarray(upright), cv2.COLOR_RGB2BGR))
        if not ok:
            raise ValueError("the photo could not be encoded as PNG")
        kind = str(metadata.get("kind", "photo")).lower()
        blade = metadata.get("blade", -1)
        name = f"{self.count:03d}_{kind}" + (f"_blade{blade}" if isinstance(blade, int) and blade >= 0 else "")
        path = self.folder / f"{name}.png"
        write_bytes_atomic(path, png.tobytes())
        sidecar = dict(metadata, file=path.name, width=int(upright.shape[1]), height=int(upright.shape[0]),
                       rotation_deg=self.rotation * 90)
        write_bytes_atomic(path.with_suffix(".json"),
                           (json.dumps(json_safe(sidecar), indent=2, allow_nan=False) + "\n").encode())
        self.count += 1
        return path
