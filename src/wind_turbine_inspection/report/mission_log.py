"""mission_log.jsonl: one JSON object per line for every event of a mission (transitions, actions,
photos, errors), flushed and fsynced line by line so a crash loses at most the line being written."""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any, Dict, List

from wind_turbine_inspection.report.run_folder import json_safe


class MissionLog:
    def __init__(self, folder: os.PathLike):
        self.path = Path(folder) / "mission_log.jsonl"
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._stream = open(self.path, "a", encoding="utf-8")

    def append(self, event: str, **fields: Any) -> None:
        record = json_safe({"event": event, **fields})
        self._stream.write(json.dumps(record, allow_nan=False) + "\n")
        self._stream.flush()
        os.fsync(self._stream.fileno())

    def close(self) -> None:
        if not self._stream.closed:
            self._stream.close()


def read_mission_log(folder: os.PathLike) -> List[Dict[str, Any]]:
    """The events of a log; a torn last line (a crash mid-write) is skipped."""
    path = Path(folder) / "mission_log.jsonl"
    events = []
    if not path.is_file():
        return events
    for line in path.read_text(encoding="utf-8").splitlines():
        try:
            events.append(json.loads(line))
        except json.JSONDecodeError:
            continue
    return events
