"""Parrot Bebop 2 through bebop_autonomy.

What is behaviour rather than data: the driver only forwards a Twist that differs from the previous
one, and hovers after ~cmd_vel_timeout (0.2 s) without a new message, so the flight code must keep
publishing at `command.rate_hz` even when the command does not change; the Bebop hovers (holds
position on its optical flow) on an all-zero Twist; and a photo is one std_msgs/Empty on snapshot.
"""

from wind_turbine_inspection.drones.adapter import DroneAdapter


class Bebop2Adapter(DroneAdapter):
    adapter_name = "bebop2"
