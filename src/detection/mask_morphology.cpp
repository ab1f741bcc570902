#include "wind_turbine_inspection/detection/mask_morphology.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cstdint>
#include <stdexcept>
#include <vector>

namespace wind_turbine_inspection {
namespace detection {
namespace {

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
  if (size < 1 || size > 255 || size % 2 == 0) throw std::invalid_argument("closeWithEllipse: the size is odd, 1..255");
  const std::vector<int> half_widths = ellipseHalfWidths(size);
  const cv::Mat dilated = dilateByRows(mask, half_widths, [](uint8_t v) { return v != 0; });
  // the erosion is the dilation of what is unset, beyond the image nothing unset (OpenCV's border
  // for an erosion is the largest value): the closing is what that leaves
  cv::Mat closed = dilateByRows(dilated, half_widths, [](uint8_t v) { return v == 0; });
  cv::bitwise_not(closed, closed);
  return closed;
}

}  // namespace detection
}  // namespace wind_turbine_inspection
