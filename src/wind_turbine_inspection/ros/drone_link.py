"""The drone's driver topics, spoken through its adapter: commands out, flying state and battery in."""

from __future__ import annotations

import threading
from typing import Callable, Optional

import rospy
from geometry_msgs.msg import Twist
from std_msgs.msg import Empty

from wind_turbine_inspection.drones import BodyVelocity, DroneAdapter, FlyingState
from wind_turbine_inspection.drones.driver_messages import message_class
from wind_turbine_inspection.ros.conversions import twist_to_msg


class DroneLink:
    """Publishers and subscribers of one drone driver. Thread-safe reads of the latest state."""

    def __init__(self, adapter: DroneAdapter, on_flying_state: Optional[Callable[[FlyingState], None]] = None):
        self.adapter = adapter
        topics, types = adapter.topics, adapter.config.message_types
        self._lock = threading.Lock()
        self._on_flying_state = on_flying_state
        self._flying_state = FlyingState.UNKNOWN
        self._flying_state_stamp: Optional[rospy.Time] = None
        self._battery: Optional[float] = None

        self._cmd_vel = rospy.Publisher(topics.cmd_vel, Twist, queue_size=1)
        self._takeoff = rospy.Publisher(topics.takeoff, Empty, queue_size=1)
        self._land = rospy.Publisher(topics.land, Empty, queue_size=1)
        self._emergency = rospy.Publisher(topics.emergency, Empty, queue_size=1)
        self._snapshot = rospy.Publisher(topics.snapshot, Empty, queue_size=1) if topics.snapshot else None

        state_type = message_class(types["flying_state"])
        self._subscribers = [rospy.Subscriber(topics.flying_state, state_type, self._on_state_msg, queue_size=10)]
        if topics.battery and topics.battery != topics.flying_state:
            battery_type = message_class(types["battery"])
            self._subscribers.append(
                rospy.Subscriber(topics.battery, battery_type, self._on_battery_msg, queue_size=10))

    # --- in ---------------------------------------------------------------------------------------

    def _on_state_msg(self, msg) -> None:
        state = self.adapter.flying_state(msg)
        with self._lock:
            changed = state is not self._flying_state
            self._flying_state = state
            self._flying_state_stamp = rospy.Time.now()
        if self.adapter.topics.battery == self.adapter.topics.flying_state:
            self._on_battery_msg(msg)
        if changed and self._on_flying_state is not None:
            self._on_flying_state(state)

    def _on_battery_msg(self, msg) -> None:
        percent = self.adapter.battery_percent(msg)
        if percent is not None:
            with self._lock:
                self._battery = percent

    @property
    def flying_state(self) -> FlyingState:
        with self._lock:
            return self._flying_state

    @property
    def flying_state_stamp(self) -> Optional[rospy.Time]:
        """When the driver last reported its state (receive time); None if it never has."""
        with self._lock:
            return self._flying_state_stamp

    @property
    def battery_percent(self) -> Optional[float]:
        with self._lock:
            return self._battery

    # --- out --------------------------------------------------------------------------------------

    def send(self, cmd: BodyVelocity, measured: Optional[BodyVelocity] = None) -> None:
        """`measured`: the body velocity now, for the tilt drivers' inner velocity loop."""
        self._cmd_vel.publish(twist_to_msg(self.adapter.command(cmd, measured)))

    def hover(self) -> None:
        self._cmd_vel.publish(twist_to_msg(self.adapter.hover()))

    def takeoff(self) -> None:
        self._takeoff.publish(Empty())

    def land(self) -> None:
        self._land.publish(Empty())

    def emergency(self) -> None:
        self._emergency.publish(Empty())

    def snapshot(self) -> bool:
        """Ask the drone for an on-board photo; False if this drone has none (save the frame instead)."""
        if self._snapshot is None:
            return False
        self._snapshot.publish(Empty())
        return True

    def driver_listening(self) -> bool:
        """True once the driver subscribes our cmd_vel (a drone that hears nothing cannot be flown)."""
        return self._cmd_vel.get_num_connections() > 0

    def close(self) -> None:
        for endpoint in (*self._subscribers, *self._publishers()):
            endpoint.unregister()

    def _publishers(self):
        return [p for p in (self._cmd_vel, self._takeoff, self._land, self._emergency, self._snapshot) if p is not None]
