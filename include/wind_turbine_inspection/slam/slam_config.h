// Every parameter of the SLAM core, with its default. The caller loads them (loadSlamConfig reads
// config/slam.yaml, where each one is documented); the core never reads files by itself.
#pragma once

#include <string>

namespace wti::slam {

// ORB features: an 8-level pyramid with factor 1.2 and about 1000 features spread by a quadtree.
struct OrbConfig {
  int n_features = 1000;
  double scale_factor = 1.2;
  int n_levels = 8;
  int ini_th_fast = 20;  // FAST threshold tried first in every cell
  int min_th_fast = 7;   // and the one used in cells where the first finds nothing
  bool use_quadtree = false;  // spread by ORB-SLAM2's quadtree instead of the fixed grid
  double grid_features_per_cell = 5.0;  // the grid has about n_features / this many cells per level
};

// How a depth image is read. A keypoint with depth d gets a virtual right-image coordinate
// u_r = u - bf / d (ORB-SLAM2's RGB-D model), so depth enters the optimisations with a pixel
// error whose metric weight falls with d^2: bf sets how far the depth is trusted.
struct DepthConfig {
  double bf = 40.0;         // pixel x metre: virtual baseline times fx
  double th_depth = 200.0;  // a point is "close" when depth < bf * th_depth / fx (in baselines)
  double min_depth = 0.1;   // m; readings below (and NaN, inf, <= 0) mean "no depth"
  double max_depth = 0.0;   // m; readings above are ignored; 0 = no limit
  double max_depth_variation = 0.05;  // a reading whose 3x3 neighbours differ by more than this
                                      // fraction (a depth edge) is ignored; 0 = keep every reading
  bool use_depth_after_init = true;  // false: depth only initialises the map (the init_only mode)
  int min_init_points = 300;         // depth-valid keypoints a frame needs to initialise the map
};

struct TrackingConfig {
  int max_frames_between_keyframes = 30;  // a keyframe at least this often (ORB-SLAM2: fps)
  int min_frames_between_keyframes = 0;
  double ref_ratio_depth = 0.75;  // new keyframe when tracked < ratio x reference keyframe's points
  double ref_ratio_mono = 0.9;    // the same without depth
  int close_tracked_min = 100;    // fewer tracked close points than this ...
  int close_untracked_min = 70;   // ... and more untracked close ones than this: new keyframe
  int motion_model_radius = 7;    // px at level 0, projection window of the motion model (x2 without depth)
  double local_map_radius = 3.0;  // local-map search window factor (ORB-SLAM2: 3 for RGB-D, 1 monocular)
  int min_motion_matches = 20;
  int min_reference_matches = 15;
  int min_pose_inliers = 10;      // after the motion model or reference keyframe step
  int min_local_map_inliers = 30;
  int min_inliers_after_relocalisation = 50;
  int local_map_max_keyframes = 80;
  int local_map_neighbours = 10;  // covisible keyframes added per local keyframe
  int reset_if_lost_with_keyframes = 5;  // lost with this few keyframes: start again
  int max_new_close_points = 100;  // map points created from depth per keyframe (at least)
};

struct MappingConfig {
  bool threaded = false;  // false: the mapper runs inside track(), deterministic
  int triangulation_neighbours = 10;  // covisible keyframes searched for new points (x2 without depth)
  int fusion_neighbours = 10;         // ... and for duplicate fusion (x2 without depth)
  int ba_iterations_robust = 5;       // local BA: iterations with the Huber cost
  int ba_iterations_refine = 10;      // ... then without the outliers
  int ba_max_local_keyframes = 20;    // the current keyframe's best covisible keyframes in the BA
  bool cull_keyframes = true;
  double redundant_ratio = 0.9;       // a keyframe is redundant when this share of its points is seen
                                      // by >= 3 other keyframes at the same or a finer scale
  double min_found_ratio = 0.25;      // a new point found in less than this share of the frames that
                                      // should see it is culled
  int min_covisibility_weight = 15;   // shared points for a covisibility edge
};

struct RelocalisationConfig {
  int candidates = 5;          // keyframes compared (ranked by their thumbnails)
  int min_matches = 15;        // descriptor matches a candidate needs before PnP
  double ransac_reprojection_px = 4.0;
  int ransac_iterations = 200;
  int min_ransac_inliers = 10;
};

struct OptimizerConfig {
  int pose_rounds = 4;           // pose-only: rounds of outlier classification ...
  int pose_iterations = 10;      // ... of this many iterations each; the Huber cost in the first two
  double chi2_mono = 5.991;      // 95 % of chi2 with 2 dof
  double chi2_stereo = 7.815;    // 95 % of chi2 with 3 dof
};

// The driver's odometry (dead reckoning: the Bebop's integrated speed and altimeter), when the
// caller passes it with a frame: the motion since the last frame predicts the pose (in place of
// the constant-velocity model) and holds the camera centre to that prediction with a weight, so
// that a view which fixes the pose poorly in some direction (only far scenery, or the straight
// edges of one blade) follows the odometry there instead of stalling.
struct OdometryConfig {
  bool motion_model = true;       // predict from the odometry's motion when both frames have it
  bool prior = true;              // and hold the pose optimisation's camera centre to the prediction
  double prior_sigma_m = 0.01;    // m, the prediction's standard deviation per frame ...
  double prior_sigma_fraction = 0.1;  // ... plus this share of the predicted motion
  double max_gap_s = 0.5;         // s: frames farther apart get no prediction from the odometry
  double prior_huber = 3.0;       // the prior's Huber threshold, in standard deviations
  // The odometry's height (the drone's altimeter) is absolute: the camera's height in the map
  // (along the odometry's up) is held to it plus an offset learnt while tracking, so the height
  // cannot wander with a map that drifts along with the camera.
  bool height_prior = true;
  double height_sigma_m = 0.02;   // m, the altimeter's short-term noise
  double height_offset_time_s = 20.0;  // s, time constant of the offset's learning
};

struct SlamConfig {
  OrbConfig orb;
  DepthConfig depth;
  TrackingConfig tracking;
  MappingConfig mapping;
  RelocalisationConfig relocalisation;
  OptimizerConfig optimizer;
  OdometryConfig odometry;
};

// Throws std::invalid_argument naming the first bad value.
void validate(const SlamConfig& config);

// Reads a YAML file of sections as in config/slam.yaml (any subset of the keys; the others keep
// their defaults), validates it, and throws std::runtime_error naming the file and the dotted key
// for unknown keys, wrong types and out-of-range values.
SlamConfig loadSlamConfig(const std::string& path);
// The same from YAML text.
SlamConfig parseSlamConfig(const std::string& yaml_text, const std::string& source_name = "<text>");

}  // namespace wti::slam
