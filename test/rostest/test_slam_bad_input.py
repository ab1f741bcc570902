#!/usr/bin/env python3
"""slam_node fed bad input never stops: it waits for camera_info and says so, tracks nothing from
NaN / inf / zero depth, drops depth of another size and images of another size or encoding,
drops stamps that go back, and still initialises and publishes TF map -> base_link from good frames."""

import threading
import time
import unittest

import cv2
import numpy as np
import rospy
import rostest
import tf2_ros
from sensor_msgs.msg import CameraInfo, Image
from std_msgs.msg import String

from wind_turbine_inspection.ros.rosout_watch import RosoutWatch

WIDTH, HEIGHT = 640, 360


def textured():
    rng = np.random.default_rng(5)
    noise = rng.integers(0, 255, (HEIGHT // 4, WIDTH // 4), dtype=np.uint8)
    return cv2.resize(noise, (WIDTH, HEIGHT), interpolation=cv2.INTER_CUBIC)


def image(stamp, pixels, encoding="mono8"):
    msg = Image()
    msg.header.stamp, msg.header.frame_id = stamp, "ardrone_base_frontcam"
    msg.height, msg.width = pixels.shape[:2]
    msg.encoding, msg.is_bigendian = encoding, 0
    msg.step = pixels.shape[1] * pixels.dtype.itemsize * (pixels.shape[2] if pixels.ndim == 3 else 1)
    msg.data = np.ascontiguousarray(pixels).tobytes()
    return msg


def depth(stamp, values, encoding="32FC1"):
    return image(stamp, values, encoding)


def camera_info(stamp):
    msg = CameraInfo()
    msg.header.stamp, msg.header.frame_id = stamp, "ardrone_base_frontcam"
    msg.width, msg.height = WIDTH, HEIGHT
    msg.distortion_model = "plumb_bob"
    msg.D = [0.0] * 5
    msg.K = [374.67, 0.0, 320.5, 0.0, 374.67, 180.5, 0.0, 0.0, 1.0]
    msg.P = [374.67, 0.0, 320.5, 0.0, 0.0, 374.67, 180.5, 0.0, 0.0, 0.0, 1.0, 0.0]
    msg.R = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]
    return msg


def input_publishers(test):
    """The image, depth and camera_info publishers, once slam_node subscribes all three."""
    images = rospy.Publisher("/test/image_raw", Image, queue_size=10)
    depths = rospy.Publisher("/test/depth", Image, queue_size=10)
    infos = rospy.Publisher("/test/camera_info", CameraInfo, queue_size=10)
    deadline = time.monotonic() + 20.0
    while time.monotonic() < deadline and min(p.get_num_connections() for p in (images, depths, infos)) == 0:
        time.sleep(0.1)
    test.assertGreater(images.get_num_connections(), 0, "slam_node does not subscribe the image")
    return images, depths, infos


class TestSlamBadInput(unittest.TestCase):
    def setUp(self):
        self.lock = threading.Lock()
        self.states = []
        rospy.Subscriber("/slam/state", String, self.on_state, queue_size=100)
        self.rosout = RosoutWatch("slam")
        self.buffer = tf2_ros.Buffer(rospy.Duration(30.0))
        self.listener = tf2_ros.TransformListener(self.buffer)
        self.images, self.depths, self.infos = input_publishers(self)
        self.t = 100.0

    def on_state(self, msg):
        with self.lock:
            self.states.append(msg.data)

    def send(self, pixels, depth_values=None, encoding="mono8", depth_encoding="32FC1", stamp=None, info=True):
        stamp = rospy.Time.from_sec(self.t) if stamp is None else stamp
        self.t = max(self.t, stamp.to_sec()) + 1.0 / 15.0
        if info:
            self.infos.publish(camera_info(stamp))
        if depth_values is not None:
            self.depths.publish(depth(stamp, depth_values, depth_encoding))
            time.sleep(0.01)
        self.images.publish(image(stamp, pixels, encoding))
        time.sleep(1.0 / 15.0)
        return stamp

    def state(self):
        with self.lock:
            return self.states[-1] if self.states else None

    def test_bad_input_then_good_frames(self):
        tex = textured()
        # 1. images without camera_info: it waits and says so, and publishes its state
        for _ in range(5):
            self.send(tex, np.full((HEIGHT, WIDTH), 5.0, np.float32), info=False)
        self.assertTrue(self.rosout.said("waiting for camera_info"), self.rosout.lines()[-5:])
        deadline = time.monotonic() + 3.0
        while time.monotonic() < deadline and self.state() is None:
            time.sleep(0.1)
        self.assertEqual(self.state(), "NOT_INITIALISED")

        # 2. depth that is all NaN, inf, zero or negative: no map
        for bad in (np.nan, np.inf, 0.0, -3.0):
            for _ in range(3):
                self.send(tex, np.full((HEIGHT, WIDTH), bad, np.float32))
        time.sleep(0.5)
        self.assertEqual(self.state(), "NOT_INITIALISED")

        # 3. depth of another size, in another encoding; images of another size and encoding
        self.send(tex, np.full((HEIGHT // 2, WIDTH // 2), 5.0, np.float32))
        self.assertTrue(self.rosout.said("tracked without depth"), self.rosout.lines()[-5:])
        self.send(tex, np.full((HEIGHT, WIDTH, 3), 5, np.uint8), depth_encoding="rgb8")
        self.send(cv2.resize(tex, (WIDTH // 2, HEIGHT // 2)), np.full((HEIGHT // 2, WIDTH // 2), 5.0, np.float32))
        self.assertTrue(self.rosout.said("dropped"), self.rosout.lines()[-5:])
        self.send(np.zeros((HEIGHT, WIDTH), np.float32), np.full((HEIGHT, WIDTH), 5.0, np.float32), encoding="32FC1")
        stamp = rospy.Time.from_sec(self.t)  # a depth message whose data is shorter than its header says
        broken = depth(stamp, np.full((HEIGHT, WIDTH), 5.0, np.float32))
        broken.data = broken.data[: WIDTH * 4 * 10]
        self.infos.publish(camera_info(stamp))
        self.depths.publish(broken)
        time.sleep(0.01)
        self.send(tex, stamp=stamp, info=False)
        time.sleep(0.5)
        self.assertEqual(self.state(), "NOT_INITIALISED")

        # 4. good frames (a textured wall 5 m away): it initialises and publishes TF map -> base_link
        good = np.full((HEIGHT, WIDTH), 5.0, np.float32)
        good[:20] = np.nan  # a few invalid readings are fine
        for _ in range(10):
            last = self.send(tex, good)
        deadline = time.monotonic() + 5.0
        while time.monotonic() < deadline and self.state() != "OK":
            time.sleep(0.1)
        self.assertEqual(self.state(), "OK", self.rosout.lines()[-10:])
        t = self.buffer.lookup_transform("map", "base_link", last, rospy.Duration(3.0))
        self.assertLess(abs(t.transform.translation.x) + abs(t.transform.translation.y), 0.05)

        # 5. stamps going back a little: dropped with a warning, tracking goes on
        for back in (0.5, 0.3):
            self.send(tex, good, stamp=rospy.Time.from_sec(last.to_sec() - back))
        self.assertTrue(self.rosout.said("is not after"), self.rosout.lines()[-5:])
        for _ in range(5):
            self.send(tex, good)
        time.sleep(0.5)
        self.assertEqual(self.state(), "OK")

        # 6. a stamp far back (a bag restarted): it starts again rather than refusing every frame
        self.t = 10.0
        for _ in range(8):
            self.send(tex, good)
        self.assertTrue(self.rosout.said("jumped back"), self.rosout.lines()[-5:])
        deadline = time.monotonic() + 5.0
        while time.monotonic() < deadline and self.state() != "OK":
            time.sleep(0.1)
        self.assertEqual(self.state(), "OK")
        # still alive: the state keeps coming
        with self.lock:
            before = len(self.states)
        time.sleep(1.5)
        with self.lock:
            self.assertGreater(len(self.states), before)


if __name__ == "__main__":
    rospy.init_node("test_slam_bad_input")
    rostest.rosrun("wind_turbine_inspection", "slam_bad_input", TestSlamBadInput)
