// Python bindings of segmentation_filters.h (with noise_estimate.h and mask_morphology.h): the module
// wind_turbine_inspection._segmentation_filters, which segmentation.py and detector.py call. Inputs are
// borrowed (a non-contiguous view is copied once by pybind11); results come back as new uint8 arrays.
#include "wind_turbine_inspection/detection/heap_policy.h"
#include "wind_turbine_inspection/detection/lab_conversion.h"
#include "wind_turbine_inspection/detection/mask_morphology.h"
#include "wind_turbine_inspection/detection/noise_estimate.h"
#include "wind_turbine_inspection/detection/segmentation_filters.h"
#include "wind_turbine_inspection/detection/segmentation_statistics.h"

#include "python_arrays.h"

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace py = pybind11;
namespace detection = wind_turbine_inspection::detection;

namespace {

using detection::python::borrowMask;
using detection::python::borrowRgb;
using detection::python::ByteArray;
using detection::python::toArray;

py::tuple hsvInRange(const ByteArray& rgb, int presmooth, const std::array<int, 3>& low,
                     const std::array<int, 3>& high, int max_blue_excess) {
  cv::Mat mask, neutral;
  detection::hsvInRange(borrowRgb(rgb, "rgb"), presmooth, low, high, max_blue_excess, mask, neutral);
  return py::make_tuple(toArray(mask), neutral.empty() ? py::object(py::none()) : py::object(toArray(neutral)));
}

py::tuple labChannel(const ByteArray& rgb, int presmooth, int channel, const std::optional<ByteArray>& ignore) {
  const cv::Mat image = borrowRgb(rgb, "rgb");
  const cv::Mat ignored = ignore ? borrowMask(*ignore, "ignore") : cv::Mat();
  cv::Mat plane;
  std::vector<int> histogram, lightness;
  detection::labChannel(image, presmooth, channel, ignored, plane, histogram, lightness);
  return py::make_tuple(toArray(plane), py::array_t<int>(static_cast<py::ssize_t>(histogram.size()), histogram.data()),
                        py::array_t<int>(static_cast<py::ssize_t>(lightness.size()), lightness.data()));
}

py::array_t<uint8_t> rgbToLab(const ByteArray& rgb, bool vectorised) {
  const cv::Mat lab = detection::rgbToLab(borrowRgb(rgb, "rgb"), vectorised);
  py::array_t<uint8_t> out({static_cast<py::ssize_t>(lab.rows), static_cast<py::ssize_t>(lab.cols), py::ssize_t{3}});
  for (int y = 0; y < lab.rows; ++y)
    std::copy(lab.ptr<uint8_t>(y), lab.ptr<uint8_t>(y) + 3 * lab.cols, out.mutable_data(y, 0, 0));
  return out;
}

py::array_t<uint8_t> smoothPixels(const ByteArray& rgb, int size, double max_step) {
  return toArray(detection::smoothPixels(borrowRgb(rgb, "rgb"), size, max_step));
}

py::array_t<uint8_t> smoothPixelsWhere(const ByteArray& rgb, const ByteArray& where, int size, double max_step) {
  return toArray(detection::smoothPixelsWhere(borrowRgb(rgb, "rgb"), borrowMask(where, "where"), size, max_step));
}

py::array_t<uint8_t> removeSpeckle(const ByteArray& mask, const ByteArray& core, int size, int min_level, bool grow) {
  return toArray(detection::removeSpeckle(borrowMask(mask, "mask"), borrowMask(core, "core"), size, min_level, grow));
}

py::array_t<int> channelHistogram(const ByteArray& image, int channel) {
  const std::vector<int> counts = detection::channelHistogram(borrowRgb(image, "image"), channel);
  return py::array_t<int>(static_cast<py::ssize_t>(counts.size()), counts.data());
}

py::array_t<uint8_t> removeClippedGlow(const ByteArray& rgb, const ByteArray& mask, int max_excess,
                                       double min_fraction, int cast_reference, double split_max_green_share) {
  return toArray(detection::removeClippedGlow(borrowRgb(rgb, "rgb"), borrowMask(mask, "mask"), max_excess, min_fraction,
                                              cast_reference, split_max_green_share));
}

py::array_t<uint8_t> removeSmallComponents(const ByteArray& mask, int min_area) {
  return toArray(detection::removeSmallComponents(borrowMask(mask, "mask"), min_area));
}

py::tuple horizontalRuns(const ByteArray& mask, int run) {
  std::vector<int> kept, runs;
  detection::horizontalRuns(borrowMask(mask, "mask"), run, kept, runs);
  return py::make_tuple(py::array_t<int>(static_cast<py::ssize_t>(kept.size()), kept.data()),
                        py::array_t<int>(static_cast<py::ssize_t>(runs.size()), runs.data()));
}

py::array_t<uint8_t> dilate3x3(const ByteArray& mask) {
  return toArray(detection::dilate3x3(borrowMask(mask, "mask")));
}

py::array_t<uint8_t> closeWithEllipse(const ByteArray& mask, int size) {
  return toArray(detection::closeWithEllipse(borrowMask(mask, "mask"), size));
}

py::tuple otsuOfHistogram(const py::array_t<double, py::array::c_style | py::array::forcecast>& histogram) {
  if (histogram.ndim() != 1 || histogram.shape(0) != 256)
    throw std::invalid_argument("otsu_of_histogram: expected 256 counts");
  std::array<double, 256> counts;
  std::copy(histogram.data(), histogram.data() + 256, counts.begin());
  const detection::OtsuSplit split = detection::otsuOfHistogram(counts);
  return py::make_tuple(static_cast<double>(split.threshold), split.separation);
}

py::tuple commonestBorderColour(const ByteArray& rgb) {
  const detection::BorderColour colour = detection::commonestBorderColour(borrowRgb(rgb, "rgb"));
  return py::make_tuple(py::make_tuple(colour.rgb[0], colour.rgb[1], colour.rgb[2]), colour.count, colour.pixels);
}

double noiseSigma(const ByteArray& rgb, int step, int block, double quantile) {
  return detection::noiseSigma(borrowRgb(rgb, "rgb"), step, block, quantile);
}

}  // namespace

