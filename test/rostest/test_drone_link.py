#!/usr/bin/env python3
"""DroneLink on a real ROS master, for each drone: our commands reach the driver's topics the way the
driver reads them, and the driver's state messages (built from our copies of bebop_msgs and
ardrone_autonomy, with the drivers' md5) arrive and decode."""

import threading
import time
import unittest

import rospy
import rostest
from geometry_msgs.msg import Twist
from std_msgs.msg import Empty

from wind_turbine_inspection.drones import BodyVelocity, FlyingState, load_adapter
from wind_turbine_inspection.drones.driver_messages import message_class
from wind_turbine_inspection.ros.drone_link import DroneLink


def wait_for(predicate, timeout=10.0, what="condition"):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline and not rospy.is_shutdown():
        if predicate():
            return
        time.sleep(0.02)
    raise AssertionError(f"timed out after {timeout} s waiting for {what}")


class FakeDriver:
    """The driver's side of the topics: records what it is sent, publishes what a driver publishes."""

    def __init__(self, adapter):
        self.adapter = adapter
        topics, types = adapter.topics, adapter.config.message_types
        self.lock = threading.Lock()
        self.received = {"cmd_vel": [], "takeoff": 0, "land": 0, "emergency": 0, "snapshot": 0}
        self.subs = [rospy.Subscriber(topics.cmd_vel, Twist, self._on_twist)]
        for name in ("takeoff", "land", "emergency", "snapshot"):
            topic = getattr(topics, name)
            if topic:
                self.subs.append(rospy.Subscriber(topic, Empty, self._counter(name)))
        self.state_type = message_class(types["flying_state"])
        self.state_pub = rospy.Publisher(topics.flying_state, self.state_type, queue_size=10, latch=True)
        self.battery_pub = None
        if topics.battery and topics.battery != topics.flying_state:
            self.battery_type = message_class(types["battery"])
            self.battery_pub = rospy.Publisher(topics.battery, self.battery_type, queue_size=10, latch=True)

    def _on_twist(self, msg):
        with self.lock:
            self.received["cmd_vel"].append(msg)

    def _counter(self, name):
        def on_msg(_msg):
            with self.lock:
                self.received[name] += 1
        return on_msg

    def count(self, name):
        with self.lock:
            value = self.received[name]
            return len(value) if isinstance(value, list) else value

    def publish_state(self, state, battery):
        decoding = self.adapter.config.flying_state
        msg = self.state_type()
        msg.header.stamp = rospy.Time.now()
        setattr(msg, decoding.field, self.adapter.flying_state_code(state))
        if self.battery_pub is None:
            setattr(msg, decoding.battery_field, battery)
        else:
            battery_msg = self.battery_type()
            setattr(battery_msg, decoding.battery_field, battery)
            self.battery_pub.publish(battery_msg)
        self.state_pub.publish(msg)

    def close(self):
        for sub in self.subs:
            sub.unregister()
        self.state_pub.unregister()
        if self.battery_pub:
            self.battery_pub.unregister()


class TestDroneLink(unittest.TestCase):
    def exercise(self, name):
        adapter = load_adapter(name)
        driver = FakeDriver(adapter)
        seen_states = []
        link = DroneLink(adapter, on_flying_state=seen_states.append)
        try:
            wait_for(lambda: driver.state_pub.get_num_connections() > 0, what=f"{name}: link subscribes the state")
            wait_for(link.driver_listening, what=f"{name}: driver subscribes cmd_vel")
            wait_for(lambda: all(p.get_num_connections() > 0 for p in link._publishers()),
                     what=f"{name}: driver subscribes takeoff, land, emergency (and snapshot)")

            # the state message type matches the driver's exactly, or the connection above never forms
            expected_type = message_class(adapter.config.message_types["flying_state"])
            self.assertEqual(driver.state_type._md5sum, expected_type._md5sum)
            for state in (FlyingState.LANDED, FlyingState.TAKING_OFF, FlyingState.FLYING, FlyingState.LANDING):
                driver.publish_state(state, battery=57)
                wait_for(lambda s=state: link.flying_state is s, what=f"{name}: link decodes {state.name}")
                self.assertIsNotNone(link.flying_state_stamp)
            wait_for(lambda: link.battery_percent == 57, what=f"{name}: battery 57 %")
            self.assertEqual(seen_states[-1], FlyingState.LANDING)

            request = BodyVelocity(vx=0.6, vy=-0.3, vz=0.25, yaw_rate=0.5)
            link.send(request)
            wait_for(lambda: driver.count("cmd_vel") >= 1, what=f"{name}: cmd_vel arrives")
            twist = driver.received["cmd_vel"][-1]
            expected = adapter.command(request)
            self.assertAlmostEqual(twist.linear.x, expected.linear_x)
            self.assertAlmostEqual(twist.linear.y, expected.linear_y)
            self.assertAlmostEqual(twist.linear.z, expected.linear_z)
            self.assertAlmostEqual(twist.angular.z, expected.angular_z)
            # REP-103 signs on the wire for every driver: forward +x, right = -y, up +z, CCW +yaw
            self.assertGreater(twist.linear.x, 0.0)
            self.assertLess(twist.linear.y, 0.0)
            self.assertGreater(twist.linear.z, 0.0)
            self.assertGreater(twist.angular.z, 0.0)
            self.assertEqual((twist.angular.x, twist.angular.y), (0.0, 0.0))

            link.hover()
            wait_for(lambda: driver.count("cmd_vel") >= 2, what=f"{name}: hover arrives")
            hover = driver.received["cmd_vel"][-1]
            self.assertEqual([hover.linear.x, hover.linear.y, hover.linear.z, hover.angular.z], [0.0] * 4)

            for action in ("takeoff", "land", "emergency"):
                getattr(link, action)()
                wait_for(lambda a=action: driver.count(a) == 1, what=f"{name}: {action} arrives")
            took = link.snapshot()
            self.assertEqual(took, adapter.topics.snapshot is not None)
            if took:
                wait_for(lambda: driver.count("snapshot") == 1, what=f"{name}: snapshot arrives")
        finally:
            link.close()
            driver.close()

    def test_bebop2(self):
        self.exercise("bebop2")

    def test_ardrone2(self):
        self.exercise("ardrone2")

    def test_tum_sim(self):
        self.exercise("tum_sim")


if __name__ == "__main__":
    rospy.init_node("test_drone_link")
    rostest.rosrun("wind_turbine_inspection", "drone_link", TestDroneLink)
