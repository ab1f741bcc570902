#include "wind_turbine_inspection/detection/mask_morphology.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <initializer_list>
#include <stdexcept>
#include <vector>

namespace wind_turbine_inspection {
namespace detection {
namespace {

constexpr int kMaxEllipse = 255;  // the largest element closeWithEllipse takes (its row distances are 8-bit)

// The dilation of the pixels where `set(value)` holds, nothing set beyond the image: 255 where, for
// some element row i, image row y + i - size / 2 has such a pixel within half_widths[i] columns
template <typename IsSet>
cv::Mat dilateByRows(const cv::Mat& mask, const std::vector<int>& half_widths, IsSet set) {
  const int rows = mask.rows, cols = mask.cols, size = static_cast<int>(half_widths.size());
  // per pixel the distance along its row to the nearest set pixel, 255 for none within 254
  cv::Mat distance(rows, cols, CV_8U);
  for (int y = 0; y < rows; ++y) {
    const uint8_t* in = mask.ptr<uint8_t>(y);
    uint8_t* out = distance.ptr<uint8_t>(y);
    int d = 255;
    for (int x = 0; x < cols; ++x) {
      d = set(in[x]) ? 0 : std::min(d + 1, 255);
      out[x] = static_cast<uint8_t>(d);
    }
    d = 255;
    for (int x = cols - 1; x >= 0; --x) {
      d = set(in[x]) ? 0 : std::min(d + 1, 255);
      out[x] = static_cast<uint8_t>(std::min<int>(out[x], d));
    }
  }
  cv::Mat dilated = cv::Mat::zeros(rows, cols, CV_8U);
  for (int y = 0; y < rows; ++y) {
    uint8_t* __restrict out = dilated.ptr<uint8_t>(y);
    for (int i = 0; i < size; ++i) {
      const int source = y + i - size / 2;
      if (half_widths[i] < 0 || source < 0 || source >= rows) continue;
      const uint8_t* __restrict near = distance.ptr<uint8_t>(source);
      const uint8_t reach = static_cast<uint8_t>(half_widths[i]);
      for (int x = 0; x < cols; ++x) out[x] |= near[x] <= reach ? 255 : 0;
    }
  }
  return dilated;
}

}  // namespace

std::vector<int> ellipseHalfWidths(int size) {
  const cv::Mat element = cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(size, size));
  std::vector<int> half_widths(size, -1);
  for (int i = 0; i < size; ++i) {
    const uint8_t* row = element.ptr<uint8_t>(i);
    const int first = static_cast<int>(std::find_if(row, row + size, [](uint8_t v) { return v != 0; }) - row);
    if (first == size) continue;
    int last = size - 1;
    while (!row[last]) --last;
    if (first != size - 1 - last || std::count(row + first, row + last + 1, 0) != 0)
      throw std::logic_error("ellipseHalfWidths: OpenCV's ellipse row is not a centred run");
    half_widths[i] = size / 2 - first;
  }
  return half_widths;
}

cv::Mat closeWithEllipse(const cv::Mat& mask, int size) {
  if (mask.type() != CV_8U || mask.empty()) throw std::invalid_argument("closeWithEllipse: expected a uint8 mask");
  if (size < 1 || size > kMaxEllipse || size % 2 == 0)
    throw std::invalid_argument("closeWithEllipse: the size is odd, 1..255");
  const std::vector<int> half_widths = ellipseHalfWidths(size);
  const cv::Mat dilated = dilateByRows(mask, half_widths, [](uint8_t v) { return v != 0; });
  // the erosion is the dilation of what is unset, beyond the image nothing unset (OpenCV's border
  // for an erosion is the largest value): the closing is what that leaves
  cv::Mat closed = dilateByRows(dilated, half_widths, [](uint8_t v) { return v == 0; });
  cv::bitwise_not(closed, closed);
  return closed;
}

cv::Mat closeAround(const cv::Mat& mask, const cv::Point2d& point, double size) {
  // Python's int(round(x)): half to even, as nearbyint in the default rounding mode
  const int k = static_cast<int>(std::nearbyint(size)) | 1;
  if (k < 3) return mask;
  const int half = 3 * k;
  const int u = static_cast<int>(std::nearbyint(point.x)), v = static_cast<int>(std::nearbyint(point.y));
  const int x0 = std::max(0, u - half), y0 = std::max(0, v - half);
  const int x1 = std::min(mask.cols, u + half + 1), y1 = std::min(mask.rows, v + half + 1);
  if (x1 - x0 < k || y1 - y0 < k) return mask;
  cv::Mat out = mask.clone();
  const cv::Rect window(x0, y0, x1 - x0, y1 - y0);
  if (k <= kMaxEllipse) {
    closeWithEllipse(mask(window), k).copyTo(out(window));
  } else {
    // cv::morphologyEx on a copy: on a view of the mask it would read the pixels beyond the window as
    // its border, where the detector's numpy window had none
    cv::Mat closed;
    cv::morphologyEx(mask(window).clone(), closed, cv::MORPH_CLOSE,
                     cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(k, k)));
    closed.copyTo(out(window));
  }
  return out;
}

