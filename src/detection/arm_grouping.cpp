#include "wind_turbine_inspection/detection/arm_grouping.h"

#include "wind_turbine_inspection/detection/angles.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace wind_turbine_inspection {
namespace detection {
namespace {

constexpr double kMinHubDiskPx = 3.0;

// the largest distance from the hub to a box's corners, plus 2 px
double farthestCorner(double x0, double y0, double x1, double y1, const cv::Point2d& hub) {
  double farthest = -HUGE_VAL;
  for (double x : {x0, x1})
    for (double y : {y0, y1}) farthest = std::max(farthest, std::hypot(x - hub.x, y - hub.y));
  return farthest + 2.0;
}

int ceilToInt(double x) { return static_cast<int>(std::ceil(x)); }

}  // namespace

PolarGeometry polarGeometry(const cv::Size& image, const cv::Point2d& hub, double disk_radius,
                            const PolarParameters& p, std::optional<double> max_radius,
                            std::optional<MaskBounds> bounds) {
  if (!std::isfinite(hub.x) || !std::isfinite(hub.y) || !std::isfinite(disk_radius))
    throw std::invalid_argument("polar view: the hub and the disk radius must be finite");
  if (image.width <= 0 || image.height <= 0) throw std::invalid_argument("polar view: an empty mask");
  if (!(p.ray_step_px > 0.0) || !(p.scale > 0.0))
    throw std::invalid_argument("polar view: ray_step_px and scale must be positive");
  PolarGeometry g;
  // the corners in the order grouping.py listed them; the maximum is the same whatever the order
  g.radius = farthestCorner(0.0, 0.0, image.width - 1, image.height - 1, hub);
  if (max_radius) g.radius = std::min(g.radius, std::max(8.0, *max_radius));
  const double step_px = p.scale < 1.0 ? std::max(0.5, p.ray_step_px * p.scale) : p.ray_step_px;
  g.columns = std::max(4, ceilToInt(g.radius / step_px));
  if (bounds) {
    const MaskBounds& b = *bounds;
    const double needed = farthestCorner(b[0], b[1], b[2], b[3], hub);
    const int kept = std::max(4, std::min(g.columns, ceilToInt(needed * g.columns / g.radius) + 1));
    g.radius = g.radius * kept / g.columns;
    g.columns = kept;
  }
  g.radius_step = g.radius / g.columns;
  g.disk_radius = std::max(kMinHubDiskPx * p.scale, disk_radius);
  g.start = std::min(g.columns - 1, ceilToInt(g.disk_radius / g.radius_step));
  // Python's round: half to even, as nearbyint in the default rounding mode
  g.gap = std::max(1, static_cast<int>(std::nearbyint(p.ray_gap_px * p.scale / g.radius_step)));
  return g;
}

ArmsAroundHub groupArms(const cv::Mat& mask, const cv::Point2d& hub, double disk_radius, const GroupingParameters& p,
                        std::optional<double> max_radius, std::optional<MaskBounds> bounds,
                        const std::vector<SegmentPx>* segments) {
  const PolarGeometry g = polarGeometry(mask.size(), hub, disk_radius, p.polar, max_radius, bounds);
  PolarImage view;
  samplePolarForArms(mask, hub, g.radius, g.columns, p.polar.rays, g.start, g.gap, g.disk_radius, p.arms, view);
  view.hub_u = hub.x;
  view.hub_v = hub.y;
  view.step = kTwoPi / p.polar.rays;
  view.radius_step = g.radius_step;
  view.image_width = mask.cols;
  view.image_height = mask.rows;
  ArmsAroundHub out;
  out.disk_radius = g.disk_radius;
  for (ArmMeasurement& measured : measureArms(view, p.arms)) {
    Arm arm;
    static_cast<ArmMeasurement&>(arm) = std::move(measured);
    out.arms.push_back(std::move(arm));
  }
  if (segments != nullptr && !segments->empty() && !out.arms.empty()) {
    std::vector<ArmCone> cones;
    for (const Arm& arm : out.arms) {
      ArmCone cone;
      cone.has_axis = arm.has_axis;
      cone.axis_direction = arm.has_axis ? arm.axis_direction : cv::Point2d(0.0, 0.0);
      cone.root_width = arm.root_width;
      cone.length = arm.length;
      cone.extent = arm.extent;
      cones.push_back(cone);
    }
    const std::vector<ArmEdges> edges = assignSegments(*segments, hub, cones, p.arms.arm_margin_rad,
                                                       p.radial_tolerance, p.max_edge_turn_rad);
    for (size_t k = 0; k < out.arms.size(); ++k) {
      if (!edges[k].assigned) continue;
      out.arms[k].segment_ids = edges[k].segment_ids;
      out.arms[k].edge_length = edges[k].edge_length;
    }
  }
  classifyArms(out.arms, p.classify);
  out.blades = selectBlades(out.arms, hub, p.select);
  return out;
}

}  // namespace detection
}  // namespace wind_turbine_inspection
