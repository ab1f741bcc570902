"""Parrot AR.Drone 2.0 through ardrone_autonomy.

What is behaviour rather than data: the driver has no cmd_vel timeout (it flies the last command
until a new one comes), so a node stopping must send the hover first; an all-zero Twist (angular.x/y
included) puts the drone into its own position hold, which is what `hover()` sends, while any other
Twist is a tilt command; there is no on-board photo, so the stream frame is saved instead.
"""

from wind_turbine_inspection.drones.adapter import DroneAdapter


class ArDrone2Adapter(DroneAdapter):
    adapter_name = "ardrone2"
