"""The samples of the last few seconds: what the wind load and the gust meter average over."""

from __future__ import annotations

import collections
from typing import Deque, Optional, Tuple


class TimeWindow:
    """(time, values) samples no older than `window` s before the newest one."""

    def __init__(self, window: float):
        self.window = window
        self._samples: Deque[Tuple[float, Tuple[float, ...]]] = collections.deque()

    def add(self, now: float, *values: float) -> None:
        self._samples.append((now, values))
        while self._samples and now - self._samples[0][0] > self.window:
            self._samples.popleft()

    def __len__(self) -> int:
        return len(self._samples)

    def column(self, k: int) -> Tuple[float, ...]:
        """The k-th value of every sample, oldest first."""
        return tuple(values[k] for _, values in self._samples)

    def span(self) -> Optional[float]:
        """Seconds from the oldest sample to the newest, None when empty."""
        return self._samples[-1][0] - self._samples[0][0] if self._samples else None
