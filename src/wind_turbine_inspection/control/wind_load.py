"""The wind's load on the drone, from the share of its tilt limit it flies (`DroneAdapter.tilt_load`).

A tilt-commanded drone holds against the wind by tilting into it; at its tilt limit it has nothing
left, and a gust beyond carries it off whatever the controller asks (random scenario 12: a Bebop 2
limited to 10 deg holds 3.5 m/s, the wind was 2.8 m/s with 0.7 m/s gusts, and it was carried 2 m
towards the rotor in 4 s). The executive asks two things of the load: before the inspection, do the mean
and the gusts over the last window leave a margin (`verdict`); while inspecting, has the drone been
at the limit for a while (`saturated_for`), so it backs away before the drift limit trips.
"""

from __future__ import annotations

import math
from typing import Optional, Tuple

from wind_turbine_inspection.control.time_window import TimeWindow


class WindLoad:
    def __init__(self, window: float, saturation: float):
        self.saturation = saturation  # the load that counts as at the limit
        self._samples = TimeWindow(window)
        self._saturated_since: Optional[float] = None

    def add(self, now: float, load: Optional[float]) -> None:
        """A sample (None or non-finite: the drone's tilt is unknown, which ends a saturation run)."""
        if load is None or not math.isfinite(load) or not math.isfinite(now):
            self._saturated_since = None
            return
        self._samples.add(now, load)
        if load < self.saturation:
            self._saturated_since = None
        elif self._saturated_since is None:
            self._saturated_since = now

    def statistics(self) -> Optional[Tuple[float, float, float]]:
        """(mean, standard deviation, seconds covered) of the window's samples, None when empty."""
        if not len(self._samples):
            return None
        loads = self._samples.column(0)
        mean = sum(loads) / len(loads)
        sd = math.sqrt(sum((x - mean) ** 2 for x in loads) / len(loads))
        return mean, sd, self._samples.span()

    def verdict(self, limit: float, min_span: float) -> Optional[str]:
        """Why the wind is too strong to fly near the turbine (mean + 2 sd of the load over `limit`),
        None when it is not, or when too little is known to tell (under `min_span` s of samples)."""
        stats = self.statistics()
        if stats is None or stats[2] < min_span:
            return None
        mean, sd, span = stats
        if mean + 2.0 * sd <= limit:
            return None
        return (f"the wind is too strong to inspect safely: holding took {100 * mean:.0f} % of the tilt limit "
                f"(gusts +-{100 * sd:.0f} %, over {span:.0f} s), over the {100 * limit:.0f} % allowed "
                "for mean + 2 sd (a higher tilt limit on the drone raises it)")

    def saturated_for(self, now: float) -> float:
        """Seconds the load has stayed at the saturation level up to now (0 when it is not there)."""
        return 0.0 if self._saturated_since is None else now - self._saturated_since
