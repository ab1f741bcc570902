// Python bindings of line_geometry.h: the module wind_turbine_inspection._line_geometry, which hub.py
// and grouping.py call. Segments come as N x 4 float arrays (u1, v1, u2, v2), points as pairs.
#include "wind_turbine_inspection/detection/line_geometry.h"

#include "python_arrays.h"

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <array>
#include <stdexcept>
#include <string>
#include <vector>

namespace py = pybind11;
namespace detection = wind_turbine_inspection::detection;

namespace {

using detection::python::ByteArray;
using detection::python::DoubleArray;
using detection::python::segmentsOf;

std::vector<cv::Point2d> pointsOf(const DoubleArray& array, const char* name) {
  if (array.size() == 0) return {};
  if (array.size() % 2 != 0) throw std::invalid_argument(std::string(name) + ": expected pairs (u, v)");
  std::vector<cv::Point2d> points(static_cast<size_t>(array.size() / 2));
  const double* data = array.data();
  for (size_t k = 0; k < points.size(); ++k) points[k] = {data[2 * k], data[2 * k + 1]};
  return points;
}

cv::Point2d pointOf(const std::array<double, 2>& p) { return {p[0], p[1]}; }

py::array_t<double> pair(const cv::Point2d& p) {
  py::array_t<double> out(2);
  out.mutable_at(0) = p.x;
  out.mutable_at(1) = p.y;
  return out;
}

py::list voteHubs(const DoubleArray& segments, const ByteArray& mask, double min_cross_deg, double cell_px, int count,
                  double separation_px, double near_px) {
  const cv::Mat borrowed = detection::python::borrowMask(mask, "mask");
  detection::HubVoteParameters parameters;
  parameters.min_cross_deg = min_cross_deg;
  parameters.cell_px = cell_px;
  parameters.count = count;
  parameters.separation_px = separation_px;
  parameters.near_px = near_px;
  py::list guesses;
  for (const cv::Point2d& g : detection::voteHubs(segmentsOf(segments), borrowed, parameters))
    guesses.append(py::make_tuple(g.x, g.y));
  return guesses;
}

py::object edgeAxis(const DoubleArray& segments, const std::array<double, 2>& axis_point,
                    const std::array<double, 2>& axis_direction) {
  const auto line = detection::edgeAxis(segmentsOf(segments), pointOf(axis_point), pointOf(axis_direction));
  if (!line) return py::none();
  return py::make_tuple(pair(line->point), pair(line->direction));
}

py::tuple intersectLines(const DoubleArray& points, const DoubleArray& directions, const DoubleArray& weights,
                         bool least_squares, double outlier_px) {
  const std::vector<cv::Point2d> p = pointsOf(points, "points"), d = pointsOf(directions, "directions");
  if (p.size() != d.size() || static_cast<size_t>(weights.size()) != p.size())
    throw std::invalid_argument("intersect_lines: one point, direction and weight per line");
  std::vector<detection::Line> lines(p.size());
  for (size_t k = 0; k < p.size(); ++k) lines[k] = {p[k], d[k]};
  const std::vector<double> w(weights.data(), weights.data() + weights.size());
  const detection::LinesMeeting meeting = detection::intersectLines(lines, w, least_squares, outlier_px);
  py::array_t<double> residuals(static_cast<py::ssize_t>(meeting.residuals.size()), meeting.residuals.data());
  return py::make_tuple(meeting.hub ? py::object(pair(*meeting.hub)) : py::object(py::none()), residuals);
}

// arms: one row (has_axis, axis_u, axis_v, root_width, length, extent) per arm
py::list assignSegments(const DoubleArray& segments, const std::array<double, 2>& hub, const DoubleArray& arms,
                        double arm_margin_rad, double radial_tolerance, double max_edge_turn_rad) {
  std::vector<detection::ArmCone> cones;
  if (arms.size() > 0) {
    if (arms.ndim() != 2 || arms.shape(1) != 6) throw std::invalid_argument("arms: expected an N x 6 array");
    auto view = arms.unchecked<2>();
    for (py::ssize_t k = 0; k < arms.shape(0); ++k) {
      detection::ArmCone cone;
      cone.has_axis = view(k, 0) != 0.0;
      cone.axis_direction = {view(k, 1), view(k, 2)};
      cone.root_width = view(k, 3);
      cone.length = view(k, 4);
      cone.extent = view(k, 5);
      cones.push_back(cone);
    }
  }
  py::list out;
  for (const detection::ArmEdges& edges :
       detection::assignSegments(segmentsOf(segments), pointOf(hub), cones, arm_margin_rad, radial_tolerance,
                                 max_edge_turn_rad)) {
    if (!edges.assigned) {
      out.append(py::none());
      continue;
    }
    py::array_t<py::ssize_t> ids(static_cast<py::ssize_t>(edges.segment_ids.size()));
    for (size_t k = 0; k < edges.segment_ids.size(); ++k) ids.mutable_at(k) = edges.segment_ids[k];
    out.append(py::make_tuple(ids, edges.edge_length));
  }
  return out;
}

}  // namespace

PYBIND11_MODULE(_line_geometry, m) {
  m.doc() = "Where the detector's lines meet: hub vote, segments per arm, edge axes, axes' meeting point.";
  m.def("within_distance", &detection::withinDistance, py::arg("dx"), py::arg("dy"), py::arg("radius"),
        "Whether the C library's hypot(dx, dy) <= radius (line_geometry.h).");
  m.def("vote_hubs", &voteHubs, py::arg("segments"), py::arg("mask"), py::arg("min_cross_deg"), py::arg("cell_px"),
        py::arg("count"), py::arg("separation_px"), py::arg("near_px"),
        "Hub guesses [(u, v)], best first, from the segments' pairwise intersections on the mask.");
  m.def("edge_axis", &edgeAxis, py::arg("segments"), py::arg("axis_point"), py::arg("axis_direction"),
        "(point, unit direction) of the bisector of the blade's two edge lines, or None.");
  m.def("intersect_lines", &intersectLines, py::arg("points"), py::arg("directions"), py::arg("weights"),
        py::arg("least_squares"), py::arg("outlier_px"),
        "(hub or None, residuals): where the lines meet, the outlier dropped.");
  m.def("assign_segments", &assignSegments, py::arg("segments"), py::arg("hub"), py::arg("arms"),
        py::arg("arm_margin_rad"), py::arg("radial_tolerance"), py::arg("max_edge_turn_rad"),
        "Per arm (rows: has_axis, axis_u, axis_v, root_width, length, extent): (segment ids, edge length) or None.");
}
