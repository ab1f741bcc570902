#!/usr/bin/env python3
"""The simulator as its real driver: takeoff is confirmed by the drone's own flying state, a forward
command for 1 s moves the ground truth forward (and not sideways), silence or zero makes it hover
where the driver does, and land brings it down. Runs on simulated time (/clock from the sim)."""

import math
import threading
import unittest

import numpy as np
import rospy
import rostest
from nav_msgs.msg import Odometry
from scipy.spatial.transform import Rotation
from sensor_msgs.msg import CameraInfo

from wind_turbine_inspection.drones import BodyVelocity, FlyingState
from wind_turbine_inspection.ros.drone_link import DroneLink
from wind_turbine_inspection.ros.params import drone_adapter_from_params


class TestSimTeleop(unittest.TestCase):
    def setUp(self):
        self.adapter = drone_adapter_from_params("/drone")
        self.link = DroneLink(self.adapter)
        self.lock = threading.Lock()
        self.truth = None
        self.info = None
        rospy.Subscriber("/sim/ground_truth", Odometry, self.on_truth)
        rospy.Subscriber(self.adapter.topics.camera_info, CameraInfo, self.on_info)

    def on_truth(self, msg):
        with self.lock:
            self.truth = msg

    def on_info(self, msg):
        self.info = msg

    def wait(self, predicate, sim_seconds, what):
        deadline = rospy.Time.now() + rospy.Duration(sim_seconds)
        while not rospy.is_shutdown():
            if predicate():
                return
            if rospy.Time.now() > deadline:
                self.fail(f"{what} not within {sim_seconds} simulated seconds")
            rospy.sleep(0.02)

    def pose(self):
        with self.lock:
            p = self.truth.pose.pose
        q = [p.orientation.x, p.orientation.y, p.orientation.z, p.orientation.w]
        yaw = Rotation.from_quat(q).as_euler("xyz")[2]
        return np.array([p.position.x, p.position.y, p.position.z]), yaw

    def fly(self, cmd, sim_seconds):
        end = rospy.Time.now() + rospy.Duration(sim_seconds)
        rate = rospy.Rate(self.adapter.config.command.rate_hz)
        while rospy.Time.now() < end and not rospy.is_shutdown():
            self.link.send(cmd)
            rate.sleep()

    def test_takeoff_forward_hover_land(self):
        self.wait(lambda: self.truth is not None and self.info is not None, 30, "ground truth and camera_info")
        self.assertEqual(rospy.get_param("/use_sim_time"), True)
        self.assertEqual((self.info.width, self.info.height),
                         (self.adapter.config.camera.width, self.adapter.config.camera.height))
        self.wait(lambda: self.link.flying_state is FlyingState.LANDED, 10, "the drone reports landed")
        self.wait(self.link.driver_listening, 10, "the simulator subscribes cmd_vel")

        # the takeoff topic may connect after cmd_vel did (a lone takeoff was lost in CI): send it again
        # every second until the drone is airborne, as the executive does every 3 s
        sent = [rospy.Time(0)]

        def airborne():
            if not self.link.flying_state.airborne and (rospy.Time.now() - sent[0]).to_sec() >= 1.0:
                self.link.takeoff()
                sent[0] = rospy.Time.now()
            return self.link.flying_state.airborne

        self.wait(airborne, 15, "takeoff confirmed by the flying state")
        # the autopilot flies the takeoff itself and ignores commands until it hovers (a forward second
        # sent while it still climbed moved the drone 0.04 m in CI)
        self.wait(lambda: self.link.flying_state is not FlyingState.TAKING_OFF, 15, "hovering after the takeoff")
        start, yaw = self.pose()
        self.assertGreater(start[2], 0.8, "a takeoff climbs to about 1 m")

        self.fly(BodyVelocity(vx=0.5), 1.0)
        moved, _ = self.pose()
        heading = np.array([math.cos(yaw), math.sin(yaw), 0.0])
        left = np.array([-math.sin(yaw), math.cos(yaw), 0.0])
        forward = float((moved - start) @ heading)
        sideways = float((moved - start) @ left)
        # from rest, a tilt-commanded drone needs ~1/drag seconds to reach the speed: 0.08 m for the
        # Bebop's drag of 0.5 /s, 0.4 m for tum_sim's velocity controller
        self.assertGreater(forward, 0.05, f"1 s at 0.5 m/s moved only {forward:.3f} m forward")
        self.assertLess(forward, 0.55)
        self.assertLess(abs(sideways), 0.2 * forward, f"drifted {sideways:.3f} m sideways without wind")

        self.link.hover()
        self.fly(BodyVelocity(), 4.0)  # zero: the Parrot drivers' hover mode, tum_sim's zero velocity
        with self.lock:
            speed = math.hypot(self.truth.twist.twist.linear.x, self.truth.twist.twist.linear.y)
        self.assertLess(speed, 0.1, f"still moving at {speed:.2f} m/s after 4 s of zero commands")

        self.link.land()
        self.wait(lambda: self.link.flying_state is FlyingState.LANDED, 20, "landing confirmed")
        # ground truth at 100 Hz may trail the state message by a few messages
        self.wait(lambda: self.pose()[0][2] < 0.01, 1.0, "the ground truth on the ground after landing")


if __name__ == "__main__":
    rospy.init_node("test_sim_teleop")
    rostest.rosrun("wind_turbine_inspection", "sim_teleop", TestSimTeleop)
