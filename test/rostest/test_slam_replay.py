#!/usr/bin/env python3
"""synthetic_depth_node + slam_node on a replayed simulator dataset: the SLAM initialises, stays OK,
publishes TF map -> odom (the Bebop's driver publishes odom -> base_link), the pose, the path and the
map points, its pose is within a bound of the bag's ground truth, and the services answer."""

import os
import threading
import time
import unittest

import numpy as np
import rospy
import rostest
import tf2_ros
from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import Odometry, Path
from sensor_msgs.msg import Image, PointCloud2
from std_msgs.msg import String
from std_srvs.srv import Trigger

from wind_turbine_inspection.evaluation.slam_scoring import Poses, score_trajectory

ATE_BOUND_M = 0.05  # measured 0.020 m live (evaluate_slam offline: 0.019 m); 2.5x margin for dropped frames


class TestSlamReplay(unittest.TestCase):
    def test_tf_pose_and_accuracy(self):
        bag = rospy.get_param("~bag")
        self.assertTrue(os.path.isfile(bag), f"fixture bag {bag} is missing (tools/make-fixtures renders it)")
        lock = threading.Lock()
        poses, truth, states, paths, clouds = [], [], [], [], []
        image_headers, depth_headers, depth_formats = {}, [], set()

        def on_pose(msg):
            with lock:
                poses.append(msg)

        def on_truth(msg):
            with lock:
                truth.append(msg)

        def on_state(msg):
            with lock:
                if not states or states[-1] != msg.data:
                    states.append(msg.data)

        def on_image(msg):
            with lock:
                image_headers[msg.header.stamp.to_nsec()] = msg.header.frame_id

        def on_depth(msg):
            with lock:
                depth_headers.append((msg.header.stamp.to_nsec(), msg.header.frame_id))
                depth_formats.add((msg.encoding, msg.width, msg.height, msg.step, len(msg.data)))

        buffer = tf2_ros.Buffer(rospy.Duration(60.0))
        tf2_ros.TransformListener(buffer)
        rospy.Subscriber("/bebop/image_raw", Image, on_image, queue_size=50, buff_size=2 ** 26)
        rospy.Subscriber("/depth/image", Image, on_depth, queue_size=50, buff_size=2 ** 26)
        rospy.Subscriber("/slam/pose", PoseStamped, on_pose, queue_size=200)
        rospy.Subscriber("/sim/ground_truth", Odometry, on_truth, queue_size=2000)
        rospy.Subscriber("/slam/state", String, on_state, queue_size=50)
        rospy.Subscriber("/slam/path", Path, lambda m: paths.append(len(m.poses)), queue_size=5)
        rospy.Subscriber("/slam/map_points", PointCloud2, lambda m: clouds.append(m.width * m.height), queue_size=5)

        # the bag plays 12 s at half speed after 4 s; wait until the ground truth stops
        deadline = time.monotonic() + 75.0
        last_count, quiet_since = -1, time.monotonic()
        while time.monotonic() < deadline:
            time.sleep(0.5)
            with lock:
                count = len(truth)
            if count != last_count:
                last_count, quiet_since = count, time.monotonic()
            elif count > 100 and time.monotonic() - quiet_since > 3.0:
                break
        with lock:
            poses_copy, truth_copy, states_copy = list(poses), list(truth), list(states)
        self.assertGreater(len(truth_copy), 1000, "the bag did not play")
        self.assertIn("OK", states_copy, f"the SLAM never tracked: states {states_copy}")
        self.assertNotIn("LOST", states_copy, f"states {states_copy}")
        # the state is latched: a test that connects after the SLAM initialised sees OK first (a slow
        # start on a loaded machine); NOT_INITIALISED before any pose is checked after the reset below
        self.assertIn(states_copy[0], ("NOT_INITIALISED", "OK"))
        self.assertGreater(len(poses_copy), 60, f"only {len(poses_copy)} poses of about 110 frames")

        # synthetic_depth_node: 32FC1 of the image's size with the image's stamp and frame, for most images
        with lock:
            images, depths, formats = dict(image_headers), list(depth_headers), set(depth_formats)
        self.assertEqual(formats, {("32FC1", 856, 480, 856 * 4, 856 * 480 * 4)})
        # counted from the node's first depth on (a loaded machine may start the Python node after the
        # bag's first images), which must come in the bag's first quarter
        first = min(stamp for stamp, _ in depths)
        since_first = [stamp for stamp in images if stamp >= first]
        rospy.loginfo(f"test_slam_replay: {len(depths)} depth images for {len(since_first)} images since the "
                      f"first depth ({len(images)} in all)")
        self.assertGreater(len(since_first), 0.75 * len(images), "the first depth image came late")
        self.assertGreater(len(depths), 0.9 * len(since_first), f"{len(depths)} depth images for "
                                                                f"{len(since_first)} images since the first")
        for stamp, frame_id in depths:  # (seq is the publisher's own counter in ROS 1)
            self.assertIn(stamp, images, "a depth image whose stamp is no image's")
            self.assertEqual(images[stamp], frame_id, "the depth header's frame differs from the image's")

        # TF: map -> odom (slam_node) -> base_link (the driver's odometry in the bag) at a pose's stamp
        stamp = poses_copy[len(poses_copy) // 2].header.stamp
        self.assertTrue(buffer.can_transform("map", "odom", rospy.Time(0)), "no TF map -> odom")
        t = buffer.lookup_transform("map", "base_link", rospy.Time(0))
        self.assertEqual(t.header.frame_id, "map")
        mid = buffer.lookup_transform("map", "base_link", stamp, rospy.Duration(1.0))
        p = poses_copy[len(poses_copy) // 2].pose.position
        gap = np.linalg.norm([mid.transform.translation.x - p.x, mid.transform.translation.y - p.y,
                              mid.transform.translation.z - p.z])
        self.assertLess(gap, 0.05, "TF map -> base_link disagrees with /slam/pose")

        # accuracy against the ground truth (SE(3)-aligned; a climb is a line: aligned at the first pose)
        estimate = Poses.from_unsorted([m.header.stamp.to_sec() for m in poses_copy],
                                       [(m.pose.position.x, m.pose.position.y, m.pose.position.z) for m in poses_copy],
                                       [(m.pose.orientation.x, m.pose.orientation.y, m.pose.orientation.z,
                                         m.pose.orientation.w) for m in poses_copy])
        reference = Poses.from_unsorted([m.header.stamp.to_sec() for m in truth_copy],
                                        [(m.pose.pose.position.x, m.pose.pose.position.y, m.pose.pose.position.z)
                                         for m in truth_copy],
                                        [(m.pose.pose.orientation.x, m.pose.pose.orientation.y,
                                          m.pose.pose.orientation.z, m.pose.pose.orientation.w) for m in truth_copy])
        figures = score_trajectory(estimate, reference).figures
        rospy.loginfo(f"test_slam_replay: {len(poses_copy)} poses, ATE {figures['ate_se3_m']['rmse']:.4f} m, "
                      f"scale {figures['scale']:.4f} ({figures['alignment']})")
        self.assertLess(figures["ate_se3_m"]["rmse"], ATE_BOUND_M, figures)
        self.assertLess(figures["scale_error"], 0.05, figures)
        climbed = reference.xyz[:, 2].max() - reference.xyz[:, 2].min()
        self.assertGreater(climbed, 3.0)  # the bag is the climb from 1 m to the hub's height

        # the path and the map points (1 Hz)
        time.sleep(1.5)
        self.assertTrue(paths and paths[-1] > 50, f"path lengths {paths[-3:]}")
        self.assertTrue(clouds and clouds[-1] > 200, f"map point counts {clouds[-3:]}")

        # services: save the trajectory, then reset
        rospy.wait_for_service("/slam/save_trajectory", timeout=5.0)
        saved = rospy.ServiceProxy("/slam/save_trajectory", Trigger)()
        self.assertTrue(saved.success, saved.message)
        try:
            with open(saved.message, encoding="utf-8") as stream:
                lines = [line.split() for line in stream if line.strip()]
            self.assertGreater(len(lines), 60)
            self.assertTrue(all(len(line) == 8 for line in lines))
        finally:
            os.remove(saved.message)
        # the bag may still be playing: the SLAM re-initialises on the next frame, so watch the
        # state stream for the reset's NOT_INITIALISED rather than reading the latest (latched) state
        states_after_reset = []
        state_sub = rospy.Subscriber("/slam/state", String, lambda m: states_after_reset.append(m.data))
        time.sleep(0.5)  # the latched state arrives first
        del states_after_reset[:]
        reset = rospy.ServiceProxy("/slam/reset", Trigger)()
        self.assertTrue(reset.success, reset.message)
        deadline = time.time() + 5.0
        while "NOT_INITIALISED" not in states_after_reset and time.time() < deadline:
            time.sleep(0.05)
        state_sub.unregister()
        self.assertIn("NOT_INITIALISED", states_after_reset, f"states after the reset: {states_after_reset}")


if __name__ == "__main__":
    rospy.init_node("test_slam_replay")
    rostest.rosrun("wind_turbine_inspection", "slam_replay", TestSlamReplay)
