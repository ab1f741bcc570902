"""The AR.Drone of tum_simulator (Gazebo): ardrone_autonomy's topic names and navdata, but cmd_vel is
a velocity (m/s, rad/s) held by the simulator's PID controller, there is no odometry, and
/ground_truth/state stands beside it for evaluation only.
"""

from wind_turbine_inspection.drones.adapter import DroneAdapter


class TumSimAdapter(DroneAdapter):
    adapter_name = "tum_sim"
