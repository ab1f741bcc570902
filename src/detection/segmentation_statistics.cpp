#include "wind_turbine_inspection/detection/segmentation_statistics.h"

#include <algorithm>
#include <stdexcept>
#include <vector>

namespace wind_turbine_inspection {
namespace detection {

OtsuSplit otsuOfHistogram(const std::array<double, 256>& histogram) {
  // the counts are whole numbers far below 2^53: every sum below is exact, in any order
  double total = 0.0;
  for (double count : histogram) total += count;
  if (!(total > 0.0)) return {};
  std::array<double, 256> weight_low, sum_low;
  double weight = 0.0, sum = 0.0;
  for (int level = 0; level < 256; ++level) {
    weight += histogram[level];
    sum += histogram[level] * level;
    weight_low[level] = weight;
    sum_low[level] = sum;
  }
  OtsuSplit best;
  double best_between = 0.0;
  for (int level = 0; level < 256; ++level) {
    const double low = weight_low[level], high = total - low;
    const double mean_low = low > 0.0 ? sum_low[level] / low : 0.0;
    const double mean_high = high > 0.0 ? (sum_low[255] - sum_low[level]) / high : 0.0;
    // numpy's (w_low w_high) (mean_low - mean_high)^2; -1 where a class is empty
    const double gap = mean_low - mean_high;
    const double between = low == 0.0 || high == 0.0 ? -1.0 : low * high * (gap * gap);
    if (level == 0 || between > best_between) {
      best_between = between;
      best.threshold = level;
      best.separation = between <= 0.0 ? 0.0 : mean_high - mean_low;
    }
  }
  return best;
}

BorderColour commonestBorderColour(const cv::Mat& rgb) {
  if (rgb.type() != CV_8UC3 || rgb.empty())
    throw std::invalid_argument("commonestBorderColour: expected an RGB uint8 image");
  std::vector<uint32_t> codes;
  codes.reserve(2 * static_cast<size_t>(rgb.cols + rgb.rows));
  auto add = [&](int y, int x) {
    const uint8_t* p = rgb.ptr<uint8_t>(y) + 3 * x;
    codes.push_back(static_cast<uint32_t>(p[0]) << 16 | static_cast<uint32_t>(p[1]) << 8 | p[2]);
  };
  for (int y : {0, rgb.rows - 1})
    for (int x = 0; x < rgb.cols; ++x) add(y, x);
  for (int x : {0, rgb.cols - 1})
    for (int y = 0; y < rgb.rows; ++y) add(y, x);
  std::sort(codes.begin(), codes.end());
  BorderColour best;
  best.pixels = static_cast<int>(codes.size());
  uint32_t commonest = 0;
  for (size_t i = 0; i < codes.size();) {
    size_t j = i + 1;
    while (j < codes.size() && codes[j] == codes[i]) ++j;
    if (static_cast<int>(j - i) > best.count) {  // strictly: the first (lowest) code of the most common
      best.count = static_cast<int>(j - i);
      commonest = codes[i];
    }
    i = j;
  }
  best.rgb = {static_cast<int>(commonest >> 16), static_cast<int>(commonest >> 8 & 255),
              static_cast<int>(commonest & 255)};
  return best;
}

}  // namespace detection
}  // namespace wind_turbine_inspection