PYBIND11_MODULE(_segmentation_filters, m) {
  m.doc() = "The colour segmentation's per-pixel filters, one pass each (segmentation_filters.h).";
  m.def("keep_freed_memory", [] { return detection::keepFreedMemory(); },
        "Keep the frames' freed buffers in the process's heap (heap_policy.h); whether it could be set.");
  m.def("hsv_in_range", &hsvInRange, py::arg("rgb"), py::arg("presmooth"), py::arg("low"), py::arg("high"),
        py::arg("max_blue_excess"),
        "(mask, neutral or None): HSV thresholds after a box filter; neutral: blue - red <= max_blue_excess.");
  m.def("lab_channel", &labChannel, py::arg("rgb"), py::arg("presmooth"), py::arg("channel"),
        py::arg("ignore") = py::none(),
        "(plane, histogram, L's histogram): one channel of cv2.COLOR_RGB2Lab after a box filter; "
        "the pixels set in `ignore` are left out of the histograms.");
  m.def("rgb_to_lab", &rgbToLab, py::arg("rgb"), py::arg("vectorised") = true,
        "cv2.COLOR_RGB2Lab's bytes by OpenCV's fixed point (lab_conversion.h); vectorised False: pixel by pixel.");
  m.def("otsu_of_histogram", &otsuOfHistogram, py::arg("histogram"),
        "(threshold, separation): Otsu's split of 256 counts, the low class <= threshold (segmentation_statistics.h).");
  m.def("commonest_border_colour", &commonestBorderColour, py::arg("rgb"),
        "((r, g, b), count, pixels): the commonest colour of the image's first and last rows and columns.");
  m.def("smooth_pixels", &smoothPixels, py::arg("rgb"), py::arg("size"), py::arg("max_step"),
        "255 where the grey level's mean step over `size` pixels in one of four directions is <= max_step.");
  m.def("smooth_pixels_where", &smoothPixelsWhere, py::arg("rgb"), py::arg("where"), py::arg("size"),
        py::arg("max_step"), "smooth_pixels only where `where` is set (0 elsewhere), pixel by pixel.");
  m.def("remove_speckle", &removeSpeckle, py::arg("mask"), py::arg("core"), py::arg("size"), py::arg("min_level"),
        py::arg("grow"), "The mask kept near windows of the core at least min_level full (and, grown, what joins them).");
  m.def("channel_histogram", &channelHistogram, py::arg("image"), py::arg("channel"),
        "How many pixels of an H x W x 3 uint8 image take each level (256 counts) in the channel.");
  m.def("remove_clipped_glow", &removeClippedGlow, py::arg("rgb"), py::arg("mask"), py::arg("max_excess"),
        py::arg("min_fraction"), py::arg("cast_reference") = 255, py::arg("split_max_green_share") = 0.0,
        "The mask without the clipped blue glow when it is more than min_fraction of it (the bound raised by a blue "
        "cast; split by green minus red when at most split_max_green_share of the blue-clipped pixels clip in green).");
  m.def("remove_small_components", &removeSmallComponents, py::arg("mask"), py::arg("min_area"),
        "The mask without its 8-connected pieces of fewer than min_area pixels.");
  m.def("noise_sigma", &noiseSigma, py::arg("rgb"), py::arg("step"), py::arg("block"),
        py::arg("quantile"), "The noise sigma of an RGB uint8 image's grey level, in grey levels (noise_estimate.h).");
  m.def("dilate3x3", &dilate3x3, py::arg("mask"),
        "cv2.dilate(mask, np.ones((3, 3), np.uint8)) of a uint8 image (mask_morphology.h).");
  m.def("close_with_ellipse", &closeWithEllipse, py::arg("mask"), py::arg("size"),
        "cv2.morphologyEx(mask, MORPH_CLOSE, the (size x size) ellipse) of a 0 / 255 mask, bit for bit (size odd).");
  m.def("horizontal_runs", &horizontalRuns, py::arg("mask"), py::arg("run"),
        "(kept, runs) per row of the mask opened by a 1 x run line: its pixels and its runs.");
}
