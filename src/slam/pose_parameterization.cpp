#include "wind_turbine_inspection/slam/pose_parameterization.h"

#include <algorithm>
#include <cmath>

namespace wti::slam {

namespace {

constexpr double kMinDepth = 1e-6;

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return m;
}

Eigen::Quaterniond expSO3(const Eigen::Vector3d& w) {
  const double theta = w.norm();
  if (theta < 1e-10) {
    return Eigen::Quaterniond(1.0, 0.5 * w.x(), 0.5 * w.y(), 0.5 * w.z()).normalized();
  }
  return Eigen::Quaterniond(Eigen::AngleAxisd(theta, w / theta));
}

// Camera point, its projection and the derivatives of the projection. Returns the camera point.
struct Projection {
  Eigen::Vector3d pc;
  Eigen::Vector3d rotated;  // R pw
  double u, v, ur;
  Eigen::Matrix<double, 3, 3> J;  // d(u, v, ur) / d(pc)
};

Projection project(const Intrinsics& k, const double* pose, const Eigen::Vector3d& pw) {
  const Eigen::Map<const Eigen::Quaterniond> q(pose);
  const Eigen::Map<const Eigen::Vector3d> t(pose + 4);
  Projection p;
  p.rotated = q * pw;
  p.pc = p.rotated + t;
  const double z = std::max(p.pc.z(), kMinDepth);
  const double inv_z = 1.0 / z;
  const double inv_z2 = inv_z * inv_z;
  p.u = k.fx * p.pc.x() * inv_z + k.cx;
  p.v = k.fy * p.pc.y() * inv_z + k.cy;
  p.ur = p.u - k.bf * inv_z;
  p.J << k.fx * inv_z, 0.0, -k.fx * p.pc.x() * inv_z2,  //
      0.0, k.fy * inv_z, -k.fy * p.pc.y() * inv_z2,     //
      k.fx * inv_z, 0.0, -k.fx * p.pc.x() * inv_z2 + k.bf * inv_z2;
  return p;
}

// Writes the weighted Jacobians of the first `rows` residuals.
template <int Rows>
void fillJacobians(const Projection& p, const double* pose, double w, double* j_pose, double* j_point) {
  const Eigen::Matrix<double, Rows, 3> Jp = w * p.J.topRows<Rows>();
  if (j_pose != nullptr) {
    Eigen::Map<Eigen::Matrix<double, Rows, 7, Eigen::RowMajor>> J(j_pose);
    J.template leftCols<3>() = -Jp * skew(p.rotated);  // d pc / d dtheta = -[R pw]x
    J.template block<Rows, 3>(0, 3) = Jp;              // d pc / d dt = I
    J.col(6).setZero();
  }
  if (j_point != nullptr) {
    const Eigen::Map<const Eigen::Quaterniond> q(pose);
    Eigen::Map<Eigen::Matrix<double, Rows, 3, Eigen::RowMajor>> J(j_point);
    J = Jp * q.toRotationMatrix();
  }
}

}  // namespace

PoseBlock toPoseBlock(const Eigen::Isometry3d& Tcw) {
  const Eigen::Quaterniond q(Tcw.rotation());
  const Eigen::Vector3d t = Tcw.translation();
  return {q.x(), q.y(), q.z(), q.w(), t.x(), t.y(), t.z()};
}

Eigen::Isometry3d fromPoseBlock(const double* block) {
  const Eigen::Quaterniond q = Eigen::Map<const Eigen::Quaterniond>(block).normalized();
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = q.toRotationMatrix();
  T.translation() = Eigen::Vector3d(block[4], block[5], block[6]);
  return T;
}

bool PoseManifold::Plus(const double* x, const double* delta, double* x_plus_delta) const {
  const Eigen::Map<const Eigen::Quaterniond> q(x);
  const Eigen::Map<const Eigen::Vector3d> dtheta(delta);
  Eigen::Map<Eigen::Quaterniond> q_out(x_plus_delta);
  q_out = (expSO3(dtheta) * q).normalized();
  for (int i = 0; i < 3; ++i) {
    x_plus_delta[4 + i] = x[4 + i] + delta[3 + i];
  }
  return true;
}

bool PoseManifold::PlusJacobian(const double* /*x*/, double* jacobian) const {
  Eigen::Map<Eigen::Matrix<double, 7, 6, Eigen::RowMajor>> J(jacobian);
  J.setZero();
  J.topRows<6>().setIdentity();
  return true;
}

