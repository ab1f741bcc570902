#include "wind_turbine_inspection/slam/camera_rig.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace wti::slam {

CameraRig::CameraRig(const PinholeCamera& cam, const DepthConfig& depth)
    : camera(cam),
      fx(cam.fx()),
      fy(cam.fy()),
      cx(cam.cx()),
      cy(cam.cy()),
      bf(depth.bf),
      baseline(depth.bf / cam.fx()),
      close_depth(depth.bf * depth.th_depth / cam.fx()),
      min_depth(std::max(depth.min_depth, 1e-6)),
      max_depth(depth.max_depth > 0.0 ? depth.max_depth : std::numeric_limits<double>::infinity()),
      max_depth_variation(depth.max_depth_variation) {
  const float w = static_cast<float>(cam.width());
  const float h = static_cast<float>(cam.height());
  if (cam.isDistorted()) {
    const auto corners = cam.undistort({{0.0f, 0.0f}, {w, 0.0f}, {0.0f, h}, {w, h}});
    min_x = std::min(corners[0].x, corners[2].x);
    max_x = std::max(corners[1].x, corners[3].x);
    min_y = std::min(corners[0].y, corners[1].y);
    max_y = std::max(corners[2].y, corners[3].y);
  } else {
    min_x = 0.0f;
    max_x = w;
    min_y = 0.0f;
    max_y = h;
  }
}

float CameraRig::validDepth(float reading) const {
  if (!std::isfinite(reading) || reading < min_depth || reading > max_depth) {
    return -1.0f;
  }
  return reading;
}

}  // namespace wti::slam
