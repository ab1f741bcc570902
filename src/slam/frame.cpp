#include "wind_turbine_inspection/slam/frame.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace wti::slam {

Frame::Frame(uint64_t frame_id, double stamp, std::shared_ptr<const Features> f)
    : id(frame_id), timestamp(stamp), features(std::move(f)) {
  map_points.assign(features->size(), nullptr);
  outliers.assign(features->size(), false);
}

void Frame::clearMatches() {
  std::fill(map_points.begin(), map_points.end(), nullptr);
  std::fill(outliers.begin(), outliers.end(), false);
}

int Frame::matchCount() const {
  int n = 0;
  for (size_t i = 0; i < map_points.size(); ++i) {
    if (map_points[i] && !outliers[i]) {
      ++n;
    }
  }
  return n;
}

Eigen::Vector3d Frame::unproject(size_t i) const {
  if (!features->hasDepth(i)) {
    throw std::logic_error("Frame::unproject: keypoint without depth");
  }
  const auto& kp = features->keypoints_un[i];
  const Eigen::Vector3d pc =
      features->rig->camera.backProject(Eigen::Vector2d(kp.pt.x, kp.pt.y), static_cast<double>(features->depth[i]));
  return Tcw_.inverse() * pc;
}

bool Frame::isInFrustum(MapPoint& point, float min_view_cos) const {
  point.track_in_view = false;
  const Eigen::Vector3d pc = Tcw_ * point.position;
  if (!(pc.z() > 0.0)) {
    return false;
  }
  const CameraRig& rig = *features->rig;
  const double inv_z = 1.0 / pc.z();
  const double u = rig.fx * pc.x() * inv_z + rig.cx;
  const double v = rig.fy * pc.y() * inv_z + rig.cy;
  if (!rig.inBounds(u, v)) {
    return false;
  }
  const Eigen::Vector3d ray = point.position - cameraCenter();
  const float distance = static_cast<float>(ray.norm());
  if (distance < 0.8f * point.min_distance || distance > 1.2f * point.max_distance) {
    return false;
  }
  const float view_cos = static_cast<float>(ray.dot(point.normal) / distance);
  if (view_cos < min_view_cos) {
    return false;
  }
  point.track_in_view = true;
  point.track_proj_x = static_cast<float>(u);
  point.track_proj_y = static_cast<float>(v);
  point.track_proj_xr = static_cast<float>(u - rig.bf * inv_z);
  point.track_level = point.predictLevel(distance, *features->pyramid);
  point.track_view_cos = view_cos;
  return true;
}

}  // namespace wti::slam
