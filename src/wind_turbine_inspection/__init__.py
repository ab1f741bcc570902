"""wind_turbine_inspection: autonomous GPS-free wind turbine inspection with a small quadrotor.

The subpackages are ROS-free cores (plain functions and small classes over numpy / OpenCV) that
the unit tests call directly; only `wind_turbine_inspection.ros` imports rospy, and the thin
nodes in `nodes/` translate messages and parameters into calls of the cores.
"""

PACKAGE_NAME = "wind_turbine_inspection"
