"""Which plan the mission flies, for /inspection/plan and /inspection/path.

The planner publishes every plan it makes (/planner/plan), but the executive decides what it flies:
a refined plan that comes after `refine_timeout`, or one that would change a waypoint already
flown, is not taken. So the mission keeps the last few plan messages it was offered and, each time
the executive's plan changes, says which of them it now flies (none for a plan read from a file).
The messages are opaque here: ROS-free, unit-tested (test_flown_plan.py).
"""

from __future__ import annotations

import dataclasses
from typing import Any, List, Optional, Sequence, Tuple

from wind_turbine_inspection.planning.plan import PlannedWaypoint


@dataclasses.dataclass(frozen=True)
class FlownPlanChange:
    waypoints: Tuple[PlannedWaypoint, ...]
    message: Optional[Any]  # the message it was offered in, None for a plan that came otherwise


class FlownPlanTracker:
    def __init__(self, keep: int = 4):
        if keep < 1:
            raise ValueError(f"keep must be >= 1, got {keep}")
        self.keep = keep
        self.offers: List[Tuple[Tuple[PlannedWaypoint, ...], Any]] = []
        self.flying: Tuple[PlannedWaypoint, ...] = ()

    def offered(self, waypoints: Sequence[PlannedWaypoint], message: Any) -> None:
        """A plan the executive may fly, in the message it came in."""
        self.offers = (self.offers + [(tuple(waypoints), message)])[-self.keep:]

    def update(self, flying: Sequence[PlannedWaypoint]) -> Optional[FlownPlanChange]:
        """The executive's plan now: what to publish when it changed, else None."""
        flying = tuple(flying)
        if not flying or flying == self.flying:
            return None
        self.flying = flying
        message = next((m for waypoints, m in reversed(self.offers) if waypoints == flying), None)
        return FlownPlanChange(flying, message)
