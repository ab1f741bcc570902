// The SLAM façade: feed it images (and depth), read back the camera pose, the trajectory and
// the map. The world ("map") frame is the camera frame of the frame that initialised the map;
// the caller composes a camera -> body extrinsic if it wants the body's trajectory. ROS-free.
#pragma once

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <vector>

#include "wind_turbine_inspection/slam/local_mapper.h"
#include "wind_turbine_inspection/slam/pinhole_camera.h"
#include "wind_turbine_inspection/slam/slam_config.h"
#include "wind_turbine_inspection/slam/trajectory.h"
#include "wind_turbine_inspection/slam/tracking_state.h"

namespace wti::slam {

struct CameraRig;
class KeyFrame;
class Map;
class OrbExtractor;
class Tracker;

struct TrackingResult {
  TrackingState state = TrackingState::NOT_INITIALISED;
  bool pose_valid = false;  // T_world_camera is an estimate (state OK)
  Eigen::Isometry3d T_world_camera = Eigen::Isometry3d::Identity();
  int keypoints = 0;
  int depth_keypoints = 0;  // keypoints with a depth the core used
  int tracked_points = 0;   // inlier matches to map points
  int keyframes = 0;
  int map_points = 0;
  bool initialised = false;
  bool keyframe_inserted = false;
  bool relocalised = false;
  bool reset = false;          // the map was dropped (lost right after initialisation)
  double features_ms = 0.0;    // ORB extraction and depth lookup
  double tracking_ms = 0.0;    // features + tracking: the per-frame cost on the caller's thread
  double mapping_ms = 0.0;     // local mapping run inside this call (synchronous mode only)
};

class System {
 public:
  System(const PinholeCamera& camera, const SlamConfig& config);
  ~System();
  System(const System&) = delete;
  System& operator=(const System&) = delete;

  // image: CV_8UC1, or CV_8UC3 in BGR order, of the camera's size. depth_m: empty, or CV_32FC1 of
  // the same size in metres (NaN, inf, 0 = no depth); ignored once the map exists when
  // depth.use_depth_after_init is false. Timestamps (s) must increase. Throws
  // std::invalid_argument for any other input. T_odom_camera: the camera's pose in the driver's
  // odometry frame at this image (dead reckoning, any origin), when the drone has odometry: the
  // tracker predicts the motion from it (config odometry); a non-finite one is ignored.
  TrackingResult track(const cv::Mat& image, const cv::Mat& depth_m, double timestamp,
                       const std::optional<Eigen::Isometry3d>& T_odom_camera = std::nullopt);

  // Drops the map and starts again (the next frame with enough depth initialises).
  void reset();

  TrackingState state() const;
  // Every tracked frame of the current map, T_world_camera, with the latest keyframe poses.
  std::vector<StampedPose> trajectory() const;
  std::vector<Eigen::Vector3d> mapPoints() const;
  size_t keyFrameCount() const;
  // How many times the map was dropped and restarted.
  int resets() const { return resets_; }
  const SlamConfig& config() const { return config_; }
  MappingStats mappingStats() const;
  const CameraRig& rig() const { return *rig_; }

 private:
  struct TrajectoryEntry {
    double timestamp;
    std::shared_ptr<KeyFrame> reference;
    Eigen::Isometry3d T_frame_reference;
  };

  void resetLocked();

  SlamConfig config_;
  std::shared_ptr<const CameraRig> rig_;
  std::unique_ptr<OrbExtractor> extractor_;
  std::unique_ptr<Map> map_;
  std::unique_ptr<LocalMapper> mapper_;
  std::unique_ptr<Tracker> tracker_;
  std::vector<TrajectoryEntry> trajectory_;
  uint64_t next_frame_id_ = 0;
  double last_timestamp_ = 0.0;
  bool has_timestamp_ = false;
  bool map_initialised_ = false;
  int resets_ = 0;
};

}  // namespace wti::slam
