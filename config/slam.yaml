# Parameters of the SLAM core (include/wind_turbine_inspection/slam/slam_config.h, the defaults),
# read by loadSlamConfig (cv::FileStorage; plain YAML, no %YAML directive needed). Any subset may
# be given: a key left out keeps its default, an unknown key is an error. docs/slam.md explains
# where each one acts.

orb:
  n_features: 1000        # ORB features per frame, over all levels
  scale_factor: 1.2       # between pyramid levels
  n_levels: 8
  ini_th_fast: 20         # FAST threshold tried first in each 30 px cell ...
  min_th_fast: 7          # ... and the one used where the first finds nothing
  use_quadtree: false     # spread by ORB-SLAM2's quadtree (true) or by the fixed grid (false): the
                          # grid keeps the same corners from frame to frame more often (about 10 %
                          # more re-detections on the simulator's grass)
  grid_features_per_cell: 5.0  # the grid has about n_features / this many cells per level

depth:
  # A keypoint with depth d gets a virtual right coordinate u_r = u - bf / d (ORB-SLAM2's RGB-D
  # model): one pixel of u_r error is a depth error of d^2 / bf, so bf says how far the depth is
  # trusted. 40 (ORB-SLAM2's Kinect value, depth good to d^2 / 40 m) suits the synthetic depth,
  # which is a guess; an exact depth (the simulator's /sim/depth, a good RGB-D camera) deserves
  # more: the true-depth figures in docs/slam.md use bf 400 with th_depth 20.
  bf: 40.0                # pixel x metre
  th_depth: 200.0         # "close" points are nearer than bf * th_depth / fx metres: 21 m at the
                          # AR.Drone's fx 375, 15 m at the Bebop's 537, so a hub at D = 10 m is close
  min_depth: 0.1          # m; readings below, NaN, inf and <= 0 mean "no depth"
  max_depth: 0.0          # m; readings above are ignored; 0 = no limit
  max_depth_variation: 0.05  # a reading whose 3x3 neighbours differ by more than 5 % is on a depth
                             # edge and ignored (0 = keep all); a constant image is never affected
  use_depth_after_init: true  # false: depth only initialises the map (the init_only mode), later
                              # points come from triangulation
  min_init_points: 300    # keypoints with depth a frame needs to initialise the map

tracking:
  max_frames_between_keyframes: 30  # a keyframe at least this often when tracking weakens (fps)
  min_frames_between_keyframes: 0
  ref_ratio_depth: 0.75   # a keyframe when the frame tracks fewer than this share of the reference
  ref_ratio_mono: 0.9     # keyframe's points (with depth / without)
  close_tracked_min: 100  # ... or when fewer than this many close points are tracked ...
  close_untracked_min: 70 # ... and more than this many close ones are not
  motion_model_radius: 7  # px at level 0: the motion model's search window (doubled without depth)
  local_map_radius: 3.0   # local-map search window factor (ORB-SLAM2: 3 for RGB-D)
  min_motion_matches: 20
  min_reference_matches: 15
  min_pose_inliers: 10
  min_local_map_inliers: 30
  min_inliers_after_relocalisation: 50  # within max_frames_between_keyframes of a relocalisation
  local_map_max_keyframes: 80
  local_map_neighbours: 10
  reset_if_lost_with_keyframes: 5  # lost while the map has this few keyframes: start again
  max_new_close_points: 100        # new points from depth per keyframe: all close ones, at least this many

mapping:
  threaded: false         # true: local mapping in its own thread; false: inside track(), deterministic
  triangulation_neighbours: 10  # covisible keyframes searched for new points (twice as many without depth)
  fusion_neighbours: 10   # ... and for duplicates (twice as many without depth), plus 5 of each of theirs
  ba_iterations_robust: 5 # local bundle adjustment: iterations with the Huber cost ...
  ba_iterations_refine: 10  # ... then without the outliers
  ba_max_local_keyframes: 20  # the new keyframe and its best covisible keyframes
  cull_keyframes: true
  redundant_ratio: 0.9    # a keyframe goes when this share of its points is seen by 3 others
  min_found_ratio: 0.25   # a new point goes when tracking finds it in fewer of the frames that should see it
  min_covisibility_weight: 15  # shared points for a covisibility edge

relocalisation:
  candidates: 5           # keyframes tried, ranked by thumbnail similarity
  min_matches: 15         # descriptor matches a candidate needs for PnP
  ransac_reprojection_px: 4.0
  ransac_iterations: 200
  min_ransac_inliers: 10

optimizer:
  pose_rounds: 4          # pose-only optimisation: rounds of outlier classification ...
  pose_iterations: 10     # ... of up to this many Levenberg-Marquardt iterations (Huber in the first two)
  chi2_mono: 5.991        # outlier thresholds: chi-square 95 % with 2 dof ...
  chi2_stereo: 7.815      # ... and with 3 dof (keypoints with depth)

odometry:
  # The driver's odometry, when the caller gives it with a frame (slam_node: odom -> base_link where
  # the driver publishes it; slam_offline: --odometry-topic). Climbing along one blade the camera
  # sees its straight edges and far scenery, which fix the height poorly: without this the pose
  # stalled there while reporting OK (docs/slam.md, "Odometry prior").
  motion_model: true      # the odometry's motion since the last frame predicts the pose
  prior: true             # and the pose optimisation holds the camera centre near that prediction ...
  prior_sigma_m: 0.01     # ... with this standard deviation per frame (m) ...
  prior_sigma_fraction: 0.1  # ... plus this share of the predicted motion
  max_gap_s: 0.5          # s: frames farther apart are not predicted from the odometry
  prior_huber: 3.0        # the prior's Huber threshold in standard deviations (0 = none: worse, it
                          # then fights the view and oscillated by +-0.6 m on the replay below)
  height_prior: true      # the odometry's height (the altimeter) is absolute: the map height is held
  height_sigma_m: 0.02    # to it plus an offset learnt while tracking, this firmly (m; the altimeter's
                          # short-term noise: check it on a real drone, the simulator's is exact) ...
  height_offset_time_s: 20.0  # ... the offset learnt with this time constant (s)
