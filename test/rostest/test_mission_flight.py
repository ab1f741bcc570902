#!/usr/bin/env python3
"""The mission closed loop in the simulator: take off, fly to a waypoint 2 m away, settle within
0.2 m and 3 deg (ground truth, at the photo), photograph it, return, land, DONE; with a loss of
tracking injected mid-flight the drone holds, then resumes and still finishes."""

import json
import math
import os
import time
import unittest

import numpy as np
import rospy
import rostest
from nav_msgs.msg import Odometry
from scipy.spatial.transform import Rotation
from std_msgs.msg import String
from std_srvs.srv import SetBool

from wind_turbine_inspection.geometry import Transform
from wind_turbine_inspection.msg import MissionState
from wind_turbine_inspection.report.mission_log import read_mission_log


class TestMissionFlight(unittest.TestCase):
    def test_one_waypoint_mission(self):
        output_dir = rospy.get_param("~output_dir")
        lose = bool(rospy.get_param("~lose_tracking", False))
        world = json.loads(rospy.wait_for_message("/sim/turbine", String, timeout=60).data)
        world_from_map = Transform.from_xyz_yaw(world["takeoff"]["xyz"], world["takeoff"]["yaw"])
        states = []
        rospy.Subscriber("/inspection/state", MissionState, lambda m: states.append(m.state))
        truth = {}
        rospy.Subscriber("/sim/ground_truth", Odometry, lambda m: truth.update(msg=m))
        injected = False
        deadline = time.monotonic() + 170
        while time.monotonic() < deadline:
            if states and states[-1] in ("DONE", "EMERGENCY"):
                break
            if lose and not injected and "INSPECT" in states:
                rospy.wait_for_service("/truth_localiser/set_lost", timeout=5)
                lost = rospy.ServiceProxy("/truth_localiser/set_lost", SetBool)
                lost(True)
                rospy.sleep(2.0)  # simulated seconds
                lost(False)
                injected = True
            time.sleep(0.1)
        self.assertTrue(states, "the mission published no state")
        self.assertEqual(states[-1], "DONE", f"the mission ended in {states[-1]}")

        events = read_mission_log(output_dir)
        starts = [k for k, e in enumerate(events) if e["event"] == "start"]
        events = events[starts[-1]:]
        transitions = [e["text"] for e in events if e["event"] == "transition"]
        ends = [e for e in events if e["event"] == "end"]
        self.assertTrue(ends and ends[-1]["abort_reason"] is None, f"aborted: {ends}; {transitions}")
        if lose:
            self.assertTrue(any("-> HOLD" in t for t in transitions), transitions)
            self.assertTrue(any("resuming INSPECT" in t for t in transitions), transitions)
        photos = [e for e in events if e["event"] == "photo"]
        self.assertEqual(len(photos), 1, f"photos: {photos}")
        with open(os.path.join(output_dir, "photos", photos[0]["file"].replace(".png", ".json"))) as stream:
            sidecar = json.load(stream)
        target_world = world_from_map.apply(sidecar["target"]["position"])
        reached = np.array(sidecar["ground_truth_pose"]["position"])
        self.assertLess(float(np.linalg.norm(reached - target_world)), 0.2,
                        f"photo taken {np.linalg.norm(reached - target_world):.3f} m from the waypoint")
        yaw = Rotation.from_quat(sidecar["ground_truth_pose"]["orientation_xyzw"]).as_euler("xyz")[2]
        target_yaw = world["takeoff"]["yaw"] + sidecar["target"]["yaw"]
        error = abs((yaw - target_yaw + math.pi) % (2 * math.pi) - math.pi)
        self.assertLess(math.degrees(error), 3.0)
        self.assertTrue(os.path.isfile(os.path.join(output_dir, "photos", photos[0]["file"])))
        # the photo camera's extrinsics and its pose in map: the SLAM pose through the mount
        mount, slam = sidecar["camera_mount"], sidecar["slam_pose"]
        mount = Transform.from_xyz_quaternion(mount["xyz"], mount["orientation_xyzw"])
        base = Transform.from_xyz_quaternion(slam["position"], slam["orientation_xyzw"])
        self.assertLess(float(np.linalg.norm((base @ mount).translation - sidecar["camera_pose"]["position"])), 1e-6)
        self.assertLess(float(np.linalg.norm(mount.translation)), 0.5)  # on the airframe
        # DONE and the last ground truth travel on two connections: give the touchdown's sample a moment
        settle = time.monotonic() + 3.0
        while truth["msg"].pose.pose.position.z >= 0.05 and time.monotonic() < settle:
            time.sleep(0.05)
        self.assertLess(truth["msg"].pose.pose.position.z, 0.05, "not on the ground at the end")


if __name__ == "__main__":
    rospy.init_node("test_mission_flight")
    rostest.rosrun("wind_turbine_inspection", "mission_flight", TestMissionFlight)
