#!/usr/bin/env python3
"""synthetic_depth_node fed bad input never stops: it waits for camera_info and says so, drops
images it cannot read or of another size than camera_info, keeps its camera when a camera_info is
unusable, and publishes the ground plane as 32FC1 with exactly the image's header from good images;
once the SLAM says it has a map, the scene mode (without an altimeter) gives NaN images."""

import threading
import time
import unittest

import numpy as np
import rospy
import rostest
from sensor_msgs.msg import CameraInfo, Image
from std_msgs.msg import String

from wind_turbine_inspection.ros.rosout_watch import RosoutWatch

WIDTH, HEIGHT, F, CX, CY = 640, 360, 374.67, 320.5, 180.5


def image(stamp, pixels, encoding="rgb8", frame="ardrone_base_frontcam"):
    msg = Image()
    msg.header.stamp, msg.header.frame_id = stamp, frame
    msg.height, msg.width = pixels.shape[:2]
    msg.encoding, msg.is_bigendian = encoding, 0
    msg.step = pixels.shape[1] * pixels.dtype.itemsize * (pixels.shape[2] if pixels.ndim == 3 else 1)
    msg.data = np.ascontiguousarray(pixels).tobytes()
    return msg


def camera_info(stamp, fx=F):
    msg = CameraInfo()
    msg.header.stamp, msg.header.frame_id = stamp, "ardrone_base_frontcam"
    msg.width, msg.height = WIDTH, HEIGHT
    msg.distortion_model = "plumb_bob"
    msg.D = [0.0] * 5
    msg.K = [fx, 0.0, CX, 0.0, F, CY, 0.0, 0.0, 1.0]
    msg.P = [fx, 0.0, CX, 0.0, 0.0, F, CY, 0.0, 0.0, 0.0, 1.0, 0.0]
    msg.R = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]
    return msg


class TestSyntheticDepthBadInput(unittest.TestCase):
    def setUp(self):
        self.lock = threading.Lock()
        self.depths = []
        rospy.Subscriber("/test/depth", Image, self.on_depth, queue_size=50, buff_size=2 ** 26)
        self.rosout = RosoutWatch("synthetic_depth")
        self.images = rospy.Publisher("/test/image_raw", Image, queue_size=10)
        self.infos = rospy.Publisher("/test/camera_info", CameraInfo, queue_size=10, latch=True)
        self.state = rospy.Publisher("/slam/state", String, queue_size=2, latch=True)
        deadline = time.monotonic() + 20.0
        while time.monotonic() < deadline and (self.images.get_num_connections() == 0
                                               or self.infos.get_num_connections() == 0
                                               or self.state.get_num_connections() == 0):
            time.sleep(0.1)
        self.assertGreater(self.images.get_num_connections(), 0, "synthetic_depth_node does not subscribe the image")
        self.t = 100.0
        self.rgb = np.zeros((HEIGHT, WIDTH, 3), np.uint8)
        self.rgb[:] = (60, 130, 50)  # grass (a flat grey would be white structure: no ground depth there)

    def on_depth(self, msg):
        with self.lock:
            self.depths.append(msg)

    def send(self, msg):
        self.images.publish(msg)
        time.sleep(0.1)

    def stamp(self):
        self.t += 0.1
        return rospy.Time.from_sec(self.t)

    def depth_count(self):
        time.sleep(0.5)
        with self.lock:
            return len(self.depths)

    def test_bad_input_then_good_images(self):
        # 1. images before camera_info: no depth, and it says why
        for _ in range(3):
            self.send(image(self.stamp(), self.rgb))
        self.assertTrue(self.rosout.said("waiting for camera_info"))
        self.assertEqual(self.depth_count(), 0)

        # 2. camera_info, then images it cannot read or that do not fit the camera: dropped, warned
        self.infos.publish(camera_info(self.stamp()))
        time.sleep(0.5)
        self.send(image(self.stamp(), np.zeros((HEIGHT, WIDTH), np.float32), encoding="32FC1"))
        self.assertTrue(self.rosout.said("unsupported image encoding"))
        truncated = image(self.stamp(), self.rgb)
        truncated.data = truncated.data[: len(truncated.data) // 2]
        self.send(truncated)
        self.assertTrue(self.rosout.said("cannot hold"))
        self.send(image(self.stamp(), np.zeros((240, 320, 3), np.uint8)))
        self.assertTrue(self.rosout.said("skipped"))
        self.assertEqual(self.depth_count(), 0)

        # 3. a good image: the ground plane below the horizon, nothing above, the image's header
        good = image(self.stamp(), self.rgb, frame="ardrone_base_frontcam")
        self.send(good)
        deadline = time.monotonic() + 5.0
        while time.monotonic() < deadline and not self.depths:
            time.sleep(0.05)
        with self.lock:
            self.assertEqual(len(self.depths), 1, "one depth image for one good image")
            d = self.depths[0]
        self.assertEqual((d.header.stamp, d.header.frame_id), (good.header.stamp, good.header.frame_id))
        self.assertEqual((d.encoding, d.width, d.height, d.step), ("32FC1", WIDTH, HEIGHT, WIDTH * 4))
        depth = np.frombuffer(d.data, np.float32).reshape(HEIGHT, WIDTH)
        self.assertTrue(np.all(np.isnan(depth[: int(CY)])), "depth above the horizon")
        height = 1.0 + rospy.get_param("/drone/frames/camera_mount_xyz")[2]  # takeoff height + the mount
        v = 300
        self.assertAlmostEqual(float(depth[v, 320]), height * F / (v - CY), delta=0.01)

        # 4. an unusable camera_info (fx 0): warned, the last good camera is kept
        self.infos.publish(camera_info(self.stamp(), fx=0.0))
        self.assertTrue(self.rosout.said("unusable camera_info"))
        before = self.depth_count()
        self.send(image(self.stamp(), self.rgb))
        self.assertEqual(self.depth_count(), before + 1)

        # 5. the SLAM has a map: scene mode without an altimeter gives images without depth
        self.state.publish(String(data="OK"))
        self.assertTrue(self.rosout.said("initialised"))
        last = image(self.stamp(), self.rgb)
        self.send(last)
        deadline = time.monotonic() + 5.0
        while time.monotonic() < deadline:
            with self.lock:
                if self.depths[-1].header.stamp == last.header.stamp:
                    break
            time.sleep(0.05)
        with self.lock:
            d = self.depths[-1]
        self.assertEqual(d.header.stamp, last.header.stamp)
        self.assertTrue(np.all(np.isnan(np.frombuffer(d.data, np.float32))))


if __name__ == "__main__":
    rospy.init_node("test_synthetic_depth_bad_input")
    rostest.rosrun("wind_turbine_inspection", "synthetic_depth_bad_input", TestSyntheticDepthBadInput)
