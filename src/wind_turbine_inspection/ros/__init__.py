"""ROS 1 glue shared by the nodes: message conversions and the drone link. The only subpackage that
imports rospy; everything it calls is in the ROS-free cores."""
