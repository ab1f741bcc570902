// One pass of the grouping round a hub guess (grouping.py explains the method): the mask's polar
// view, the arms measured on it, their edge segments, blade, tower or clutter, and the blades kept.
//
// A pass was a dozen Python calls, between the C++ of each step, ten to twenty times an image; here
// it is one call, and the steps are the ones grouping.py's functions call singly.
//
// Knows nothing of ROS or Python (the bindings are in arm_grouping_python.cpp).
#pragma once

#include "wind_turbine_inspection/detection/arm_classification.h"
#include "wind_turbine_inspection/detection/arm_measurement.h"
#include "wind_turbine_inspection/detection/line_geometry.h"

#include <opencv2/core.hpp>

#include <optional>
#include <vector>

namespace wind_turbine_inspection {
namespace detection {

// The polar view's size round a hub (grouping.polar_view): rays out to the farthest image corner
// (or `max_radius`, at least 8 px), cut to what reaches the mask's bounding box when one is given.
struct PolarGeometry {
  double radius = 0.0;       // px, the last column's
  int columns = 0;
  double radius_step = 0.0;  // px between columns
  double disk_radius = 0.0;  // the hub disk, at least 3 px x scale
  int start = 0;             // the first column past the disk
  int gap = 0;               // a ray ends at this many empty columns in a row
};

struct PolarParameters {
  int rays = 360;
  double ray_step_px = 1.0;  // in the full image's pixels
  double ray_gap_px = 3.0;   // ...
  double scale = 1.0;        // the mask's size relative to the full image
};

// (x0, y0, x1, y1): the mask's bounding box, as lines.mask_roi gives it
using MaskBounds = cv::Vec4i;

PolarGeometry polarGeometry(const cv::Size& image, const cv::Point2d& hub, double disk_radius,
                            const PolarParameters& parameters, std::optional<double> max_radius,
                            std::optional<MaskBounds> bounds);

struct GroupingParameters {
  PolarParameters polar;
  ArmParameters arms;  // in the view's pixels
  ClassifyParameters classify;
  SelectParameters select;
  // the edge segments' assignment (assignSegments; the cone's margin is arms.arm_margin_rad)
  double radial_tolerance = 0.0;
  double max_edge_turn_rad = 0.0;
};

struct ArmsAroundHub {
  std::vector<Arm> arms;    // every arm, classified
  std::vector<int> blades;  // indices into arms, best first
  double disk_radius = 0.0; // the disk the view was cut round the hub
};

// One pass: `segments` (may be null: none assigned) go to the arms lying along them.
ArmsAroundHub groupArms(const cv::Mat& mask, const cv::Point2d& hub, double disk_radius,
                        const GroupingParameters& parameters, std::optional<double> max_radius,
                        std::optional<MaskBounds> bounds, const std::vector<SegmentPx>* segments);

}  // namespace detection
}  // namespace wind_turbine_inspection
