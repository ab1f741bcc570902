// Python bindings of edge_segments.h, probabilistic_hough.h, standard_hough.h and area_shrink.h: the module
// wind_turbine_inspection._edge_segments, which lines.py calls. Segments are N x 4 float32 arrays
// (u1, v1, u2, v2), lines N x 2 (rho, theta).
#include "wind_turbine_inspection/detection/area_shrink.h"
#include "wind_turbine_inspection/detection/edge_segments.h"
#include "wind_turbine_inspection/detection/probabilistic_hough.h"
#include "wind_turbine_inspection/detection/standard_hough.h"

#include "python_arrays.h"

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <stdexcept>
#include <vector>

namespace py = pybind11;
namespace detection = wind_turbine_inspection::detection;

namespace {

using FloatArray = py::array_t<float, py::array::c_style | py::array::forcecast>;
using detection::python::borrowMask;
using detection::python::ByteArray;
using detection::python::toArray;

template <int N>
std::vector<cv::Vec<float, N>> rowsOf(const FloatArray& array, const char* what) {
  if (array.size() == 0) return {};
  if (array.ndim() != 2 || array.shape(1) != N) throw std::invalid_argument(what);
  std::vector<cv::Vec<float, N>> rows(static_cast<size_t>(array.shape(0)));
  const float* data = array.data();
  for (size_t k = 0; k < rows.size(); ++k)
    for (int j = 0; j < N; ++j) rows[k][j] = data[N * k + j];
  return rows;
}

py::array_t<float> segmentsArray(const std::vector<cv::Vec4f>& segments) {
  py::array_t<float> out({static_cast<py::ssize_t>(segments.size()), static_cast<py::ssize_t>(4)});
  float* data = out.mutable_data();
  for (size_t k = 0; k < segments.size(); ++k)
    for (int j = 0; j < 4; ++j) data[4 * k + j] = segments[k][j];
  return out;
}

py::array_t<float> houghRuns(const ByteArray& edges, const FloatArray& lines, int max_lines, double max_gap_px,
                             double min_length_px) {
  detection::HoughRunParameters parameters;
  parameters.max_lines = max_lines;
  parameters.max_gap_px = max_gap_px;
  parameters.min_length_px = min_length_px;
  return segmentsArray(
      detection::houghRuns(borrowMask(edges, "edges"), rowsOf<2>(lines, "lines: expected an N x 2 array"), parameters));
}

py::array_t<float> refineSegments(const ByteArray& edges, const FloatArray& segments) {
  return segmentsArray(
      detection::refineSegments(borrowMask(edges, "edges"), rowsOf<4>(segments, "segments: expected an N x 4 array")));
}

py::array_t<float> probabilisticHough(const ByteArray& edges, double rho_px, double theta_rad, int threshold,
                                      double min_length_px, double max_gap_px) {
  detection::ProbabilisticHoughParameters parameters;
  parameters.rho_px = rho_px;
  parameters.theta_rad = theta_rad;
  parameters.threshold = threshold;
  parameters.min_length_px = min_length_px;
  parameters.max_gap_px = max_gap_px;
  const std::vector<cv::Vec4i> found = detection::probabilisticHough(borrowMask(edges, "edges"), parameters);
  std::vector<cv::Vec4f> segments(found.begin(), found.end());
  return segmentsArray(segments);
}

// N x 2 float32 (rho, theta), as cv2.HoughLines' N x 1 x 2 reshaped
py::array_t<float> standardHough(const ByteArray& edges, double rho_px, double theta_rad, int threshold) {
  const std::vector<cv::Vec2f> found =
      detection::standardHough(borrowMask(edges, "edges"), rho_px, theta_rad, threshold);
  py::array_t<float> out({static_cast<py::ssize_t>(found.size()), static_cast<py::ssize_t>(2)});
  auto view = out.mutable_unchecked<2>();
  for (size_t k = 0; k < found.size(); ++k) {
    view(k, 0) = found[k][0];
    view(k, 1) = found[k][1];
  }
  return out;
}

py::array_t<uint8_t> shrinkByArea(const ByteArray& image, int width, int height) {
  return toArray(detection::shrinkByArea(borrowMask(image, "image"), cv::Size(width, height)));
}

}  // namespace

PYBIND11_MODULE(_edge_segments, m) {
  m.doc() = "Segments from an edge image: Hough lines cut into runs, segments re-fitted (edge_segments.h).";
  m.def("hough_runs", &houghRuns, py::arg("edges"), py::arg("lines"), py::arg("max_lines"), py::arg("max_gap_px"),
        py::arg("min_length_px"), "Segments (N x 4 float32): the runs of edge pixels along the distinct lines.");
  m.def("refine_segments", &refineSegments, py::arg("edges"), py::arg("segments"),
        "The segments re-fitted to the edge pixels near them (N x 4 float32).");
  m.def("standard_hough", &standardHough, py::arg("edges"), py::arg("rho_px"), py::arg("theta_rad"),
        py::arg("threshold"),
        "cv2.HoughLines' (rho, theta) lines, strongest first, in its order (N x 2 float32; standard_hough.h).");
  m.def("probabilistic_hough", &probabilisticHough, py::arg("edges"), py::arg("rho_px"), py::arg("theta_rad"),
        py::arg("threshold"), py::arg("min_length_px"), py::arg("max_gap_px"),
        "cv2.HoughLinesP's segments, in its order (N x 4 float32; probabilistic_hough.h).");
  m.def("shrink_by_area", &shrinkByArea, py::arg("image"), py::arg("width"), py::arg("height"),
        "cv2.resize(image, (width, height), interpolation=cv2.INTER_AREA) of an H x W uint8 image (area_shrink.h).");
}