cv::Mat closeHub(const cv::Mat& mask, const cv::Point2d& hub, double size) {
  cv::Mat closed = closeAround(mask, hub, size);
  for (double factor : {1.5, 2.0, 2.5}) {
    if (maskNear(closed, hub, 1)) break;
    closed = closeAround(mask, hub, factor * size);
  }
  return closed;
}

bool maskNear(const cv::Mat& mask, const cv::Point2d& point, int radius) {
  const double u = point.x, v = point.y;
  if (!std::isfinite(u) || !std::isfinite(v)) return false;
  if (!(-radius <= u && u < mask.cols + radius && -radius <= v && v < mask.rows + radius)) return false;
  // Python's int(): towards zero
  const int x0 = std::max(0, static_cast<int>(u) - radius), y0 = std::max(0, static_cast<int>(v) - radius);
  const int x1 = std::min(mask.cols, static_cast<int>(u) + radius + 1);
  const int y1 = std::min(mask.rows, static_cast<int>(v) + radius + 1);
  if (x1 <= x0 || y1 <= y0) return false;
  return cv::countNonZero(mask(cv::Rect(x0, y0, x1 - x0, y1 - y0))) > 0;
}

cv::Mat dilate3x3(const cv::Mat& mask) {
  if (mask.type() != CV_8U) throw std::invalid_argument("dilate3x3: expected a uint8 image");
  cv::Mat out(mask.size(), CV_8U);
  if (mask.empty()) return out;
  const int rows = mask.rows, cols = mask.cols;
  // each row's maxima of three along it (the row's ends: of two, or the pixel alone), then of three rows
  std::vector<uint8_t> across(3 * static_cast<size_t>(cols));
  auto acrossRow = [&](int y) -> const uint8_t* {
    uint8_t* __restrict m = across.data() + static_cast<size_t>(y % 3) * cols;
    const uint8_t* __restrict in = mask.ptr<uint8_t>(y);
    if (cols == 1) {
      m[0] = in[0];
      return m;
    }
    m[0] = std::max(in[0], in[1]);
    for (int x = 1; x + 1 < cols; ++x) m[x] = std::max(in[x - 1], std::max(in[x], in[x + 1]));
    m[cols - 1] = std::max(in[cols - 2], in[cols - 1]);
    return m;
  };
  const uint8_t* previous = nullptr;
  const uint8_t* current = acrossRow(0);
  for (int y = 0; y < rows; ++y) {
    const uint8_t* next = y + 1 < rows ? acrossRow(y + 1) : nullptr;
    uint8_t* __restrict o = out.ptr<uint8_t>(y);
    for (int x = 0; x < cols; ++x) {
      uint8_t v = current[x];
      if (previous != nullptr) v = std::max(v, previous[x]);
      if (next != nullptr) v = std::max(v, next[x]);
      o[x] = v;
    }
    previous = current;
    current = next;
  }
  return out;
}

cv::Vec4i maskBounds(const cv::Mat& mask, int margin) {
  const cv::Rect box = cv::boundingRect(mask);
  if (box.width == 0 || box.height == 0) return {0, 0, 0, 0};
  return {std::max(0, box.x - margin), std::max(0, box.y - margin), std::min(mask.cols, box.x + box.width + margin),
          std::min(mask.rows, box.y + box.height + margin)};
}

}  // namespace detection
}  // namespace wind_turbine_inspection
