# Parrot Bebop 2 through bebop_autonomy (github.com/AutonomyLab/bebop_autonomy).
# Start the driver with: roslaunch bebop_driver bebop_node.launch drone_type:=bebop2
# (drone_type:=bebop2 loads the 856x480 calibration below; the default bebop1 loads a 640x368 one).
name: bebop2
driver: bebop_autonomy
adapter: bebop2

topics:
  takeoff: /bebop/takeoff
  land: /bebop/land
  emergency: /bebop/reset             # cuts the motors
  cmd_vel: /bebop/cmd_vel
  image: /bebop/image_raw
  camera_info: /bebop/camera_info
  flying_state: /bebop/states/ardrone3/PilotingState/FlyingStateChanged
  battery: /bebop/states/common/CommonState/BatteryStateChanged
  odometry: /bebop/odom               # ~5 Hz, integrated from the firmware's speed estimate
  snapshot: /bebop/snapshot           # photo saved on the drone's own storage

message_types:
  takeoff: std_msgs/Empty
  land: std_msgs/Empty
  emergency: std_msgs/Empty
  cmd_vel: geometry_msgs/Twist
  image: sensor_msgs/Image
  camera_info: sensor_msgs/CameraInfo
  flying_state: bebop_msgs/Ardrone3PilotingStateFlyingStateChanged
  battery: bebop_msgs/CommonCommonStateBatteryStateChanged
  odometry: nav_msgs/Odometry
  snapshot: std_msgs/Empty

command:
  # The driver clamps each Twist field to [-1, 1] and sends it as a fraction of the drone's settings:
  # linear.x -> pitch (forward +), linear.y -> roll (left +), linear.z -> vertical speed (up +),
  # angular.z -> yaw rate (counter-clockwise +). It has no defaults of its own for the maxima and
  # uses what the drone stores, so set the driver's parameters to these values:
  #   PilotingSettingsMaxTiltCurrent: 20, SpeedSettingsMaxVerticalSpeedCurrent: 1.0,
  #   SpeedSettingsMaxRotationSpeedCurrent: 100
  semantics: normalised_tilt
  # 20 deg (the drone allows 5-30): at 10 deg it holds 3.5 m/s of wind, and a gust past that near the
  # rotor carried it 2 m towards a blade (random scenario 12: 2.8 m/s with 0.7 m/s gusts); at 20 deg
  # 7.1 m/s. The tilt is the force the drone has left against a gust, not its speed: the controller's
  # cruise is set by control.yaml. The mission lands instead of inspecting when holding takes too
  # much of it (mission.yaml max_wind_load).
  max_tilt_deg: 20.0
  max_vertical_speed: 1.0
  max_yaw_rate_deg: 100.0
  # Linear drag (1/s) relating a tilt to the speed it settles at (v = g tan(tilt) / k); the built-in
  # simulator flies with the same value. Identify it on the real airframe before precise work.
  linear_drag: 0.5
  timeout: 0.2                        # ~cmd_vel_timeout: no new Twist for 0.2 s and the drone hovers
  rate_hz: 20.0

flying_state:
  field: state
  codes:                              # state: the driver's codes for it, the canonical one first
    landed: [0, 6]                    # 6 usertakeoff: on the ground, waiting for a user action
    taking_off: [1, 7]                # 7 motor_ramping
    hovering: [2]
    flying: [3]
    landing: [4]
    emergency: [5, 8]                 # 5 motors cut; 8 emergency_landing: the autopilot ignores all but yaw
  battery_field: percent

frames:
  base: base_link
  odom: odom
  camera: camera_optical
  # bebop_description (started by bebop_node.launch): base_link -> camera_base_link (0.1, 0, 0),
  # pan/tilt joints at 0, then the optical rotation.
  camera_mount_xyz: [0.1, 0.0, 0.0]
  camera_mount_rpy_deg: [-90.0, 0.0, -90.0]
  driver_publishes_odom_tf: true      # ~publish_odom_tf defaults to true
  driver_publishes_camera_tf: true
  camera_stabilised: true             # a horizon-level crop of the fisheye, whatever the body's tilt

camera:
  # bebop_driver/data/bebop2_camera_calib.yaml
  width: 856
  height: 480
  fx: 537.292878
  fy: 527.000348
  cx: 427.331854
  cy: 240.226888
  distortion_model: plumb_bob
  distortion: [0.004974, -0.000130, -0.001212, 0.002192, 0.0]
  encoding: rgb8
  rate_hz: 30.0

photo:
  mechanism: snapshot_topic
