// Poses and reprojection residuals for Ceres, shared by the pose-only optimiser and the local
// bundle adjustment. A pose world -> camera is a block of 7 doubles [qx qy qz qw tx ty tz]; its
// manifold perturbs on the left, R <- Exp(dtheta) R, t <- t + dt. The residuals have analytic
// Jacobians (Ceres' autodiff is several times slower here, and the tracker's budget is a few
// milliseconds): the cost functions fill the tangent Jacobian into the first six columns of the
// ambient one and the manifold's PlusJacobian is [I6; 0], so their product is exact.
#pragma once

#include <ceres/ceres.h>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <array>

namespace wti::slam {

using PoseBlock = std::array<double, 7>;

PoseBlock toPoseBlock(const Eigen::Isometry3d& Tcw);
Eigen::Isometry3d fromPoseBlock(const double* block);

class PoseManifold : public ceres::Manifold {
 public:
  int AmbientSize() const override { return 7; }
  int TangentSize() const override { return 6; }
  bool Plus(const double* x, const double* delta, double* x_plus_delta) const override;
  bool PlusJacobian(const double* x, double* jacobian) const override;
  bool Minus(const double* y, const double* x, double* y_minus_x) const override;
  bool MinusJacobian(const double* x, double* jacobian) const override;
};

struct Intrinsics {
  double fx, fy, cx, cy, bf;
};

// Pixel residual (u, v) of a keypoint, weighted by 1/sigma; parameters: pose, point (world).
class MonoReprojection : public ceres::SizedCostFunction<2, 7, 3> {
 public:
  MonoReprojection(const Intrinsics& k, double u, double v, double inv_sigma) : k_(k), u_(u), v_(v), w_(inv_sigma) {}
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;

 private:
  Intrinsics k_;
  double u_, v_, w_;
};

// Only the u_right part of a keypoint with depth, padded to two residuals (the second always 0):
// a bundle adjustment with every residual block of size 2 runs Ceres' specialised Schur
// eliminator (2, 3, 6), about twice as fast as the generic one that mixed sizes need.
class RightReprojection : public ceres::SizedCostFunction<2, 7, 3> {
 public:
  RightReprojection(const Intrinsics& k, double ur, double inv_sigma) : k_(k), ur_(ur), w_(inv_sigma) {}
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;

 private:
  Intrinsics k_;
  double ur_, w_;
};

// The same with the point fixed (pose-only optimisation).
class MonoPoseOnly : public ceres::SizedCostFunction<2, 7> {
 public:
  MonoPoseOnly(const Intrinsics& k, const Eigen::Vector3d& pw, double u, double v, double inv_sigma)
      : k_(k), pw_(pw), u_(u), v_(v), w_(inv_sigma) {}
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;

 private:
  Intrinsics k_;
  Eigen::Vector3d pw_;
  double u_, v_, w_;
};

class StereoPoseOnly : public ceres::SizedCostFunction<3, 7> {
 public:
  StereoPoseOnly(const Intrinsics& k, const Eigen::Vector3d& pw, double u, double v, double ur, double inv_sigma)
      : k_(k), pw_(pw), u_(u), v_(v), ur_(ur), w_(inv_sigma) {}
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;

 private:
  Intrinsics k_;
  Eigen::Vector3d pw_;
  double u_, v_, ur_, w_;
};

// The camera centre C = -R^T t held to a predicted one (the odometry's): residual
// W (C - C_predicted) with W a square root of the prediction's information; parameter: pose.
class CameraCentrePrior : public ceres::SizedCostFunction<3, 7> {
 public:
  CameraCentrePrior(const Eigen::Vector3d& predicted_centre, const Eigen::Matrix3d& sqrt_information)
      : centre_(predicted_centre), w_(sqrt_information) {}
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;

 private:
  Eigen::Vector3d centre_;
  Eigen::Matrix3d w_;
};

}  // namespace wti::slam
