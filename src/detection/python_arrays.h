// numpy arrays as cv::Mat and back, for the detection modules' pybind11 bindings (*_python.cpp).
// Arrays are borrowed, not copied in (a non-contiguous or other-typed array is converted once by
// pybind11's forcecast); results go out as numpy arrays over OpenCV's buffers (toArray).
#pragma once

#include <opencv2/core.hpp>
#include <pybind11/numpy.h>

#include <algorithm>
#include <stdexcept>
#include <string>
#include <vector>

namespace wind_turbine_inspection {
namespace detection {
namespace python {

using ByteArray = pybind11::array_t<uint8_t, pybind11::array::c_style | pybind11::array::forcecast>;
using DoubleArray = pybind11::array_t<double, pybind11::array::c_style | pybind11::array::forcecast>;

// an N x 4 array of segments (u1, v1, u2, v2) as a vector (line_geometry.h's SegmentPx); none for an empty one
inline std::vector<cv::Vec4d> segmentsOf(const DoubleArray& array) {
  if (array.size() == 0) return {};
  if (array.ndim() != 2 || array.shape(1) != 4) throw std::invalid_argument("segments: expected an N x 4 array");
  std::vector<cv::Vec4d> segments(static_cast<size_t>(array.shape(0)));
  auto view = array.unchecked<2>();
  for (pybind11::ssize_t k = 0; k < array.shape(0); ++k) segments[k] = {view(k, 0), view(k, 1), view(k, 2), view(k, 3)};
  return segments;
}

// an H x W uint8 array as a CV_8U Mat over its data
inline cv::Mat borrowMask(const ByteArray& array, const char* name) {
  if (array.ndim() != 2) throw std::invalid_argument(std::string(name) + ": expected an H x W uint8 array (2-D)");
  return cv::Mat(static_cast<int>(array.shape(0)), static_cast<int>(array.shape(1)), CV_8U,
                 const_cast<uint8_t*>(array.data()), static_cast<size_t>(array.strides(0)));
}

// an H x W x 3 uint8 array as a CV_8UC3 Mat over its data
inline cv::Mat borrowRgb(const ByteArray& array, const char* name) {
  if (array.ndim() != 3 || array.shape(2) != 3)
    throw std::invalid_argument(std::string(name) + ": expected an H x W x 3 uint8 array");
  return cv::Mat(static_cast<int>(array.shape(0)), static_cast<int>(array.shape(1)), CV_8UC3,
                 const_cast<uint8_t*>(array.data()), static_cast<size_t>(array.strides(0)));
}

// a CV_8U Mat as an H x W uint8 array: its own buffer when OpenCV allocated it (the array holds a
// reference to it, nothing is copied: copying a detection's masks out was a tenth of its memory
// traffic), a copy when it borrows memory it does not own (an input array's)
inline pybind11::array_t<uint8_t> toArray(const cv::Mat& image) {
  if (image.type() != CV_8U) throw std::invalid_argument("toArray: expected a CV_8U image");
  const pybind11::ssize_t rows = image.rows, cols = image.cols;
  if (image.u != nullptr && image.dims == 2) {
    auto* owner = new cv::Mat(image);
    pybind11::capsule release(owner, [](void* held) { delete static_cast<cv::Mat*>(held); });
    return pybind11::array_t<uint8_t>({rows, cols}, {static_cast<pybind11::ssize_t>(image.step[0]), pybind11::ssize_t{1}},
                                      image.data, release);
  }
  pybind11::array_t<uint8_t> out({rows, cols});
  for (int y = 0; y < image.rows; ++y)
    std::copy(image.ptr<uint8_t>(y), image.ptr<uint8_t>(y) + image.cols, out.mutable_data(y, 0));
  return out;
}

}  // namespace python
}  // namespace detection
}  // namespace wind_turbine_inspection
