// A frame being tracked: its features, the map point matched at each keypoint (and whether the
// pose optimisation called the match an outlier), its pose once tracked, and its reference
// keyframe.
#pragma once

#include <Eigen/Geometry>

#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "wind_turbine_inspection/slam/features.h"
#include "wind_turbine_inspection/slam/map_point.h"

namespace wti::slam {

class KeyFrame;

// Where the pose optimisation should keep the camera centre (the odometry's prediction), how
// firmly: the residual is sqrt_information * (C - centre), Huber beyond `huber` of it.
struct CentrePrior {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();  // world
  Eigen::Matrix3d sqrt_information = Eigen::Matrix3d::Zero();  // 1 / m
  double huber = 3.0;
};

class Frame {
 public:
  Frame(uint64_t id, double timestamp, std::shared_ptr<const Features> features);

  uint64_t id;
  double timestamp;
  std::shared_ptr<const Features> features;
  std::vector<std::shared_ptr<MapPoint>> map_points;  // per keypoint, null = none
  std::vector<bool> outliers;
  std::shared_ptr<KeyFrame> reference_keyframe;
  std::optional<Eigen::Isometry3d> T_odom_camera;  // the driver's odometry at this frame, if given
  std::optional<CentrePrior> centre_prior;         // set by the tracker from the odometry

  size_t size() const { return features->size(); }
  bool hasPose() const { return has_pose_; }
  const Eigen::Isometry3d& pose() const { return Tcw_; }  // world -> camera
  Eigen::Vector3d cameraCenter() const { return Tcw_.inverse().translation(); }
  void setPose(const Eigen::Isometry3d& Tcw) {
    Tcw_ = Tcw;
    has_pose_ = true;
  }
  void clearMatches();
  int matchCount() const;  // non-null, non-outlier matches

  // World point of keypoint i from its depth (throws if it has none).
  Eigen::Vector3d unproject(size_t i) const;
  // Whether the point projects into this frame within its distance range and at a viewing angle
  // whose cosine is at least min_view_cos; fills the point's track_* scratch.
  bool isInFrustum(MapPoint& point, float min_view_cos) const;

 private:
  Eigen::Isometry3d Tcw_ = Eigen::Isometry3d::Identity();
  bool has_pose_ = false;
};

}  // namespace wti::slam
