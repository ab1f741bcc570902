#!/usr/bin/env python3
"""The whole inspection closed loop (issue 8): the mission ends DONE without an abort reason, every
waypoint of the plan flown (/inspection/plan) is reached, photos are taken, the plan is refined
once from the three close views at the hub, and the drone never came nearer the true turbine than the planner's
minimum clearance (ground truth from the simulator)."""

import json
import os
import time
import unittest

import numpy as np
import rospy
import rostest
from nav_msgs.msg import Odometry, Path
from std_msgs.msg import String

from wind_turbine_inspection.evaluation.mission_evaluation import turbine_from_description
from wind_turbine_inspection.msg import InspectionPlan, MissionState
from wind_turbine_inspection.planning.config import load_planning_config
from wind_turbine_inspection.report.mission_log import read_mission_log


class TestMissionClosedLoop(unittest.TestCase):
    def test_the_whole_mission(self):
        output_dir = rospy.get_param("~output_dir")
        world = json.loads(rospy.wait_for_message("/sim/turbine", String, timeout=60).data)
        turbine = turbine_from_description(world)
        ground_z = world["takeoff"]["xyz"][2]
        states, plans, flown, paths, positions = [], [], [], [], []
        rospy.Subscriber("/inspection/state", MissionState, lambda m: states.append(m))
        rospy.Subscriber("/planner/plan", InspectionPlan, lambda m: plans.append(m))
        rospy.Subscriber("/inspection/plan", InspectionPlan, lambda m: flown.append(m))
        rospy.Subscriber("/inspection/path", Path, lambda m: paths.append(m))

        def on_truth(msg):
            p = msg.pose.pose.position
            if p.z > ground_z + 0.3:
                positions.append((p.x, p.y, p.z))

        rospy.Subscriber("/sim/ground_truth", Odometry, on_truth, queue_size=100)
        deadline = time.monotonic() + 380
        while time.monotonic() < deadline and not (states and states[-1].state in ("DONE", "EMERGENCY")):
            time.sleep(0.2)
        self.assertTrue(states, "no mission state was published")
        final = states[-1]
        self.assertEqual(final.state, "DONE", f"the mission ended in {final.state}: {final.message}")
        events = read_mission_log(output_dir)
        starts = [k for k, e in enumerate(events) if e["event"] == "start"]
        events = events[starts[-1]:] if starts else events  # this run's (the log appends to a kept folder)
        end = [e for e in events if e["event"] == "end"][-1]
        self.assertIsNone(end.get("abort_reason"), end)
        self.assertTrue(plans, "no plan was published")
        # the mission says what it flies: the first plan, then the refined one (the planner's last)
        self.assertEqual(len(flown), 2, "/inspection/plan should carry the first plan and the refined one")
        self.assertEqual(flown[-1].waypoints, plans[-1].waypoints)
        self.assertEqual([p.pose.position for p in paths[-1].poses],
                         [w.pose.position for w in flown[-1].waypoints])  # rviz's line of it
        reached = [e for e in events if e["event"] == "waypoint_reached"]
        self.assertEqual(len(reached), len(flown[-1].waypoints), "not every waypoint was reached")
        self.assertTrue([e for e in events if e["event"] == "photo"], "no photo was taken")
        # the rotor plane measured from the close views and the blades re-planned on it, once
        refinements = [e for e in events if e["event"] == "refinement"]
        self.assertEqual(len(refinements), 1, refinements)
        self.assertTrue(refinements[0]["success"], refinements[0]["message"])
        views = [e for e in events if e["event"] == "view"]
        self.assertEqual(len(views), 3)
        for view in views:  # each kept in views/ for the measurement to be run again offline
            self.assertTrue(os.path.isfile(os.path.join(output_dir, "views", view["file"])), view)
            self.assertTrue(view["camera_info"]["frame_id"], view)  # the camera it was taken with
        clearance = float(np.min(turbine.distance(np.asarray(positions))))
        limit = load_planning_config().min_clearance
        self.assertGreaterEqual(clearance, limit, f"came within {clearance:.2f} m of the turbine")


if __name__ == "__main__":
    rospy.init_node("test_mission_closed_loop")
    rostest.rosrun("wind_turbine_inspection", "mission_closed_loop", TestMissionClosedLoop)
