"""Wind: a mean wind plus gusts (an Ornstein-Uhlenbeck process per horizontal axis), deterministic for a seed."""

from __future__ import annotations

import math

import numpy as np

from wind_turbine_inspection.sim.scenario import WindConfig


class Wind:
    def __init__(self, config: WindConfig, seed: int):
        self.config = config
        direction = math.radians(config.direction_deg)
        self.mean = np.array([math.cos(direction), math.sin(direction), 0.0]) * config.speed
        self.gust = np.zeros(3)
        self._rng = np.random.default_rng(seed + 7919)

    def step(self, dt: float) -> np.ndarray:
        """Advance by dt; the wind velocity (world, m/s) for this step."""
        if self.config.gust_std > 0.0:
            tau = self.config.gust_time_constant
            decay = math.exp(-dt / tau)
            spread = self.config.gust_std * math.sqrt(1.0 - decay * decay)
            self.gust[:2] = self.gust[:2] * decay + self._rng.normal(0.0, spread, 2)
        return self.mean + self.gust
