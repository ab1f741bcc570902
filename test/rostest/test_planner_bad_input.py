#!/usr/bin/env python3
"""The planner node on detections it must refuse: none yet, fewer than three blades, NaN angles, a
hub outside the image, a stale detection, no TF for the camera, a NaN or negative standoff margin;
each is answered with a reason and no plan is published. A good detection then plans, and with a
standoff margin the plan stands that much farther off. The refinement from close views refuses what
it cannot use (no plan yet, images and poses that do not pair, a bad encoding, a wrong size, a NaN
pose, a resume index beyond the plan, views that show no turbine), each with a reason and no new plan."""

import math
import time
import unittest

import numpy as np
import rospy
import rostest
from geometry_msgs.msg import Point, Pose, Quaternion
from sensor_msgs.msg import Image
from std_srvs.srv import Trigger

from wind_turbine_inspection.msg import InspectionPlan, TurbineDetection, Waypoint
from wind_turbine_inspection.srv import PlanInspection, RefineRotorPlane, RefineRotorPlaneRequest


def detection(blades=(math.pi / 2, math.pi / 2 + 2.0944, math.pi / 2 + 4.1888), hub=(428.0, 240.0),
              age=0.0, frame="camera_optical", lengths=(150.0, 150.0, 150.0)):
    msg = TurbineDetection(found=True, hub_u=hub[0], hub_v=hub[1], blade_angles=list(blades),
                           blade_lengths_px=list(lengths[: len(blades)]), confidence=0.9, method="test",
                           image_width=856, image_height=480)
    msg.header.stamp = rospy.Time.now() - rospy.Duration(age)
    msg.header.frame_id = frame
    return msg


def image(width=856, height=480, encoding="rgb8"):
    channels = 1 if encoding == "mono8" else 3
    data = np.zeros((height, width, channels), np.uint8)  # no turbine in it
    return Image(width=width, height=height, encoding=encoding, step=width * channels, data=data.tobytes())


def camera_pose():
    """A level camera at the plan's hub point looking along -x, at the rotor."""
    return Pose(Point(7.0, 0.0, 6.0), Quaternion(0.5, 0.5, -0.5, -0.5))


def refine_request(images, poses, resume=4):
    return RefineRotorPlaneRequest(images=images, camera_poses=poses, resume_index=resume, start=Point(7.0, 0.0, 6.8))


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
        rospy.wait_for_service("/planner/refine_rotor_plane", timeout=5)
        refine = rospy.ServiceProxy("/planner/refine_rotor_plane", RefineRotorPlane)
        answer = refine(refine_request([image()] * 3, [camera_pose()] * 3))
        self.assertFalse(answer.success)
        self.assertIn("no plan was made to refine", answer.message)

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
        # the paper's pattern (10), the three close views after the first hub point, and HOME
        self.assertEqual(len(kinds) - kinds.count(Waypoint.TRANSIT), 14)
        self.assertEqual(kinds[1:4], [Waypoint.VIEW] * 3)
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

        nan_pose = camera_pose()
        nan_pose.position.x = math.nan
        cases = [(refine_request([image()] * 2, [camera_pose()] * 3), "2 images but 3 camera poses"),
                 (refine_request([image(encoding="yuv422")] * 3, [camera_pose()] * 3), "view 0: unsupported"),
                 (refine_request([image(width=640, height=360)] * 3, [camera_pose()] * 3), "view 0 is 640 x 360"),
                 (refine_request([image()] * 3, [nan_pose] + [camera_pose()] * 2), "view 0: a non-finite"),
                 (refine_request([image()] * 3, [camera_pose()] * 3, resume=99), "resume index 99"),
                 (refine_request([image()] * 3, [camera_pose()] * 3), "rotor plane not measured")]
        for request, words in cases:
            answer = refine(request)
            self.assertFalse(answer.success, words)
            self.assertIn(words, answer.message)
            self.assertTrue(math.isnan(answer.yaw_change_deg), words)
        time.sleep(0.5)
        self.assertEqual(len(plans), 2, "a refused refinement published a plan")


if __name__ == "__main__":
    rospy.init_node("test_planner_bad_input")
    rostest.rosrun("wind_turbine_inspection", "planner_bad_input", TestPlannerBadInput)
