"""The drone's altitude over time, for the scene mode's ground plane: the height at an image's stamp
and whether it has settled (the first, initialising depth waits for a steady hover)."""

from __future__ import annotations

import math
import threading
from typing import Optional, Tuple


class Altimeter:
    """The latest altitudes (base_link above the ground, m, with their stamps and vertical speeds):
    the height at an image's stamp (carried forward with the vertical speed: the Bebop's odometry
    comes at 5 Hz), and whether it has settled (for the first, initialising depth)."""

    def __init__(self, settle_s: float = 0.5, settle_m: float = 0.05):
        if not (math.isfinite(settle_s) and settle_s > 0 and math.isfinite(settle_m) and settle_m >= 0):
            raise ValueError(f"settle_s must be > 0 and settle_m >= 0, got {settle_s}, {settle_m}")
        self.settle_s, self.settle_m = float(settle_s), float(settle_m)
        self.readings = []  # (stamp s, metres, vertical speed m/s)
        self.roll_pitch: Optional[Tuple[float, float]] = None
        self.lock = threading.Lock()

    def add(self, stamp: float, metres: float, vz: float = 0.0,
            roll_pitch: Optional[Tuple[float, float]] = None) -> bool:
        """Record a reading; False (and nothing recorded) when a value is not finite."""
        if not (math.isfinite(metres) and math.isfinite(vz) and math.isfinite(stamp)):
            return False
        with self.lock:
            if self.readings and stamp + 1.0 < self.readings[-1][0]:
                self.readings = []  # time went back (a bag restarted)
            self.readings.append((stamp, float(metres), float(vz)))
            newest = self.readings[-1][0]
            self.readings = [r for r in self.readings if newest - r[0] <= self.settle_s + 1.0]
            if roll_pitch is not None:
                self.roll_pitch = roll_pitch
        return True

    def at(self, stamp: float) -> Tuple[Optional[float], bool, Optional[Tuple[float, float]]]:
        """(metres at `stamp` or None when the readings are older than 1 s, settled, roll_pitch)."""
        with self.lock:
            if not self.readings:
                return None, False, self.roll_pitch
            t, metres, vz = self.readings[-1]
            if abs(stamp - t) > 1.0:
                return None, False, self.roll_pitch
            window = [m for ts, m, _ in self.readings if t - ts <= self.settle_s]
            span = t - self.readings[0][0]
            settled = span >= 0.8 * self.settle_s and len(window) >= 2 and max(window) - min(window) <= self.settle_m
            return metres + vz * max(0.0, min(0.5, stamp - t)), settled, self.roll_pitch
