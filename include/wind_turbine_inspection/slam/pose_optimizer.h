// Pose-only optimisation (ORB-SLAM2's PoseOptimization) with Ceres: the camera pose that best
// reprojects matched map points, with a Huber cost, in rounds; after each round every match is
// classified by its chi-square error (5.991 for 2 dof, 7.815 with depth), and the outliers sit
// out the next round; the last rounds drop the Huber cost. An optional prior holds the camera
// centre near a predicted one (the odometry's; in every round).
#pragma once

#include <Eigen/Geometry>

#include <vector>

#include "wind_turbine_inspection/slam/pose_parameterization.h"
#include "wind_turbine_inspection/slam/slam_config.h"

namespace wti::slam {

class Frame;
struct CentrePrior;

struct PoseObservation {
  Eigen::Vector3d point_world;
  Eigen::Vector2d pixel;  // undistorted
  double u_right = -1.0;  // virtual right coordinate; only used when has_depth
  bool has_depth = false;
  double inv_sigma2 = 1.0;  // 1 / sigma^2 of the keypoint's level
};

struct PoseOptimizationResult {
  Eigen::Isometry3d Tcw = Eigen::Isometry3d::Identity();
  std::vector<bool> inlier;
  int inliers = 0;
};

PoseOptimizationResult optimizePose(const Eigen::Isometry3d& initial_Tcw, const std::vector<PoseObservation>& observations,
                                    const Intrinsics& intrinsics, const OptimizerConfig& config,
                                    const CentrePrior* prior = nullptr);

// The same on a frame: its matched map points from its current pose (and its centre prior, if
// any); updates the pose and the outlier flags and returns the inliers.
int optimizeFramePose(Frame& frame, const OptimizerConfig& config);

}  // namespace wti::slam
