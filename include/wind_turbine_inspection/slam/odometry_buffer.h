// The driver's odometry (odom <- body poses, a few to a few tens per second) kept for a few seconds,
// so that a camera frame can ask for the pose at its own stamp: interpolated between the samples
// around it, or carried ahead of the newest one along the last two samples' motion for a short
// while (the Bebop's odometry comes at 5 Hz and usually after the image). ROS-free.
#pragma once

#include <Eigen/Geometry>

#include <deque>
#include <optional>
#include <utility>

namespace wti::slam {

class OdometryBuffer {
 public:
  explicit OdometryBuffer(double max_extrapolation_s = 0.3, double history_s = 5.0)
      : max_extrapolation_s_(max_extrapolation_s), history_s_(history_s) {}

  // Adds a sample; false (and nothing kept) for a non-finite one or one not newer than the newest.
  bool add(double stamp, const Eigen::Isometry3d& T_odom_body);
  // odom <- body at the stamp, or nothing before the oldest sample, with one sample only after it,
  // or more than max_extrapolation_s after the newest.
  std::optional<Eigen::Isometry3d> poseAt(double stamp) const;
  std::optional<double> newestStamp() const {
    return samples_.empty() ? std::nullopt : std::optional<double>(samples_.back().first);
  }
  void clear() { samples_.clear(); }
  size_t size() const { return samples_.size(); }

 private:
  double max_extrapolation_s_;
  double history_s_;
  std::deque<std::pair<double, Eigen::Isometry3d>> samples_;
};

// The pose with its roll and pitch taken out (the heading about z kept): a stabilised camera (the
// Bebop 2's horizon-level crop) hangs from this, not from the tilting body.
Eigen::Isometry3d levelled(const Eigen::Isometry3d& T_odom_body);

}  // namespace wti::slam
