#!/usr/bin/env python3
"""inspection.launch drone:=bebop2 record:=true config:=override.yaml on a real master: the drone
parameters load as the Bebop 2 adapter with the override applied, the whole stack is up with the
SLAM (never the ground-truth localiser), and the recorder writes a bag of the mission topics into
output_dir."""

import glob
import os
import time
import unittest

import rospy
import rostest
from geometry_msgs.msg import Twist

from wind_turbine_inspection.drones import load_adapter
from wind_turbine_inspection.ros.params import drone_adapter_from_params


class TestInspectionLaunch(unittest.TestCase):
    def test_drone_parameters_are_the_bebop2_file_with_the_override(self):
        adapter = drone_adapter_from_params("/drone")
        reference = load_adapter("bebop2")
        self.assertEqual(adapter.name, "bebop2")
        self.assertEqual(adapter.topics, reference.topics)
        self.assertEqual(adapter.config.flying_state, reference.config.flying_state)
        self.assertEqual(adapter.config.camera, reference.config.camera)
        self.assertEqual(adapter.config.command.rate_hz, 25.0)  # override.yaml
        self.assertEqual(reference.config.command.rate_hz, 20.0)  # the file's own value
        self.assertEqual(rospy.get_param("/inspection/drone"), "bebop2")

    def test_the_product_stack_is_up_with_slam_for_localisation(self):
        import rosnode

        wanted = {"/detector", "/planner", "/mission", "/slam", "/synthetic_depth"}
        deadline = time.monotonic() + 30.0
        missing = wanted
        while time.monotonic() < deadline and missing:
            missing = wanted - set(rosnode.get_node_names())
            time.sleep(0.5)
        self.assertFalse(missing, f"inspection.launch did not start {sorted(missing)}")
        self.assertNotIn("/truth_localiser", rosnode.get_node_names(), "ground truth must never localise a real drone")

    def test_recorder_writes_a_bag_of_the_mission_topics(self):
        output_dir = rospy.get_param("~output_dir")
        pub = rospy.Publisher("/bebop/cmd_vel", Twist, queue_size=10)
        # rosbag record --regex looks for new topics every few seconds
        deadline = time.monotonic() + 30.0
        while time.monotonic() < deadline and pub.get_num_connections() == 0:
            time.sleep(0.1)
        self.assertGreater(pub.get_num_connections(), 0, "the recorder never subscribed /bebop/cmd_vel")
        bags = []
        while time.monotonic() < deadline and not bags:
            pub.publish(Twist())
            time.sleep(0.1)
            bags = [b for b in glob.glob(os.path.join(output_dir, "mission_*.bag*")) if os.path.getsize(b) > 0]
        self.assertTrue(bags, f"no mission bag appeared in {output_dir}")


if __name__ == "__main__":
    rospy.init_node("test_inspection_launch")
    rostest.rosrun("wind_turbine_inspection", "inspection_launch", TestInspectionLaunch)
