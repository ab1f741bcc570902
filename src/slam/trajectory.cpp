#include "wind_turbine_inspection/slam/trajectory.h"

#include <iomanip>

namespace wti::slam {

void writeTum(std::ostream& out, const std::vector<StampedPose>& poses) {
  const auto flags = out.flags();
  const auto precision = out.precision();
  for (const auto& p : poses) {
    const Eigen::Vector3d t = p.pose.translation();
    const Eigen::Quaterniond q(p.pose.rotation());
    out << std::fixed << std::setprecision(9) << p.timestamp << ' ' << std::setprecision(9) << t.x() << ' ' << t.y()
        << ' ' << t.z() << ' ' << q.x() << ' ' << q.y() << ' ' << q.z() << ' ' << q.w() << '\n';
  }
  out.flags(flags);
  out.precision(precision);
}

}  // namespace wti::slam
