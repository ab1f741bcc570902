#!/usr/bin/env python3
"""Malformed images never crash the detector node: it logs, publishes nothing for them, stays up,
and answers the next good image (NaN-free, found False on an empty sky; any encoding it supports)."""

import math
import threading
import time
import unittest

import numpy as np
import rospy
import rostest
from sensor_msgs.msg import Image

from wind_turbine_inspection.msg import TurbineDetection
from wind_turbine_inspection.srv import DetectTurbine


def image(width, height, encoding, channels, step=None, data=None, value=200):
    step = width * channels if step is None else step
    if data is None:
        data = bytes([value]) * (step * height)
    msg = Image(height=height, width=width, encoding=encoding, step=step, data=data)
    msg.header.stamp = rospy.Time.now()
    msg.header.frame_id = "camera_optical"
    return msg


class TestDetectorBadInput(unittest.TestCase):
    def test_bad_images_are_refused_and_good_ones_answered(self):
        lock = threading.Lock()
        received = []

        def on_detection(msg):
            with lock:
                received.append(msg)

        rospy.Subscriber("/detection/turbine", TurbineDetection, on_detection)
        pub = rospy.Publisher("/bebop/image_raw", Image, queue_size=10)
        deadline = time.monotonic() + 20
        while pub.get_num_connections() == 0 and time.monotonic() < deadline:
            time.sleep(0.05)
        self.assertGreater(pub.get_num_connections(), 0, "the detector never subscribed the camera")
        rospy.wait_for_service("/detection/detect", timeout=20)

        bad = [image(64, 48, "32FC1", 4), image(64, 48, "rgb8", 3, step=100),
               image(0, 0, "rgb8", 3, data=b""), image(64, 48, "rgb8", 3, data=b"\x00" * 10),
               image(64, 48, "yuv422", 2)]
        for msg in bad:
            pub.publish(msg)
            time.sleep(0.2)
        time.sleep(1.0)
        with lock:
            self.assertEqual(received, [], "malformed images produced detections")

        detect = rospy.ServiceProxy("/detection/detect", DetectTurbine)
        for encoding, channels in (("rgb8", 3), ("bgr8", 3), ("mono8", 1), ("bgra8", 4)):
            answer = [None]

            def ask(slot=answer):
                slot[0] = detect(timeout=5.0)

            thread = threading.Thread(target=ask)
            thread.start()
            time.sleep(0.3)
            pub.publish(image(320, 240, encoding, channels, value=190))  # a uniform, empty sky
            thread.join(10)
            self.assertIsNotNone(answer[0], f"no answer for a {encoding} image")
            self.assertFalse(answer[0].success)
            d = answer[0].detection
            self.assertFalse(d.found, encoding)
            self.assertTrue(all(math.isfinite(v) for v in (d.hub_u, d.hub_v, d.confidence)), encoding)
            self.assertEqual((d.image_width, d.image_height), (320, 240))
        with lock:
            self.assertTrue(received and all(not m.found for m in received))
            self.assertTrue(np.all([math.isfinite(m.confidence) for m in received]))


if __name__ == "__main__":
    rospy.init_node("test_detector_bad_input")
    rostest.rosrun("wind_turbine_inspection", "detector_bad_input", TestDetectorBadInput)
