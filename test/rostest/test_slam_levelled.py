#!/usr/bin/env python3
"""slam_node levels its map by the driver's odometry: initialised while odom -> base_link says the
drone hovers tilted (roll 6 deg, pitch -8 deg, as in a 2.8 m/s wind), the base keeps that tilt in
the map (map z up) and the map keeps the base's heading (yaw 0). With a stabilised camera (~stabilised:
the Bebop 2's level crop) the camera's frame is level already and the map is not tilted again."""

import math
import os
import sys
import threading
import time
import unittest

import numpy as np
import rospy
import rostest
import tf2_ros
from geometry_msgs.msg import PoseStamped, TransformStamped

from wind_turbine_inspection.geometry import Transform
from wind_turbine_inspection.ros.rosout_watch import RosoutWatch

sys.path.insert(0, os.path.dirname(os.path.realpath(__file__)))  # the source folder (catkin's relay runs us)
from test_slam_bad_input import HEIGHT, WIDTH, camera_info, depth, image, input_publishers, textured

ROLL, PITCH, YAW = math.radians(6.0), math.radians(-8.0), 0.7


class TestSlamLevelled(unittest.TestCase):
    def setUp(self):
        self.lock = threading.Lock()
        self.poses = []
        rospy.Subscriber("/slam/pose", PoseStamped, self.on_pose, queue_size=100)
        self.rosout = RosoutWatch("slam")
        self.odom = tf2_ros.TransformBroadcaster()
        self.images, self.depths, self.infos = input_publishers(self)

    def on_pose(self, msg):
        with self.lock:
            self.poses.append(msg)

    def test_the_map_is_levelled_by_the_odometry(self):
        tex = textured()
        wall = np.full((HEIGHT, WIDTH), 5.0, np.float32)
        tilted = Transform.from_xyz_rpy([1.0, 2.0, 1.0], (ROLL, PITCH, YAW))
        q = tilted.quaternion_xyzw
        t = 100.0
        for _ in range(15):
            stamp = rospy.Time.from_sec(t)
            odom = TransformStamped()
            odom.header.stamp, odom.header.frame_id, odom.child_frame_id = stamp, "odom", "base_link"
            odom.transform.translation.x, odom.transform.translation.y, odom.transform.translation.z = 1.0, 2.0, 1.0
            (odom.transform.rotation.x, odom.transform.rotation.y, odom.transform.rotation.z,
             odom.transform.rotation.w) = (float(v) for v in q)
            self.odom.sendTransform(odom)
            self.infos.publish(camera_info(stamp))
            self.depths.publish(depth(stamp, wall))
            time.sleep(0.01)
            self.images.publish(image(stamp, tex))
            time.sleep(1.0 / 15.0)
            t += 1.0 / 15.0
        deadline = time.monotonic() + 5.0
        while time.monotonic() < deadline and not self.poses:
            time.sleep(0.1)
        with self.lock:
            self.assertTrue(self.poses, self.rosout.lines()[-10:])
            o = self.poses[-1].pose.orientation
        roll, pitch, yaw = Transform.from_xyz_quaternion([0, 0, 0], [o.x, o.y, o.z, o.w]).rpy
        stabilised = bool(rospy.get_param("~stabilised", False))
        self.assertAlmostEqual(roll, 0.0 if stabilised else ROLL, delta=math.radians(0.5))
        self.assertAlmostEqual(pitch, 0.0 if stabilised else PITCH, delta=math.radians(0.5))
        self.assertAlmostEqual(yaw, 0.0, delta=math.radians(0.5))
        self.assertEqual(self.rosout.said("the map is levelled"), not stabilised, self.rosout.lines()[-10:])


if __name__ == "__main__":
    rospy.init_node("test_slam_levelled")
    rostest.rosrun("wind_turbine_inspection", "slam_levelled", TestSlamLevelled)
