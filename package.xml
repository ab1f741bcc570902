<?xml version="1.0"?>
<package format="3">
  <name>wind_turbine_inspection</name>
  <version>0.1.0</version>
  <description>
    Autonomous, GPS-free wind turbine inspection with a small quadrotor: metric visual SLAM from
    one camera with synthetic depth, hub and blade detection from one image, a back-projected
    inspection plan, and a waypoint state machine that photographs every blade. Speaks the
    Parrot Bebop 2 (bebop_autonomy) and AR.Drone 2 (ardrone_autonomy) conventions and ships a
    built-in simulator.
  </description>
  <maintainer email="engineering@wind-turbine-inspection.example">wind_turbine_inspection engineering</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>
  <buildtool_depend condition="$ROS_PYTHON_VERSION == 3">python3-setuptools</buildtool_depend>

  <build_depend>message_generation</build_depend>
  <build_depend>eigen</build_depend>
  <build_depend>libopencv-dev</build_depend>
  <build_depend>libceres-dev</build_depend>
  <build_depend>pybind11-dev</build_depend>
  <build_depend>python3-dev</build_depend>

  <depend>std_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>sensor_msgs</depend>
  <depend>nav_msgs</depend>
  <depend>visualization_msgs</depend>
  <depend>std_srvs</depend>
  <depend>rosbag</depend>
  <depend>cv_bridge</depend>
  <depend>tf2_msgs</depend>
  <depend>roscpp</depend>
  <depend>tf2_ros</depend>

  <exec_depend>message_runtime</exec_depend>
  <exec_depend>rospy</exec_depend>
  <exec_depend>genpy</exec_depend>
  <exec_depend>rviz</exec_depend>
  <exec_depend>libopencv-dev</exec_depend>
  <exec_depend>libceres-dev</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>

  <test_depend>rostest</test_depend>
  <test_depend>rosunit</test_depend>
  <test_depend>python3-pytest</test_depend>
  <test_depend>xvfb</test_depend>
  <test_depend>imagemagick</test_depend>

  <export/>
</package>
