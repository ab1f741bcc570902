#!/usr/bin/env python3
"""rosbag play of a simulator dataset (the fixture sim_hover_tum.bag): the camera stream arrives at
its rate with increasing stamps, every image has a camera_info of the same stamp, size and frame,
depth images copy an RGB image's header, ground truth arrives at 100 Hz, and the static camera
mount comes through latched on /tf_static."""

import json
import os
import threading
import time
import unittest

import numpy as np
import rospy
import rostest
import tf2_ros
from nav_msgs.msg import Odometry
from sensor_msgs.msg import CameraInfo, Image
from std_msgs.msg import String

from wind_turbine_inspection.msg import TurbineDetection
from wind_turbine_inspection.ros.params import drone_adapter_from_params


class TestBagReplay(unittest.TestCase):
    def test_replayed_dataset(self):
        bag = rospy.get_param("~bag")
        self.assertTrue(os.path.isfile(bag), f"fixture bag {bag} is missing: tools/make-fixtures renders it "
                                             "(make test runs it first)")
        adapter = drone_adapter_from_params("/drone")
        lock = threading.Lock()
        got = {"image": [], "info": [], "depth": [], "truth": [], "detection": [], "defects": []}

        def keep(name):
            def on_msg(msg):
                with lock:
                    got[name].append((time.monotonic(), msg))
            return on_msg

        rospy.Subscriber(adapter.topics.image, Image, keep("image"), queue_size=100)
        rospy.Subscriber(adapter.topics.camera_info, CameraInfo, keep("info"), queue_size=100)
        rospy.Subscriber("/sim/depth", Image, keep("depth"), queue_size=100)
        rospy.Subscriber("/sim/ground_truth", Odometry, keep("truth"), queue_size=1000)
        rospy.Subscriber("/sim/detection_truth", TurbineDetection, keep("detection"), queue_size=100)
        rospy.Subscriber("/sim/defects", String, keep("defects"), queue_size=100)
        buffer = tf2_ros.Buffer()
        tf2_ros.TransformListener(buffer)

        # until the camera stream stops (75 frames in 5 s; fewer reach a subscription that connected late)
        deadline = time.monotonic() + 60.0
        while time.monotonic() < deadline and len(got["image"]) < 75:
            time.sleep(0.1)
            with lock:
                if got["image"] and time.monotonic() - got["image"][-1][0] > 2.0:
                    break
        time.sleep(1.0)  # let the last ones in
        with lock:
            images = [m for _, m in got["image"]]
            infos = {m.header.stamp: m for _, m in got["info"]}
            depths = [m for _, m in got["depth"]]
            truths = [m for _, m in got["truth"]]
            detections = [m for _, m in got["detection"]]
            defects = [json.loads(m.data) for _, m in got["defects"]]

        stamps = np.array([m.header.stamp.to_sec() for m in images])
        # Frames played before this test's subscription connected (a slow start on a loaded machine)
        # are not the replay's fault; from the first frame received on, none may be missing.
        self.assertGreater(len(images), 40, f"only {len(images)} of the 75 frames arrived")
        expected = int(round((stamps[-1] - stamps[0]) * rospy.get_param("~camera_rate"))) + 1
        self.assertGreaterEqual(len(images), expected - 2, f"{expected - len(images)} frames lost mid-replay")
        self.assertGreaterEqual(stamps[-1] - stamps[0], 2.5, "the replay stopped early")
        self.assertTrue(np.all(np.diff(stamps) > 0), "image stamps do not increase")
        rate = 1.0 / np.median(np.diff(stamps))
        self.assertAlmostEqual(rate, rospy.get_param("~camera_rate"), delta=0.5)
        # the camera_info subscription may connect a frame or two after the image's: from the first info
        # received on, every image has its own
        self.assertTrue(infos, "no camera_info arrived")
        first_info = min(infos)
        early = [m for m in images if m.header.stamp < first_info]
        self.assertLessEqual(len(early), 5, f"{len(early)} images before the first camera_info")
        for image in images[len(early):]:
            info = infos.get(image.header.stamp)
            self.assertIsNotNone(info, f"no camera_info stamped {image.header.stamp.to_sec():.3f}")
            self.assertEqual((info.width, info.height), (image.width, image.height))
            self.assertEqual(info.header.frame_id, image.header.frame_id)
            self.assertEqual(image.header.frame_id, adapter.frames.camera)
            self.assertEqual((image.encoding, image.step), ("rgb8", image.width * 3))
            self.assertEqual(len(image.data), image.step * image.height)
        self.assertEqual((images[0].width, images[0].height), (640, 360))

        image_stamps = {m.header.stamp for m in images}
        # as for the images: counted over the frames received (25 depth images in the whole bag)
        depths_expected = int((stamps[-1] - stamps[0]) * rospy.get_param("~depth_rate")) + 1
        self.assertGreaterEqual(len(depths), max(10, depths_expected - 1),
                                f"{len(depths)} depth images over {stamps[-1] - stamps[0]:.1f} s of frames")
        for depth in depths:
            self.assertIn(depth.header.stamp, image_stamps, "a depth image without the RGB image of its stamp")
            self.assertEqual(depth.encoding, "32FC1")
        depth_rate = 1.0 / np.median(np.diff([m.header.stamp.to_sec() for m in depths]))
        self.assertAlmostEqual(depth_rate, rospy.get_param("~depth_rate"), delta=0.5)

        truth_rate = 1.0 / np.median(np.diff([m.header.stamp.to_sec() for m in truths]))
        self.assertAlmostEqual(truth_rate, 100.0, delta=2.0)
        self.assertEqual(truths[0].header.frame_id, "world")
        self.assertTrue(all(d.found for d in detections), "the hover view must see the whole rotor")
        # one defects message a frame, as one detection truth; neither has a stamp to pair them by, and one
        # subscription may connect a frame or two after the other (as camera_info's after the image's:
        # a fresh clone at 412290d got 73 against 74), so only the frames before the later one differ
        self.assertGreater(len(defects), 40, f"only {len(defects)} defects messages arrived")
        self.assertLessEqual(abs(len(defects) - len(detections)), 5,
                             f"{len(defects)} defects messages against {len(detections)} detection truths")
        self.assertEqual([d["kind"] for d in defects[0]], ["erosion", "crack", "lightning"])  # paper_sim's
        self.assertTrue(all({"u", "v", "visible", "pixels_across", "blade"} <= set(d) for d in defects[0]))

        mount = buffer.lookup_transform(adapter.frames.base, adapter.frames.camera, rospy.Time(0),
                                        rospy.Duration(5.0))
        q = mount.transform.rotation
        np.testing.assert_allclose([q.x, q.y, q.z, q.w], [-0.5, 0.5, -0.5, 0.5], atol=1e-6)


if __name__ == "__main__":
    rospy.init_node("test_bag_replay")
    rostest.rosrun("wind_turbine_inspection", "bag_replay", TestBagReplay)
