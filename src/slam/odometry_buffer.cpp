#include "wind_turbine_inspection/slam/odometry_buffer.h"

#include <algorithm>
#include <cmath>

namespace wti::slam {

namespace {

// The pose a fraction s of the way from a to b (s > 1 carries on past b).
Eigen::Isometry3d between(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b, double s) {
  const Eigen::Quaterniond qa(a.linear());
  const Eigen::Quaterniond qb(b.linear());
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  out.translation() = a.translation() + s * (b.translation() - a.translation());
  if (s <= 1.0) {
    out.linear() = qa.slerp(s, qb).toRotationMatrix();
  } else {
    // carry the relative rotation on: a * (a^-1 b)^s, by angle-axis
    Eigen::AngleAxisd step(qa.conjugate() * qb);
    step.angle() *= s;
    out.linear() = (qa * Eigen::Quaterniond(step)).normalized().toRotationMatrix();
  }
  return out;
}

bool finite(const Eigen::Isometry3d& T) { return T.matrix().allFinite(); }

}  // namespace

bool OdometryBuffer::add(double stamp, const Eigen::Isometry3d& T_odom_body) {
  if (!std::isfinite(stamp) || !finite(T_odom_body) || (!samples_.empty() && !(stamp > samples_.back().first))) {
    return false;
  }
  samples_.emplace_back(stamp, T_odom_body);
  while (samples_.size() > 2 && samples_.front().first < stamp - history_s_) {
    samples_.pop_front();
  }
  return true;
}

std::optional<Eigen::Isometry3d> OdometryBuffer::poseAt(double stamp) const {
  if (samples_.empty() || !std::isfinite(stamp) || stamp < samples_.front().first) {
    return std::nullopt;
  }
  const auto& newest = samples_.back();
  if (stamp >= newest.first) {
    if (stamp == newest.first) {
      return newest.second;
    }
    if (samples_.size() < 2 || stamp - newest.first > max_extrapolation_s_) {
      return std::nullopt;
    }
    const auto& before = samples_[samples_.size() - 2];
    return between(before.second, newest.second, (stamp - before.first) / (newest.first - before.first));
  }
  const auto after = std::upper_bound(samples_.begin(), samples_.end(), stamp,
                                      [](double t, const auto& sample) { return t < sample.first; });
  const auto before = std::prev(after);
  return between(before->second, after->second, (stamp - before->first) / (after->first - before->first));
}

Eigen::Isometry3d levelled(const Eigen::Isometry3d& T_odom_body) {
  const Eigen::Vector3d x = T_odom_body.linear().col(0);
  const double yaw = std::atan2(x.y(), x.x());
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  out.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  out.translation() = T_odom_body.translation();
  return out;
}

}  // namespace wti::slam
