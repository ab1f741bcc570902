#!/usr/bin/env python3
"""The detector node on a replayed simulator dataset: every published detection carries its image's
stamp, the hub is where the bag's ground truth says, and the single-shot service answers."""

import math
import os
import threading
import time
import unittest

import numpy as np
import rospy
import rostest

from wind_turbine_inspection.msg import TurbineDetection
from wind_turbine_inspection.srv import DetectTurbine


def angle_error(a, b):
    return abs((a - b + math.pi) % (2 * math.pi) - math.pi)


class TestDetectorReplay(unittest.TestCase):
    def test_detections_match_the_ground_truth(self):
        bag = rospy.get_param("~bag")
        self.assertTrue(os.path.isfile(bag), f"fixture bag {bag} is missing (tools/make-fixtures renders it)")
        lock = threading.Lock()
        detections, truths = {}, {}

        def keep(store):
            def on_msg(msg):
                with lock:
                    store[msg.header.stamp] = msg
            return on_msg

        rospy.Subscriber("/detection/turbine", TurbineDetection, keep(detections), queue_size=100)
        rospy.Subscriber("/sim/detection_truth", TurbineDetection, keep(truths), queue_size=100)

        deadline = time.monotonic() + 60.0
        while time.monotonic() < deadline and len(detections) < 3:
            time.sleep(0.1)
        self.assertGreaterEqual(len(detections), 3, "the detector published nothing")
        rospy.wait_for_service("/detection/detect", timeout=10.0)
        answer = rospy.ServiceProxy("/detection/detect", DetectTurbine)(timeout=10.0)
        self.assertTrue(answer.success, answer.message)
        self.assertTrue(answer.detection.found)

        while time.monotonic() < deadline and len(truths) < 70:
            time.sleep(0.2)
        time.sleep(2.0)
        with lock:
            pairs = [(detections[s], truths[s]) for s in truths if s in detections]
            unmatched = [s for s in detections if s not in truths]
        self.assertFalse(unmatched, "detections with a stamp no image had")
        self.assertGreaterEqual(len(pairs), 30, f"only {len(pairs)} frames were detected and matched")
        found = [d for d, _ in pairs if d.found]
        self.assertGreaterEqual(len(found) / len(pairs), 0.95)
        hub_errors = [math.hypot(d.hub_u - t.hub_u, d.hub_v - t.hub_v) for d, t in pairs if d.found]
        self.assertLess(float(np.median(hub_errors)), 3.0, f"hub errors {np.round(hub_errors, 1)}")
        angle_errors = []
        for d, t in pairs:
            if d.found and len(d.blade_angles) == len(t.blade_angles):
                angle_errors += [min(angle_error(a, b) for b in t.blade_angles) for a in d.blade_angles]
        self.assertLess(math.degrees(float(np.median(angle_errors))), 1.0)
        self.assertEqual({d.method for d, _ in pairs}, {found[0].method})


if __name__ == "__main__":
    rospy.init_node("test_detector_replay")
    rostest.rosrun("wind_turbine_inspection", "detector_replay", TestDetectorReplay)
