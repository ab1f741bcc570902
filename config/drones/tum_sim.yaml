# The AR.Drone in tum_simulator (github.com/tum-vision/tum_simulator, Gazebo).
# Same topic names as ardrone_autonomy, but cmd_vel is read as a velocity, and there is no odometry:
# Gazebo's ground truth stands beside it.
name: tum_sim
driver: tum_simulator
adapter: tum_sim

topics:
  takeoff: /ardrone/takeoff
  land: /ardrone/land
  emergency: /ardrone/reset
  cmd_vel: /cmd_vel
  image: /ardrone/front/image_raw
  camera_info: /ardrone/front/camera_info
  flying_state: /ardrone/navdata
  battery: /ardrone/navdata
  ground_truth: /ground_truth/state   # evaluation only, never read by the flight code

message_types:
  takeoff: std_msgs/Empty
  land: std_msgs/Empty
  emergency: std_msgs/Empty
  cmd_vel: geometry_msgs/Twist
  image: sensor_msgs/Image
  camera_info: sensor_msgs/CameraInfo
  flying_state: ardrone_autonomy/Navdata
  battery: ardrone_autonomy/Navdata
  ground_truth: nav_msgs/Odometry

command:
  # Velocity setpoints of the simulator's PID controller: linear.x/y in m/s in the heading-aligned
  # frame, linear.z m/s up, angular.z rad/s counter-clockwise, clamped by its limits
  # (quadrotor_simple_controller: velocityXYLimit 2, velocityZLimit 0.5, yawLimit 1.5 rad/s).
  semantics: velocity
  max_horizontal_speed: 2.0
  max_vertical_speed: 0.5
  max_yaw_rate_deg: 85.9437           # 1.5 rad/s
  # no `timeout`: the simulator keeps the last velocity
  rate_hz: 20.0

flying_state:
  field: state
  codes:                              # the simulator uses only 1 (at start), 2, 6, 3 and 8
    landed: [2, 1]
    taking_off: [6]
    hovering: [4]
    flying: [3]
    landing: [8]
  battery_field: batteryPercent

frames:
  base: base_link                     # the URDF's root link (navdata says ardrone_base_link)
  camera: ardrone_base_frontcam
  camera_mount_xyz: [0.21, 0.0, 0.01]
  camera_mount_rpy_deg: [-90.0, 0.0, -90.0]
  driver_publishes_camera_tf: true    # robot_state_publisher from the URDF

camera:
  # Gazebo camera plugin: 81 deg horizontal field of view, ideal pinhole.
  width: 640
  height: 360
  fx: 374.6719
  fy: 374.6719
  cx: 320.5
  cy: 180.5
  distortion_model: plumb_bob
  distortion: [0.0, 0.0, 0.0, 0.0, 0.0]
  encoding: rgb8
  rate_hz: 60.0

photo:
  mechanism: save_frame
