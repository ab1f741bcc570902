"""Faults the simulator injects into what the drone publishes and receives (issue 9), from a YAML list:

    faults:
      - {kind: camera_dropout, start_s: 60, duration_s: 3}    # no image, no camera_info
      - {kind: frame_drop, value: 0.2}                        # each frame lost with this probability
      - {kind: brightness, start_s: 50, value: 0.5}           # exposure gain from then on
      - {kind: image_noise, value: 25}                        # extra Gaussian noise, sigma in grey levels
      - {kind: state_silent, start_s: 70, duration_s: 5}      # the flying-state / battery topics stop
      - {kind: cmd_delay, value: 0.3}                         # cmd_vel reaches the airframe this late (s)
      - {kind: battery, start_s: 80, value: 12}               # the battery reads this percentage from then on

Times are simulated seconds from the start of the simulation; `duration_s: 0` lasts to the end.
Faults that other nodes suffer (SLAM lost, a node killed) are acted out by the mission runner
(`run_mission --faults`), see `RUNNER_KINDS`.
"""

from __future__ import annotations

import dataclasses
import os
from typing import List, Literal, Optional, Tuple, Union

import numpy as np

from wind_turbine_inspection.schema import from_mapping, load_yaml, require

SIM_KINDS = ("camera_dropout", "frame_drop", "brightness", "image_noise", "state_silent", "cmd_delay", "battery")
RUNNER_KINDS = ("slam_lost", "kill_node")


@dataclasses.dataclass(frozen=True)
class Fault:
    kind: Literal["camera_dropout", "frame_drop", "brightness", "image_noise", "state_silent", "cmd_delay", "battery",
                  "slam_lost", "kill_node"]
    start_s: float = 0.0
    duration_s: float = 0.0  # 0 = to the end
    value: float = 0.0  # probability, gain, sigma, delay or percent, by kind
    node: str = ""  # kill_node: the node's name (/slam, /mission); roslaunch respawns it

    def validate(self) -> None:
        require(self.start_s >= 0, "start_s", "must be >= 0")
        require(self.duration_s >= 0, "duration_s", "must be >= 0 (0 = to the end)")
        if self.kind == "frame_drop":
            require(0.0 <= self.value <= 1.0, "value", "a probability within 0..1")
        if self.kind == "brightness":
            require(self.value > 0.0, "value", "an exposure gain > 0")
        if self.kind in ("image_noise", "cmd_delay"):
            require(self.value >= 0.0, "value", "must be >= 0")
        if self.kind == "cmd_delay":
            require(self.value <= 5.0, "value", "a delay of at most 5 s")
        if self.kind == "battery":
            require(0.0 <= self.value <= 100.0, "value", "a percentage within 0..100")
        if self.kind == "kill_node":
            require(self.node.startswith("/"), "node", "the node's full name, e.g. /slam")

    def active(self, t: float) -> bool:
        return t >= self.start_s and (self.duration_s == 0 or t < self.start_s + self.duration_s)


@dataclasses.dataclass(frozen=True)
class FaultPlan:
    faults: Tuple[Fault, ...] = ()


def load_fault_plan(path: Union[str, os.PathLike, None]) -> FaultPlan:
    """The faults of a YAML file; an empty path means none. ConfigError names a bad key."""
    if not path:
        return FaultPlan()
    return load_yaml(FaultPlan, path)


def fault_plan_from_mapping(data) -> FaultPlan:
    return from_mapping(FaultPlan, data)


class FaultInjector:
    """What the simulator asks, frame by frame and message by message."""

    def __init__(self, plan: FaultPlan, seed: int = 0):
        self.faults = [f for f in plan.faults if f.kind in SIM_KINDS]
        self.rng = np.random.default_rng(seed)

    def _active(self, kind: str, t: float) -> List[Fault]:
        return [f for f in self.faults if f.kind == kind and f.active(t)]

    def camera_dropped(self, t: float) -> bool:
        if self._active("camera_dropout", t):
            return True
        return any(self.rng.random() < f.value for f in self._active("frame_drop", t))

    def corrupt(self, rgb: np.ndarray, t: float) -> np.ndarray:
        gains = [f.value for f in self._active("brightness", t)]
        sigmas = [f.value for f in self._active("image_noise", t)]
        if not gains and not sigmas:
            return rgb
        image = rgb.astype(np.float32)
        for gain in gains:
            image *= gain
        for sigma in sigmas:
            if sigma > 0.0:  # (numpy refuses a scale of -0.0, which the plan's ">= 0" lets through)
                image += self.rng.normal(0.0, sigma, image.shape).astype(np.float32)
        return np.clip(image, 0, 255).astype(np.uint8)

    def state_silent(self, t: float) -> bool:
        return bool(self._active("state_silent", t))

    def cmd_delay(self, t: float) -> float:
        return max((f.value for f in self._active("cmd_delay", t)), default=0.0)

    def battery(self, t: float, percent: float) -> float:
        readings = [f.value for f in self._active("battery", t)]
        return min([percent] + readings)

    @property
    def any(self) -> bool:
        return bool(self.faults)


def runner_faults(plan: FaultPlan) -> List[Fault]:
    """The faults the mission runner acts out, in time order."""
    return sorted((f for f in plan.faults if f.kind in RUNNER_KINDS), key=lambda f: f.start_s)


def describe(plan: FaultPlan) -> Optional[str]:
    if not plan.faults:
        return None
    return "; ".join(f"{f.kind}" + (f" {f.value:g}" if f.value else "") + (f" {f.node}" if f.node else "")
                     + f" at {f.start_s:g} s" + (f" for {f.duration_s:g} s" if f.duration_s else "")
                     for f in plan.faults)
