# Parameters of the ROS side of the SLAM: the synthetic depth (section synthetic_depth, the strategy;
# synthetic_depth_node, the node around it) and slam_node. The core's parameters stay in
# config/slam.yaml, which the C++ loader reads strictly (an unknown section there is an error, and
# slam_offline and the gtests read that file), hence this second file. launch/slam.launch loads this
# whole file as private parameters of both nodes (each reads its sections) and config/slam.yaml as
# slam_node's ~core; its arguments override the depth mode and D. docs/slam.md explains each key.

synthetic_depth:
  mode: scene               # constant | init_only | scene (docs/slam.md compares them)
  distance: 10.0            # m, D: the takeoff-to-hub distance (constant, init_only; the turbine in scene)
  camera_height: 0.0        # m, the camera above the ground when the SLAM initialises, if no altitude
                            # is measured; 0 = takeoff_height plus the camera mount's height on base_link
  takeoff_height: 1.0       # m, base_link above the ground after a takeoff (Bebop, AR.Drone, simulator)
  ground_max_depth: 30.0    # m, farther ground gets no depth
  ground_min_depression_deg: 1.0  # rays nearer the horizon than this get no ground depth
  ground_after_init: true   # the ground plane on every frame while a live altitude is known (the drone's
                            # altimeter; needs the camera's attitude: a stabilised camera, or the
                            # altitude message's roll and pitch); false, or no altimeter: nothing after init
  turbine_depth: false      # true: D on the turbine (its tower's column) until the SLAM is initialised;
                            # off: no measurable gain on paper_sim, and the mask catches clouds or
                            # gravel on some random scenarios (docs/slam.md)
  ground_skips_structure: true  # no ground depth on white, smooth structure (the tower, the lower blades:
                            # near the rotor a few metres away, the plane behind them 15-30 m)
  turbine:
    scale: 0.5              # segmentation at half size
    max_saturation: 20      # HSV S of the white turbine (1-14 in the simulator; the haze at the horizon ~36)
    min_value: 90           # HSV V (its shaded side ~75-190)
    close_px: 1
    min_area_fraction: 0.002
    min_rows_below_horizon: 4      # the tower below the horizon: at least this tall (px at `scale`) ...
    max_width_below_horizon: 0.2   # ... at most this fraction of the width (a grey ground is wider)
    max_share_below_horizon: 0.15  # ... and of the image's area
    column_margin: 0.0      # the mask is the tower's column, this many tower widths either side
    horizon_rows: 2         # the tower part must reach this close to the horizon (it crosses it)
    max_texture: 3.0        # white structure: grey step between neighbours (3 x 3, smoother direction)
    structure_margin_px: 2  # ... grown by this (px at scale), so corners on its outline are inside

synthetic_depth_node:
  image_topic: ""           # "" = the drone's (/drone/topics/image)
  camera_info_topic: ""     # "" = the drone's, or camera_info beside the image topic
  depth_topic: /depth/image
  altitude_source: auto     # auto | odometry | navdata | none: the scene mode's camera height. auto: the
                            # AR.Drone's Navdata altd (sonar) where its flying state comes in Navdata,
                            # else the drone's odometry z, else none (camera_height / takeoff_height)
  altitude_topic: ""        # "" = the drone's navdata or odometry topic
  min_camera_height: 0.5    # m: below, no ground depth (on the ground, or taking off)
  height_settle_s: 0.5      # the altitude must have varied by less than height_settle_m over this long
  height_settle_m: 0.05     # before the first (initialising) depth
  attitude: auto            # auto | level | altitude: the ground plane's camera attitude. level: a
                            # stabilised camera (auto for the Bebop 2); altitude: the body's roll and
                            # pitch from the altitude message (odometry or Navdata; auto otherwise)
  base_frame: ""            # "" = /drone/frames/base
  publish_after_init: true  # init_only / scene: publish NaN images once initialised (false: nothing)

slam_node:
  image_topic: ""           # "" = the drone's
  camera_info_topic: ""     # "" = the drone's, or camera_info beside the image topic
  depth_topic: /depth/image # "" = monocular
  depth_mode: ""            # "" = synthetic_depth.mode; "true" for a real depth image (slam.launch depth:=true)
  wait_for_depth: auto      # auto | always | until_initialised | never; auto: until_initialised when the
                            # core ignores depth once initialised (init_only, scene), else always
  sync_timeout: 0.5         # s: an image whose depth has not come this long after a newer image is dropped
  queue_size: 2             # frames waiting for the tracker; older ones are dropped (warned)
  map_frame: map
  base_frame: ""            # "" = /drone/frames/base
  odom_frame: ""            # "" = /drone/frames/odom
  camera_frame: ""          # "" = the image's header frame_id
  publish_tf: true
  publish_map_to_odom: auto # auto = /drone/frames/driver_publishes_odom_tf; true: map -> odom, false: map -> base_link
  transform_tolerance: 0.1  # s: map -> odom is stamped this far ahead (as amcl does)
  odom_tf_rate: 20.0        # Hz, how often map -> odom follows the driver's odom -> base_link
  base_height_at_init: 0.0  # m: map = base_link at initialisation raised by this (0 = DESIGN.md's map)
  odometry_motion_prior: true  # the driver's odom -> base_link at each image goes to the core (its odometry section)
  level_with_odometry: true # the map's z is up: levelled by the driver's odom -> base roll and pitch at initialisation (not for a stabilised camera)
  extrinsic_source: auto    # auto | tf | parameters: base -> camera from TF, else (after extrinsic_timeout)
  extrinsic_timeout: 3.0    # s of frames) from camera_mount_xyz / camera_mount_rpy_deg, else /drone/frames/*
  map_points_rate: 1.0      # Hz, /slam/map_points and /slam/path (when subscribed / changed)
  debug_image_rate: 5.0     # Hz, /slam/debug_image (when subscribed)
  max_path_poses: 20000     # /slam/path is decimated to at most this many poses
  time_jump_reset: 1.0      # s: image stamps going back by more than this restart the SLAM (a bag looped)
  trajectory_folder: ""     # /slam/save_trajectory writes here; "" = /inspection/output_dir, else ~/.ros
  # Overrides of the core's parameters (config/slam.yaml) per depth source: bf says how far depth is
  # trusted (docs/slam.md). An exact depth (the simulator's, a good RGB-D camera) and the scene mode's
  # ground plane (exact on flat ground at a known height) are trusted as exact; D everywhere is a guess.
  # The scene's th_depth makes its whole ground plane "close" (bf th_depth / fx: 30 m at the Bebop's fx,
  # 43 m at the AR.Drone's, against ground_max_depth 30 m): at the hub's height the ground in view is
  # 15-30 m away, and points from its depth hold the height where the turbine gives no texture.
  depth_profiles:
    "true": {depth: {bf: 400.0, th_depth: 20.0}}
    scene: {depth: {bf: 400.0, th_depth: 40.0}}
    constant: {}
    init_only: {}
