#!/usr/bin/env python3
"""The planner node on detections it must refuse: none yet, fewer than three blades, NaN angles, a
hub outside the image, a stale detection, no TF for the camera, a NaN or negative standoff margin;
each is answered with a reason and no plan is published. A good detection then plans, and with a
standoff margin the plan stands that much farther off."""

import math
import time
import unittest

import rospy
import rostest
from std_srvs.srv import Trigger

from wind_turbine_inspection.msg import InspectionPlan, TurbineDetection, Waypoint
from wind_turbine_inspection.srv import PlanInspection


def detection(blades=(math.pi / 2, math.pi / 2 + 2.0944, math.pi / 2 + 4.1888), hub=(428.0, 240.0),
              age=0.0, frame="camera_optical", lengths=(150.0, 150.0, 150.0)):
    msg = TurbineDetection(found=True, hub_u=hub[0], hub_v=hub[1], blade_angles=list(blades),
                           blade_lengths_px=list(lengths[: len(blades)]), confidence=0.9, method="test",
                           image_width=856, image_height=480)
    msg.header.stamp = rospy.Time.now() - rospy.Duration(age)
    msg.header.frame_id = frame
    return msg


class TestPlannerBadInput(unittest.TestCase):
    def test_refusals_then_a_plan(self):
        rospy.wait_for_service("/planner/replan", timeout=20)
        replan = rospy.ServiceProxy("/planner/replan", Trigger)
        pub = rospy.Publisher("/detection/turbine", TurbineDetection, queue_size=5)
        plans = []
        rospy.Subscriber("/planner/plan", InspectionPlan, plans.append)
        deadline = time.monotonic() + 10
        while pub.get_num_connections() == 0 and time.monotonic() < deadline:
            time.sleep(0.05)

        answer = replan()
        self.assertFalse(answer.success)
        self.assertIn("no turbine detection received yet", answer.message)

        cases = [(detection(blades=(1.0, 3.0)), "2 blades"),
                 (detection(blades=(1.0, math.nan, 5.0)), "NaN"),
                 (detection(hub=(2000.0, 240.0)), "outside the 856x480 image"),
                 (detection(age=10.0), "s old"),
                 (detection(frame="no_such_frame"), "transform")]
        for msg, words in cases:
            pub.publish(msg)
            time.sleep(0.3)
            answer = replan()
            self.assertFalse(answer.success, words)
            self.assertIn(words, answer.message)
        with_margin = rospy.ServiceProxy("/planner/replan_with_margin", PlanInspection)
        pub.publish(detection())
        time.sleep(0.3)
        for margin in (math.nan, -0.5):
            answer = with_margin(standoff_margin=margin)
            self.assertFalse(answer.success, margin)
            self.assertIn("standoff margin", answer.message)
        time.sleep(0.5)
        self.assertEqual(plans, [], "a refused detection published a plan")

        pub.publish(detection())
        time.sleep(0.3)
        answer = replan()
        self.assertTrue(answer.success, answer.message)
        deadline = time.monotonic() + 5
        while not plans and time.monotonic() < deadline:
            time.sleep(0.05)
        self.assertEqual(len(plans), 1)
        kinds = [w.kind for w in plans[0].waypoints]
        self.assertEqual(len(kinds) - kinds.count(Waypoint.TRANSIT), 11)  # the paper's pattern (10) and HOME
        self.assertGreaterEqual(kinds.count(Waypoint.TRANSIT), 3)  # backing off, at least after each tip

        pub.publish(detection())
        time.sleep(0.3)
        answer = with_margin(standoff_margin=0.8)  # the mission's margin for its gusts
        self.assertTrue(answer.success, answer.message)
        self.assertIn("standoff 3.80 m", answer.message)
        deadline = time.monotonic() + 5
        while len(plans) < 2 and time.monotonic() < deadline:
            time.sleep(0.05)
        self.assertEqual(len(plans), 2)
        self.assertAlmostEqual(plans[1].standoff, plans[0].standoff + 0.8, places=3)


if __name__ == "__main__":
    rospy.init_node("test_planner_bad_input")
    rostest.rosrun("wind_turbine_inspection", "planner_bad_input", TestPlannerBadInput)
