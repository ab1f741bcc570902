"""The parts of the inspection pipeline, which issue brings each, and whether it is built here.

The demo and the README's status table read this, so that what is not built yet is said plainly
instead of being faked. A part counts as built when rosrun can find its executable.
"""

from __future__ import annotations

import dataclasses
from typing import Callable, List, Optional

from wind_turbine_inspection import PACKAGE_NAME


@dataclasses.dataclass(frozen=True)
class Component:
    name: str
    executable: str  # what rosrun starts
    issue: int
    what: str


COMPONENTS = (
    Component("simulator", "sim_node", 3, "built-in simulator: turbine world, quadrotor, camera, ground truth"),
    Component("dataset_recorder", "record_dataset", 3, "renders scripted flights into bags"),
    Component("detector", "detector_node", 4, "hub and blade detection from one image"),
    Component("synthetic_depth", "synthetic_depth_node", 5, "depth image that gives SLAM its metric scale"),
    Component("slam", "slam_node", 5, "ORB-SLAM2-style RGB-D SLAM (C++), TF and pose"),
    Component("planner", "planner_node", 6, "back-projected inspection plan with safety checks"),
    Component("mission", "mission_node", 7, "waypoint state machine, mission executive, photos"),
    Component("run_mission", "run_mission", 8, "one headless closed-loop mission with its report"),
)


def _rosrun_finds(executable: str) -> Optional[str]:
    import roslib.packages  # ROS's own lookup, the one rosrun uses

    try:
        found = roslib.packages.find_node(PACKAGE_NAME, executable)
    except Exception:  # rospkg raises several types when the package is not on ROS_PACKAGE_PATH
        return None
    return found[0] if found else None


@dataclasses.dataclass(frozen=True)
class ComponentStatus:
    component: Component
    path: Optional[str]

    @property
    def built(self) -> bool:
        return self.path is not None

    def as_dict(self) -> dict:
        return {"built": self.built, "executable": self.component.executable, "issue": self.component.issue,
                "what": self.component.what, "path": self.path}


def component_status(find: Callable[[str], Optional[str]] = _rosrun_finds) -> List[ComponentStatus]:
    return [ComponentStatus(c, find(c.executable)) for c in COMPONENTS]
