"""Does the SLAM still agree with the driver's odometry? A check on the pose the mission flies by.

Where the driver has odometry (bebop_autonomy, ardrone_autonomy), the SLAM publishes map -> odom, the
correction that puts the driver's dead reckoning into its map. The odometry drifts slowly (a few cm/s),
so that correction changes slowly too; when the SLAM's estimate freezes or jumps while the drone moves
(random scenario 14: the SLAM's pose stood still, still reporting OK, while the drone climbed to 94 m
and wandered 90 m off, the controller winding its wind estimate up against a target that came no
nearer), the correction moves as fast as the drone. The check: where would the drone be now with
the correction of `window` s ago? Farther than `max_disagreement` across or `max_vertical` up or
down from where the present one puts it means one of the two is wrong, and the mission cannot tell
which. The vertical is the sharper test: both frames are gravity-aligned and the driver's height
comes from its barometer and sonar, while across the yaw's small corrections move a drone 10 m
from the odometry's origin by decimetres (a healthy gusty flight reached 1.0 m across in 3 s);
and the SLAM's failure seen is vertical (climbing along a blade, whose edges tell nothing of
height, it lost 1.2 m of the climb).
"""

from __future__ import annotations

import collections
import math
from typing import Deque, Optional, Sequence, Tuple

import numpy as np

from wind_turbine_inspection.geometry import Transform


class OdometryAgreement:
    def __init__(self, window: float, max_disagreement: float, max_vertical: float):
        self.window = window  # s
        self.max_disagreement = max_disagreement  # m, horizontal
        self.max_vertical = max_vertical  # m
        self._corrections: Deque[Tuple[float, Transform]] = collections.deque()
        self.largest = (0.0, 0.0)  # m, the largest (horizontal, vertical) disagreements seen

    def reset(self) -> None:
        self._corrections.clear()

    def update(self, now: float, map_from_odom: Transform, odom_position: Sequence[float]) -> Optional[str]:
        """Add the present correction; why the SLAM and the odometry disagree, None while they agree
        (or while under `window` s of corrections are known)."""
        position = np.asarray(odom_position, dtype=float)
        finite = np.all(np.isfinite(position)) and np.all(np.isfinite(map_from_odom.translation))
        if not (math.isfinite(now) and finite):
            return None
        if self._corrections and now < self._corrections[-1][0]:
            self.reset()  # the clock went back (a bag replayed, the simulation restarted)
        self._corrections.append((now, map_from_odom))
        while len(self._corrections) > 1 and now - self._corrections[1][0] >= self.window:
            self._corrections.popleft()
        then, old = self._corrections[0]
        if now - then < self.window:
            return None
        moved = map_from_odom.apply(position) - old.apply(position)
        across, vertical = float(np.hypot(moved[0], moved[1])), abs(float(moved[2]))
        self.largest = (max(self.largest[0], across), max(self.largest[1], vertical))
        if across <= self.max_disagreement and vertical <= self.max_vertical:
            return None
        return (f"the SLAM and the driver's odometry disagree by {across:.1f} m across and {vertical:.1f} m "
                f"in height over {now - then:.1f} s (the SLAM's pose frozen or jumping): the pose cannot be trusted")
