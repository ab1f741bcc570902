// The arms of the C++ grouping as grouping.Arm's fields, for the bindings that hand arms to Python
// (arm_measurement_python.cpp, arm_grouping_python.cpp).
#pragma once

#include "wind_turbine_inspection/detection/arm_measurement.h"

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <vector>

namespace wind_turbine_inspection {
namespace detection {
namespace python {

// N x 2 points as an N x 2 float64 array
inline pybind11::array_t<double> pointsArray(const std::vector<cv::Point2d>& line) {
  pybind11::array_t<double> out({static_cast<pybind11::ssize_t>(line.size()), static_cast<pybind11::ssize_t>(2)});
  auto view = out.mutable_unchecked<2>();
  for (size_t i = 0; i < line.size(); ++i) {
    view(i, 0) = line[i].x;
    view(i, 1) = line[i].y;
  }
  return out;
}

inline pybind11::object pointOrNone(bool present, const cv::Point2d& p) {
  if (!present) return pybind11::none();
  pybind11::array_t<double> out(2);
  out.mutable_at(0) = p.x;
  out.mutable_at(1) = p.y;
  return std::move(out);
}

// the fields grouping.Arm takes, by its names
inline pybind11::dict armFields(const ArmMeasurement& arm) {
  pybind11::dict d;
  d["index"] = arm.index;
  d["reason"] = arm.reason;
  d["reach"] = arm.reach;
  d["extent"] = arm.extent;
  d["fill"] = arm.fill;
  d["root_width"] = arm.root_width;
  d["far_width"] = arm.far_width;
  d["outer_taper"] = arm.outer_taper;
  d["taper"] = arm.taper;
  d["reaches_border"] = arm.reaches_border;
  d["centre_line"] =
      arm.centre_line.empty() ? pybind11::object(pybind11::none()) : pybind11::object(pointsArray(arm.centre_line));
  d["tip"] = pointOrNone(arm.has_tip, arm.tip);
  d["length"] = arm.length;
  d["axis_point"] = pointOrNone(arm.has_axis, arm.axis_point);
  d["axis_direction"] = pointOrNone(arm.has_axis, arm.axis_direction);
  d["full_direction"] = pointOrNone(arm.has_axis, arm.full_direction);
  d["direction"] = arm.direction;
  d["hub_offset"] = arm.hub_offset;
  d["axis_weight"] = arm.axis_weight;
  return d;
}

}  // namespace python
}  // namespace detection
}  // namespace wind_turbine_inspection
