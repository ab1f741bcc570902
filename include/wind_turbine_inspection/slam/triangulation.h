// New map points from a keypoint matched in two views (ORB-SLAM2's CreateNewMapPoints rules):
// linear (DLT) triangulation when the rays' parallax beats what the depth readings offer, else
// the depth of the view whose reading is the more precise; then the point must lie in front of
// both cameras, reproject within chi-square limits in both, and its distance ratio must agree
// with the keypoints' pyramid levels.
#pragma once

#include <Eigen/Geometry>

#include <optional>

#include "wind_turbine_inspection/slam/features.h"
#include "wind_turbine_inspection/slam/slam_config.h"

namespace wti::slam {

// Homogeneous DLT triangulation from normalised image coordinates (x/z, y/z) seen by cameras
// with world -> camera poses T1 and T2; nullopt when degenerate (point at infinity).
std::optional<Eigen::Vector3d> triangulateLinear(const Eigen::Vector2d& xn1, const Eigen::Isometry3d& T1,
                                                 const Eigen::Vector2d& xn2, const Eigen::Isometry3d& T2);

struct View {
  const Features& features;
  Eigen::Isometry3d Tcw;
};

// The world point of keypoint i1 of a and i2 of b, if it passes every check.
std::optional<Eigen::Vector3d> triangulateMatch(const View& a, size_t i1, const View& b, size_t i2,
                                                const OptimizerConfig& config);

}  // namespace wti::slam
