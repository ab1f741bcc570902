"""Conversions between ROS messages and the cores' plain types."""

from __future__ import annotations

from geometry_msgs.msg import Twist

from wind_turbine_inspection.drones.commands import TwistCommand


def twist_to_msg(cmd: TwistCommand) -> Twist:
    msg = Twist()
    msg.linear.x, msg.linear.y, msg.linear.z = cmd.linear_x, cmd.linear_y, cmd.linear_z
    msg.angular.z = cmd.angular_z
    return msg


def twist_from_msg(msg: Twist) -> TwistCommand:
    return TwistCommand(linear_x=msg.linear.x, linear_y=msg.linear.y, linear_z=msg.linear.z, angular_z=msg.angular.z)
