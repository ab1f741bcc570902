#!/usr/bin/env python3
"""Detector + planner on a replayed simulator dataset: /planner/replan answers with a plan, and the
latched plan, path and markers describe the true turbine (hub within 2 % of D, the paper's pattern)."""

import json
import math
import time
import unittest

import numpy as np
import rospy
import rostest
from nav_msgs.msg import Path
from std_msgs.msg import String
from std_srvs.srv import Trigger
from visualization_msgs.msg import MarkerArray

from wind_turbine_inspection.geometry import Transform
from wind_turbine_inspection.msg import InspectionPlan, TurbineDetection, Waypoint
from wind_turbine_inspection.planning import load_planning_config


class TestPlannerReplay(unittest.TestCase):
    def test_plan_from_the_replayed_flight(self):
        world = json.loads(rospy.wait_for_message("/sim/turbine", String, timeout=30).data)
        rospy.wait_for_message("/detection/turbine", TurbineDetection, timeout=30)
        time.sleep(1.0)  # a detection with its TF in the buffer
        replan = rospy.ServiceProxy("/planner/replan", Trigger)
        rospy.wait_for_service("/planner/replan", timeout=10)
        answer = None
        for _ in range(10):
            answer = replan()
            if answer.success:
                break
            time.sleep(0.5)
        self.assertTrue(answer.success, answer.message)

        plan = rospy.wait_for_message("/planner/plan", InspectionPlan, timeout=5)
        path = rospy.wait_for_message("/planner/path", Path, timeout=5)
        markers = rospy.wait_for_message("/planner/markers", MarkerArray, timeout=5)
        self.assertEqual(plan.header.frame_id, "map")
        map_from_world = Transform.from_xyz_yaw(world["takeoff"]["xyz"], world["takeoff"]["yaw"]).inverse()
        true_hub = map_from_world.apply(world["hub"])
        hub = np.array([plan.hub.x, plan.hub.y, plan.hub.z])
        self.assertLess(np.linalg.norm(hub - true_hub), 0.02 * 10.0, f"planned hub {hub}, true {true_hub}")
        kinds = [w.kind for w in plan.waypoints if w.kind != Waypoint.TRANSIT]  # transits: backing off after tips
        self.assertEqual(kinds, [Waypoint.HUB] + [Waypoint.VIEW] * 3  # the close views (rotor_plane_measurement)
                         + [Waypoint.BLADE_MID, Waypoint.BLADE_TIP, Waypoint.HUB] * 3 + [Waypoint.HOME])
        self.assertGreaterEqual([w.kind for w in plan.waypoints].count(Waypoint.TRANSIT), 3)  # at least after each tip
        self.assertEqual(len(path.poses), len(plan.waypoints))
        self.assertGreater(len(markers.markers), len(plan.waypoints))
        self.assertAlmostEqual(plan.standoff, 3.0)
        normal = np.array([plan.rotor_normal.x, plan.rotor_normal.y, plan.rotor_normal.z])
        # 3 m in front of the surfaces: 3-3.6 m in front of the rotor plane, and a point r across the
        # rotor r sin(doubt) farther for the margin of the rotor's yaw (planning.md)
        config = load_planning_config()
        doubt = math.sin(math.radians(max(config.rotor_yaw_margin_deg, config.fitted_yaw_margin_deg)))
        right = np.array([-normal[1], normal[0], 0.0]) / np.linalg.norm(normal[:2])
        for w in plan.waypoints[:-1]:
            p = np.array([w.pose.position.x, w.pose.position.y, w.pose.position.z])
            across = abs(float((p - hub) @ right))
            self.assertTrue(3.0 < float((p - hub) @ normal) < 3.6 + across * doubt, (w.kind, p, across))


if __name__ == "__main__":
    rospy.init_node("test_planner_replay")
    rostest.rosrun("wind_turbine_inspection", "planner_replay", TestPlannerReplay)
