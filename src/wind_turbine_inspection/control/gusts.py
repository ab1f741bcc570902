"""How far the gusts swing the drone off a position it holds, and the standoff margin that follows.

Why. In gusts of 0.6-0.8 m/s the waypoint controller holds a waypoint only to +-0.5-0.8 m (the
Bebop's command reaches the motors 0.3 s late, which limits the gains), so a plan at the 3 m
standoff passed 2.2-2.3 m from the blades in random scenarios 1, 2 and 4 (session 10), under the
2.7 m (standoff - 0.3) the mission promises. The climb to the detection view holds one horizontal
position for 10-25 s before the plan is made: the swing about its mean there foretells the swing
at the waypoints (scenario 1: rms 0.49 m in the climb, 0.75 m closer than planned at its worst;
scenario 3: 0.09 m and 0.25 m). The planner then stands that much farther off (`standoff_margin`).
"""

from __future__ import annotations

import math
from typing import Optional, Tuple

from wind_turbine_inspection.control.time_window import TimeWindow


class GustMeter:
    """The horizontal error while a position is held, over the last `window` s: its rms about the mean."""

    def __init__(self, window: float):
        self._samples = TimeWindow(window)

    def add(self, now: float, error_xy: Tuple[float, float]) -> None:
        """One sample of (target - position) in the map's x and y; non-finite samples are ignored."""
        x, y = float(error_xy[0]), float(error_xy[1])
        if not (math.isfinite(now) and math.isfinite(x) and math.isfinite(y)):
            return
        self._samples.add(now, x, y)

    def swing(self) -> Optional[Tuple[float, float]]:
        """(rms distance from the mean position in m, seconds covered), None without two samples."""
        n = len(self._samples)
        if n < 2:
            return None
        xs, ys = self._samples.column(0), self._samples.column(1)
        mx, my = sum(xs) / n, sum(ys) / n
        rms = math.sqrt(sum((x - mx) ** 2 + (y - my) ** 2 for x, y in zip(xs, ys)) / n)
        return rms, self._samples.span()


def standoff_margin(rms: float, gain: float, allowance: float, cap: float) -> float:
    """How much farther off than the standoff to plan: `gain` x the rms swing (the worst excursion
    towards the rotor over a long inspection reached 4.4 sd on one axis, 3.1 x the 2-D rms), less
    the `allowance` the standoff's own margin covers, within [0, cap]."""
    if not math.isfinite(rms):
        return cap
    return min(cap, max(0.0, gain * rms - allowance))
