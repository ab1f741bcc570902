# Parrot AR.Drone 2.0 through ardrone_autonomy (github.com/AutonomyLab/ardrone_autonomy).
# Start the driver with: roslaunch ardrone_autonomy ardrone.launch
# (its sample launch file sets euler_angle_max 0.21, control_vz_max 700, control_yaw 1.75: the values below).
name: ardrone2
driver: ardrone_autonomy
adapter: ardrone2

topics:
  takeoff: /ardrone/takeoff
  land: /ardrone/land
  emergency: /ardrone/reset           # toggles the emergency state
  cmd_vel: /cmd_vel
  image: /ardrone/front/image_raw
  camera_info: /ardrone/front/camera_info
  flying_state: /ardrone/navdata
  battery: /ardrone/navdata
  odometry: /ardrone/odometry

message_types:
  takeoff: std_msgs/Empty
  land: std_msgs/Empty
  emergency: std_msgs/Empty
  cmd_vel: geometry_msgs/Twist
  image: sensor_msgs/Image
  camera_info: sensor_msgs/CameraInfo
  flying_state: ardrone_autonomy/Navdata
  battery: ardrone_autonomy/Navdata
  odometry: nav_msgs/Odometry

command:
  # Fractions in [-1, 1] of euler_angle_max (linear.x forward +, linear.y left +),
  # control_vz_max (linear.z up +) and control_yaw (angular.z counter-clockwise +).
  semantics: normalised_tilt
  max_tilt_deg: 12.0                  # euler_angle_max 0.21 rad
  max_vertical_speed: 0.7             # control_vz_max 700 mm/s
  max_yaw_rate_deg: 100.0             # control_yaw 1.75 rad/s
  linear_drag: 0.6
  # No `timeout`: ardrone_autonomy flies the last command until a new one arrives, so the flight
  # code must send a hover before it stops. (No nulls in these files: ROS parameters cannot hold them.)
  rate_hz: 20.0
  zero_twist_hovers: true             # all-zero Twist (angular.x/y included) = the drone's own hover mode

flying_state:
  field: state
  codes:                              # state: the driver's codes for it, the canonical one first
    unknown: [0]                      # also what the drone reports in emergency
    landed: [1, 2, 5]                 # 1 init, 5 test
    taking_off: [6]
    hovering: [4]
    flying: [3, 7, 9]                 # 7 goto fix point, 9 looping
    landing: [8]
  battery_field: batteryPercent

frames:
  base: ardrone_base_link
  odom: odom
  camera: ardrone_base_frontcam
  camera_mount_xyz: [0.21, 0.0, 0.0]  # published by the driver itself
  camera_mount_rpy_deg: [-90.0, 0.0, -90.0]
  driver_publishes_odom_tf: true
  driver_publishes_camera_tf: true

camera:
  # ardrone_autonomy/data/camera_info/ardrone_front.yaml, a sample: the driver reads
  # ~/.ros/camera_info/ardrone_front.yaml, so calibrate your own drone and put it there.
  width: 640
  height: 360
  fx: 569.883158064802
  fy: 568.007065238522
  cx: 331.403348466206
  cy: 135.879365106014
  distortion_model: plumb_bob
  distortion: [-0.526629354780687, 0.274357114262035, 0.0211426202132638, -0.0063942451330052, 0.0]
  encoding: rgb8
  rate_hz: 30.0

photo:
  mechanism: save_frame               # no on-board photo command: the stream frame is the photo
