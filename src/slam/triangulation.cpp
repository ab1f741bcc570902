#include "wind_turbine_inspection/slam/triangulation.h"

#include <Eigen/SVD>

#include <algorithm>
#include <cmath>

namespace wti::slam {

std::optional<Eigen::Vector3d> triangulateLinear(const Eigen::Vector2d& xn1, const Eigen::Isometry3d& T1,
                                                 const Eigen::Vector2d& xn2, const Eigen::Isometry3d& T2) {
  const Eigen::Matrix<double, 3, 4> P1 = T1.matrix().topRows<3>();
  const Eigen::Matrix<double, 3, 4> P2 = T2.matrix().topRows<3>();
  Eigen::Matrix4d A;
  A.row(0) = xn1.x() * P1.row(2) - P1.row(0);
  A.row(1) = xn1.y() * P1.row(2) - P1.row(1);
  A.row(2) = xn2.x() * P2.row(2) - P2.row(0);
  A.row(3) = xn2.y() * P2.row(2) - P2.row(1);
  const Eigen::JacobiSVD<Eigen::Matrix4d> svd(A, Eigen::ComputeFullV);
  const Eigen::Vector4d X = svd.matrixV().col(3);
  if (std::fabs(X(3)) < 1e-12) {
    return std::nullopt;
  }
  const Eigen::Vector3d p = X.head<3>() / X(3);
  if (!p.allFinite()) {
    return std::nullopt;
  }
  return p;
}

namespace {

bool reprojects(const View& view, size_t i, const Eigen::Vector3d& pw, const OptimizerConfig& config) {
  const Features& f = view.features;
  const CameraRig& rig = *f.rig;
  const Eigen::Vector3d pc = view.Tcw * pw;
  if (!(pc.z() > 0.0)) {
    return false;
  }
  const auto& kp = f.keypoints_un[i];
  const double sigma2 = f.pyramid->sigma2[kp.octave];
  const double u = rig.fx * pc.x() / pc.z() + rig.cx;
  const double v = rig.fy * pc.y() / pc.z() + rig.cy;
  const double du = u - kp.pt.x;
  const double dv = v - kp.pt.y;
  if (f.hasDepth(i)) {
    const double dr = (u - rig.bf / pc.z()) - f.u_right[i];
    return du * du + dv * dv + dr * dr <= config.chi2_stereo * sigma2;
  }
  return du * du + dv * dv <= config.chi2_mono * sigma2;
}

}  // namespace

std::optional<Eigen::Vector3d> triangulateMatch(const View& a, size_t i1, const View& b, size_t i2,
                                                const OptimizerConfig& config) {
  const Features& f1 = a.features;
  const Features& f2 = b.features;
  const CameraRig& rig1 = *f1.rig;
  const CameraRig& rig2 = *f2.rig;
  const auto& kp1 = f1.keypoints_un[i1];
  const auto& kp2 = f2.keypoints_un[i2];
  const Eigen::Vector2d xn1((kp1.pt.x - rig1.cx) / rig1.fx, (kp1.pt.y - rig1.cy) / rig1.fy);
  const Eigen::Vector2d xn2((kp2.pt.x - rig2.cx) / rig2.fx, (kp2.pt.y - rig2.cy) / rig2.fy);
  const Eigen::Vector3d ray1 = a.Tcw.linear().transpose() * xn1.homogeneous();
  const Eigen::Vector3d ray2 = b.Tcw.linear().transpose() * xn2.homogeneous();
  const double cos_rays = ray1.dot(ray2) / (ray1.norm() * ray2.norm());

  const bool depth1 = f1.hasDepth(i1);
  const bool depth2 = f2.hasDepth(i2);
  // the parallax a depth reading corresponds to: the virtual baseline seen from that depth
  const double cos_stereo1 = depth1 ? std::cos(2.0 * std::atan2(rig1.baseline / 2.0, f1.depth[i1])) : 2.0;
  const double cos_stereo2 = depth2 ? std::cos(2.0 * std::atan2(rig2.baseline / 2.0, f2.depth[i2])) : 2.0;
  const double cos_stereo = std::min(cos_stereo1, cos_stereo2);

  std::optional<Eigen::Vector3d> point;
  if (cos_rays < cos_stereo && cos_rays > 0.0 && (depth1 || depth2 || cos_rays < 0.9998)) {
    point = triangulateLinear(xn1, a.Tcw, xn2, b.Tcw);
  } else if (depth1 && cos_stereo1 < cos_stereo2) {
    point = a.Tcw.inverse() * (Eigen::Vector3d(xn1.homogeneous()) * static_cast<double>(f1.depth[i1]));
  } else if (depth2 && cos_stereo2 < cos_stereo1) {
    point = b.Tcw.inverse() * (Eigen::Vector3d(xn2.homogeneous()) * static_cast<double>(f2.depth[i2]));
  } else {
    return std::nullopt;  // not enough parallax
  }
  if (!point) {
    return std::nullopt;
  }
  if (!reprojects(a, i1, *point, config) || !reprojects(b, i2, *point, config)) {
    return std::nullopt;  // also rejects points behind either camera
  }
  // scale consistency: the distance ratio must match the ratio of the detection levels
  const double dist1 = (*point - a.Tcw.inverse().translation()).norm();
  const double dist2 = (*point - b.Tcw.inverse().translation()).norm();
  if (dist1 <= 0.0 || dist2 <= 0.0) {
    return std::nullopt;
  }
  const double ratio_dist = dist2 / dist1;
  const double ratio_octave = f1.pyramid->scale[kp1.octave] / f2.pyramid->scale[kp2.octave];
  const double ratio_factor = 1.5 * f1.pyramid->scale_factor;
  if (ratio_dist * ratio_factor < ratio_octave || ratio_dist > ratio_octave * ratio_factor) {
    return std::nullopt;
  }
  return point;
}

}  // namespace wti::slam
