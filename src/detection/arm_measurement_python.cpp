// Python bindings of arm_measurement.h: the module wind_turbine_inspection._arm_measurement, which
// grouping.py calls with its PolarView's arrays. Arrays are borrowed, never copied in.
#include "wind_turbine_inspection/detection/arm_measurement.h"

#include "python_arm_fields.h"
#include "python_arrays.h"

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <stdexcept>

namespace py = pybind11;
using wind_turbine_inspection::detection::ArmParameters;
using wind_turbine_inspection::detection::PolarImage;

namespace {

using wind_turbine_inspection::detection::python::armFields;
using wind_turbine_inspection::detection::python::borrowMask;
using wind_turbine_inspection::detection::python::ByteArray;
using wind_turbine_inspection::detection::python::toArray;
using wind_turbine_inspection::detection::python::DoubleArray;

py::list measureArms(const ByteArray& samples, const ByteArray& binary, const DoubleArray& reach, double hub_u,
                     double hub_v, double disk_radius, double step, double radius_step, int image_width,
                     int image_height, double min_ray_px, double min_length_px, double arm_margin_rad,
                     double width_jump, double root_fraction, double tip_fraction, double scale,
                     double width_bulge_px, double min_taper) {
  PolarImage view;
  view.samples = borrowMask(samples, "samples");
  view.binary = borrowMask(binary, "binary");
  if (view.samples.size() != view.binary.size()) throw std::invalid_argument("samples and binary differ in shape");
  if (reach.ndim() != 1 || reach.shape(0) != view.samples.rows)
    throw std::invalid_argument("reach: expected one value per ray (row)");
  if (!(step > 0.0) || !(radius_step > 0.0)) throw std::invalid_argument("step and radius_step must be positive");
  view.reach.assign(reach.data(), reach.data() + reach.shape(0));
  view.hub_u = hub_u;
  view.hub_v = hub_v;
  view.disk_radius = disk_radius;
  view.step = step;
  view.radius_step = radius_step;
  view.image_width = image_width;
  view.image_height = image_height;
  ArmParameters p;
  p.min_ray_px = min_ray_px;
  p.min_length_px = min_length_px;
  p.arm_margin_rad = arm_margin_rad;
  p.width_jump = width_jump;
  p.width_bulge_px = width_bulge_px;
  p.min_taper = min_taper;
  p.root_fraction = root_fraction;
  p.tip_fraction = tip_fraction;
  p.scale = scale;
  py::list out;
  for (const auto& arm : wind_turbine_inspection::detection::measureArms(view, p)) out.append(armFields(arm));
  return out;
}

py::tuple viewArrays(const PolarImage& view) {
  return py::make_tuple(toArray(view.samples), toArray(view.binary),
                        py::array_t<double>(static_cast<py::ssize_t>(view.reach.size()), view.reach.data()));
}

py::tuple samplePolar(const ByteArray& mask, double hub_u, double hub_v, double radius, int columns, int rays, int start,
                      int gap) {
  PolarImage view;
  wind_turbine_inspection::detection::samplePolar(borrowMask(mask, "mask"), {hub_u, hub_v}, radius, columns, rays, start,
                                                  gap, view);
  return viewArrays(view);
}

py::tuple samplePolarForArms(const ByteArray& mask, double hub_u, double hub_v, double radius, int columns, int rays,
                             int start, int gap, double disk_radius, double min_ray_px, double arm_margin_rad) {
  PolarImage view;
  ArmParameters p;
  p.min_ray_px = min_ray_px;
  p.arm_margin_rad = arm_margin_rad;
  wind_turbine_inspection::detection::samplePolarForArms(borrowMask(mask, "mask"), {hub_u, hub_v}, radius, columns, rays,
                                                         start, gap, disk_radius, p, view);
  return viewArrays(view);
}

double hubBlobRadius(const ByteArray& mask, double hub_u, double hub_v, int window) {
  return wind_turbine_inspection::detection::hubBlobRadius(borrowMask(mask, "mask"), {hub_u, hub_v}, window);
}

py::tuple traceTip(const ByteArray& mask, double tip_u, double tip_v, double hub_u, double hub_v,
                   const py::object& full_direction, const py::object& centre_line, double far_width, double step_px,
                   int max_steps) {
  cv::Point2d full(0.0, 0.0);
  if (!full_direction.is_none()) {
    const auto d = full_direction.cast<DoubleArray>();
    if (d.size() != 2) throw std::invalid_argument("full_direction: expected 2 values");
    full = {d.data()[0], d.data()[1]};
  }
  std::vector<cv::Point2d> line;
  if (!centre_line.is_none()) {
    const auto c = centre_line.cast<DoubleArray>();
    if (c.ndim() != 2 || c.shape(1) != 2) throw std::invalid_argument("centre_line: expected an N x 2 array");
    for (py::ssize_t i = 0; i < c.shape(0); ++i) line.emplace_back(c.at(i, 0), c.at(i, 1));
  }
  const cv::Point2d tip = wind_turbine_inspection::detection::traceTip(
      borrowMask(mask, "mask"), {tip_u, tip_v}, {hub_u, hub_v}, full, line, far_width, step_px, max_steps);
  return py::make_tuple(tip.x, tip.y);
}

}  // namespace

PYBIND11_MODULE(_arm_measurement, m) {
  m.doc() = "The detector's arm measurement on the polar image and its tip walk (arm_measurement.h).";
  m.def("measure_arms", &measureArms, py::arg("samples"), py::arg("binary"), py::arg("reach"), py::arg("hub_u"),
        py::arg("hub_v"), py::arg("disk_radius"), py::arg("step"), py::arg("radius_step"), py::arg("image_width"),
        py::arg("image_height"), py::arg("min_ray_px"), py::arg("min_length_px"), py::arg("arm_margin_rad"),
        py::arg("width_jump"), py::arg("root_fraction"), py::arg("tip_fraction"), py::arg("scale"),
        py::arg("width_bulge_px") = 0.0, py::arg("min_taper") = 0.0);
  m.def("sample_polar", &samplePolar, py::arg("mask"), py::arg("hub_u"), py::arg("hub_v"), py::arg("radius"),
        py::arg("columns"), py::arg("rays"), py::arg("start"), py::arg("gap"),
        "(samples, binary, reach): the mask's polar view round the hub, rows counter-clockwise, and each ray's reach.");
  m.def("sample_polar_for_arms", &samplePolarForArms, py::arg("mask"), py::arg("hub_u"), py::arg("hub_v"),
        py::arg("radius"), py::arg("columns"), py::arg("rays"), py::arg("start"), py::arg("gap"), py::arg("disk_radius"),
        py::arg("min_ray_px"), py::arg("arm_margin_rad"),
        "sample_polar's (samples, binary, reach) with only the samples measure_arms reads with these parameters "
        "(the rest 0, the columns past the last dropped).");
  m.def("hub_blob_radius", &hubBlobRadius, py::arg("mask"), py::arg("hub_u"), py::arg("hub_v"), py::arg("window") = 48,
        "The distance from the hub to the nearest background pixel of its blob (0 off the mask).");
  m.def("trace_tip", &traceTip, py::arg("mask"), py::arg("tip_u"), py::arg("tip_v"), py::arg("hub_u"),
        py::arg("hub_v"), py::arg("full_direction"), py::arg("centre_line"), py::arg("far_width"),
        py::arg("step_px") = 2.0, py::arg("max_steps") = 2000);
}
