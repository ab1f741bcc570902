// Stamped poses and the TUM trajectory format ("timestamp tx ty tz qx qy qz qw" per line).
#pragma once

#include <Eigen/Geometry>

#include <ostream>
#include <vector>

namespace wti::slam {

struct StampedPose {
  double timestamp;
  Eigen::Isometry3d pose;  // T_map_X for a frame X (camera, or body once the caller composes)
};

// Writes the poses in TUM format with nanosecond stamps and 9 significant digits.
void writeTum(std::ostream& out, const std::vector<StampedPose>& poses);

}  // namespace wti::slam
