"""Fixed-rate streams over simulated time (camera 30 Hz, ground truth 100 Hz, ...)."""

from __future__ import annotations


class RateSchedule:
    """due(t) is True once per period; after a stall it resumes on the grid instead of bursting."""

    def __init__(self, rate_hz: float, start: float = 0.0):
        if rate_hz <= 0:
            raise ValueError(f"a schedule needs a positive rate, got {rate_hz}")
        self.period = 1.0 / rate_hz
        self._next = start

    def due(self, now: float) -> bool:
        if now + 1e-9 < self._next:
            return False
        missed = int((now + 1e-9 - self._next) / self.period)
        self._next += (missed + 1) * self.period
        return True
