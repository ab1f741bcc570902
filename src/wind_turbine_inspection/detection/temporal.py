"""TemporalFilter: smooths detections across the frames of a video (the node's continuous mode).

Single shots (the mission's DETECT service, detect_images) never use it. On video, the hub pixel and
the blade angles jitter by a pixel or a fraction of a degree from frame to frame; a first-order
low-pass (time constants in `config/detection/*.yaml: temporal`) removes that without lagging a
moving drone by more than a fraction of a second. A jump larger than `max_hub_jump_px` or
`max_angle_jump_deg`, a different blade count, or stamps going backwards restart the filter: the scene
changed and the old estimate must not leak into the new one. Frames that miss the turbine keep the
last estimate for `hold_s` (with its confidence decaying), then the filter reports "not found".
"""

from __future__ import annotations

import dataclasses
import math
from typing import Optional, Union

import numpy as np

from wind_turbine_inspection.detection.config import DetectorConfig, TemporalConfig
from wind_turbine_inspection.detection.detection import Detection, make_detection, wrap_angle


def _wrap_pi(angle: np.ndarray) -> np.ndarray:
    return (angle + math.pi) % (2.0 * math.pi) - math.pi


class TemporalFilter:
    def __init__(self, config: Union[DetectorConfig, TemporalConfig, None] = None):
        if isinstance(config, DetectorConfig):
            config = config.temporal
        self.config = config if config is not None else TemporalConfig()
        self._estimate: Optional[Detection] = None
        self._stamp: Optional[float] = None  # of the last update
        self._seen: Optional[float] = None  # of the last frame that showed the turbine

    def reset(self) -> None:
        self._estimate, self._stamp, self._seen = None, None, None

    @property
    def estimate(self) -> Optional[Detection]:
        return self._estimate

    def update(self, detection: Detection, stamp: float) -> Detection:
        """The filtered detection for the frame at `stamp` (seconds)."""
        if not math.isfinite(stamp):
            raise ValueError(f"stamp must be finite, got {stamp}")
        if self._stamp is not None and stamp < self._stamp:
            self.reset()
        previous_stamp, self._stamp = self._stamp, stamp
        if not detection.found:
            return self._held(detection, stamp)
        if self._estimate is None or previous_stamp is None or self._jumped(detection):
            self._estimate, self._seen = detection, stamp
            return detection
        dt = stamp - (self._seen if self._seen is not None else previous_stamp)
        self._estimate = self._blend(self._estimate, detection, dt)
        self._seen = stamp
        return self._estimate

    def _held(self, detection: Detection, stamp: float) -> Detection:
        if self._estimate is None or self._seen is None or stamp - self._seen > self.config.hold_s:
            self._estimate, self._seen = None, None
            return detection
        # the last estimate, its confidence falling linearly to 0 over the hold time
        fade = 1.0 - (stamp - self._seen) / max(self.config.hold_s, 1e-9)
        return dataclasses.replace(self._estimate, confidence=self._estimate.confidence * fade,
                                   segments=detection.segments, mask=detection.mask,
                                   elapsed_ms=detection.elapsed_ms)

    def _jumped(self, detection: Detection) -> bool:
        old = self._estimate
        if len(old.blade_angles) != len(detection.blade_angles):
            return True
        if math.hypot(detection.hub_uv[0] - old.hub_uv[0], detection.hub_uv[1] - old.hub_uv[1]) \
                > self.config.max_hub_jump_px:
            return True
        change = _wrap_pi(np.asarray(detection.blade_angles) - np.asarray(old.blade_angles))
        return bool(np.degrees(np.abs(change)).max(initial=0.0) > self.config.max_angle_jump_deg)

    def _blend(self, old: Detection, new: Detection, dt: float) -> Detection:
        """First-order low-pass with the gain 1 - exp(-dt / tau) (the same for any frame rate)."""
        def gain(tau: float) -> float:
            return 1.0 if tau <= 0 else 1.0 - math.exp(-max(dt, 0.0) / tau)

        k_hub, k_angle = gain(self.config.hub_time_constant_s), gain(self.config.angle_time_constant_s)
        hub = np.asarray(old.hub_uv) + k_hub * (np.asarray(new.hub_uv) - np.asarray(old.hub_uv))
        # both are sorted by angle and no angle jumped, so blade k of one is blade k of the other
        old_angles = np.asarray(old.blade_angles)
        angles = old_angles + k_angle * _wrap_pi(np.asarray(new.blade_angles) - old_angles)
        lengths = np.asarray(old.blade_lengths_px) + k_angle * (np.asarray(new.blade_lengths_px)
                                                                - np.asarray(old.blade_lengths_px))
        try:
            return make_detection(hub, [wrap_angle(a) for a in angles], lengths, new.confidence, new.method,
                                  new.segments, new.mask, inferred=new.inferred or None)
        except ValueError:
            return new