bool PoseManifold::Minus(const double* y, const double* x, double* y_minus_x) const {
  const Eigen::Map<const Eigen::Quaterniond> qy(y);
  const Eigen::Map<const Eigen::Quaterniond> qx(x);
  const Eigen::AngleAxisd aa(qy * qx.conjugate());
  Eigen::Map<Eigen::Vector3d> dtheta(y_minus_x);
  dtheta = aa.angle() * aa.axis();
  for (int i = 0; i < 3; ++i) {
    y_minus_x[3 + i] = y[4 + i] - x[4 + i];
  }
  return true;
}

bool PoseManifold::MinusJacobian(const double* /*x*/, double* jacobian) const {
  Eigen::Map<Eigen::Matrix<double, 6, 7, Eigen::RowMajor>> J(jacobian);
  J.setZero();
  J.leftCols<6>().setIdentity();
  return true;
}

bool MonoReprojection::Evaluate(double const* const* parameters, double* residuals, double** jacobians) const {
  const Eigen::Map<const Eigen::Vector3d> pw(parameters[1]);
  const Projection p = project(k_, parameters[0], pw);
  residuals[0] = w_ * (p.u - u_);
  residuals[1] = w_ * (p.v - v_);
  if (jacobians != nullptr) {
    fillJacobians<2>(p, parameters[0], w_, jacobians[0], jacobians[1]);
  }
  return true;
}

bool RightReprojection::Evaluate(double const* const* parameters, double* residuals, double** jacobians) const {
  const Eigen::Map<const Eigen::Vector3d> pw(parameters[1]);
  const Projection p = project(k_, parameters[0], pw);
  residuals[0] = w_ * (p.ur - ur_);
  residuals[1] = 0.0;
  if (jacobians != nullptr) {
    double j_pose3[21];
    double j_point3[9];
    fillJacobians<3>(p, parameters[0], w_, jacobians[0] != nullptr ? j_pose3 : nullptr,
                     jacobians[1] != nullptr ? j_point3 : nullptr);
    if (jacobians[0] != nullptr) {
      for (int c = 0; c < 7; ++c) {
        jacobians[0][c] = j_pose3[14 + c];  // the third row: u_right
        jacobians[0][7 + c] = 0.0;
      }
    }
    if (jacobians[1] != nullptr) {
      for (int c = 0; c < 3; ++c) {
        jacobians[1][c] = j_point3[6 + c];
        jacobians[1][3 + c] = 0.0;
      }
    }
  }
  return true;
}

bool MonoPoseOnly::Evaluate(double const* const* parameters, double* residuals, double** jacobians) const {
  const Projection p = project(k_, parameters[0], pw_);
  residuals[0] = w_ * (p.u - u_);
  residuals[1] = w_ * (p.v - v_);
  if (jacobians != nullptr) {
    fillJacobians<2>(p, parameters[0], w_, jacobians[0], nullptr);
  }
  return true;
}

bool StereoPoseOnly::Evaluate(double const* const* parameters, double* residuals, double** jacobians) const {
  const Projection p = project(k_, parameters[0], pw_);
  residuals[0] = w_ * (p.u - u_);
  residuals[1] = w_ * (p.v - v_);
  residuals[2] = w_ * (p.ur - ur_);
  if (jacobians != nullptr) {
    fillJacobians<3>(p, parameters[0], w_, jacobians[0], nullptr);
  }
  return true;
}

bool CameraCentrePrior::Evaluate(double const* const* parameters, double* residuals, double** jacobians) const {
  const Eigen::Map<const Eigen::Quaterniond> q(parameters[0]);
  const Eigen::Map<const Eigen::Vector3d> t(parameters[0] + 4);
  const Eigen::Matrix3d Rt = q.toRotationMatrix().transpose();
  const Eigen::Vector3d centre = -Rt * t;
  Eigen::Map<Eigen::Vector3d> r(residuals);
  r = w_ * (centre - centre_);
  if (jacobians != nullptr && jacobians[0] != nullptr) {
    // left perturbation R <- Exp(d) R, t <- t + dt: C <- C + R^T [d]x t - R^T dt
    Eigen::Map<Eigen::Matrix<double, 3, 7, Eigen::RowMajor>> J(jacobians[0]);
    Eigen::Matrix3d t_hat;
    t_hat << 0.0, -t.z(), t.y(), t.z(), 0.0, -t.x(), -t.y(), t.x(), 0.0;
    J.block<3, 3>(0, 0) = -w_ * Rt * t_hat;
    J.block<3, 3>(0, 3) = -w_ * Rt;
    J.col(6).setZero();
  }
  return true;
}

}  // namespace wti::slam
