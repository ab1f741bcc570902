"""The drone's velocity from successive map poses, for the tilt-commanded drones' inner velocity loop.

A pose that jumps is not motion: when the SLAM starts a new map (reset, or the node respawned) the
pose moves by metres between two samples, and a velocity taken from that jump (a fault bench run:
228 m/s) made the velocity loop tilt the drone fully against it, 2 m/s towards the rotor in the
blind back-off that followed. The estimate starts over (at rest) on a new map and on any step
faster than `max_speed`, which no flight reaches (the SLAM's own jitter over 20 random missions:
6.6 m/s at most, from one frame to the next).
"""

from __future__ import annotations

from typing import Optional, Sequence, Tuple

import numpy as np

_SMOOTHING = 0.3  # the new sample's weight (exponential smoothing over a few control ticks)


class PoseVelocity:
    def __init__(self, max_speed: float = 10.0):
        if not max_speed > 0.0:
            raise ValueError(f"max_speed must be > 0, got {max_speed}")
        self.max_speed = float(max_speed)
        self.velocity = np.zeros(3)
        self._last: Optional[Tuple[float, np.ndarray]] = None
        self._epoch: Optional[int] = None
        self.jumps = 0  # steps taken for discontinuities (a diagnostic)

    def update(self, stamp: float, position: Sequence[float], map_epoch: int) -> np.ndarray:
        """The velocity (map frame, m/s) after the pose `position` at `stamp`; a stamp not newer than
        the last one changes nothing, a non-finite position is ignored."""
        position = np.asarray(position, dtype=np.float64)
        if not (np.all(np.isfinite(position)) and np.isfinite(stamp)):
            return self.velocity
        if map_epoch != self._epoch:
            self._epoch, self._last, self.velocity = map_epoch, None, np.zeros(3)
        if self._last is not None and stamp <= self._last[0] + 1e-6:
            return self.velocity
        if self._last is not None:
            raw = (position - self._last[1]) / (stamp - self._last[0])
            if float(np.linalg.norm(raw)) > self.max_speed:
                self.jumps += 1
                self.velocity = np.zeros(3)  # a jump, not motion: start over from here, at rest
            else:
                self.velocity = (1.0 - _SMOOTHING) * self.velocity + _SMOOTHING * raw
        self._last = (float(stamp), position.copy())
        return self.velocity
