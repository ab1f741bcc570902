// The image's sensor noise from the image itself (detection/noise.py explains the method).
#include "wind_turbine_inspection/detection/noise_estimate.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <vector>

namespace wind_turbine_inspection {
namespace detection {

double noiseSigma(const cv::Mat& rgb, int step, int block, double quantile) {
  if (rgb.type() != CV_8UC3 || rgb.empty()) throw std::invalid_argument("noiseSigma: expected an RGB uint8 image");
  if (step < 1 || block < 1 || !(quantile >= 0.0 && quantile <= 1.0))
    throw std::invalid_argument("noiseSigma: step and block must be >= 1, quantile within 0..1");
  // the grey level (OpenCV's RGB2GRAY in fixed point) of every `step`-th pixel of every `step`-th row
  const int width = (rgb.cols + step - 1) / step, height = (rgb.rows + step - 1) / step;
  const int rows = (height - 2) / block, cols = (width - 2) / block;
  if (rows < 1 || cols < 1) return 0.0;
  cv::Mat grey(height, width, CV_32S);
  for (int y = 0; y < height; ++y) {
    const uint8_t* in = rgb.ptr<uint8_t>(y * step);
    int* out = grey.ptr<int>(y);
    for (int x = 0; x < width; ++x) {
      const uint8_t* p = in + 3 * x * step;
      out[x] = (p[0] * 4899 + p[1] * 9617 + p[2] * 1868 + (1 << 13)) >> 14;
    }
  }
  // per block of block x block samples, the mean absolute response of the difference of two
  // Laplacians ([1 -2 1; -2 4 -2; 1 -2 1]: zero on any locally planar intensity)
  std::vector<double> means;
  means.reserve(static_cast<size_t>(rows) * cols);
  std::vector<long> sums(cols);
  for (int by = 0; by < rows; ++by) {
    std::fill(sums.begin(), sums.end(), 0L);
    for (int y = 1 + by * block; y < 1 + (by + 1) * block; ++y) {
      const int* up = grey.ptr<int>(y - 1);
      const int* mid = grey.ptr<int>(y);
      const int* down = grey.ptr<int>(y + 1);
      for (int bx = 0; bx < cols; ++bx) {
        long sum = 0;
        for (int x = 1 + bx * block; x < 1 + (bx + 1) * block; ++x) {
          const int response = (up[x - 1] - 2 * up[x] + up[x + 1]) - 2 * (mid[x - 1] - 2 * mid[x] + mid[x + 1]) +
                               (down[x - 1] - 2 * down[x] + down[x + 1]);
          sum += std::abs(response);
        }
        sums[bx] += sum;
      }
    }
    for (int bx = 0; bx < cols; ++bx) means.push_back(static_cast<double>(sums[bx]) / (block * block));
  }
  // the flattest blocks: the sky, the turbine's faces (texture and edges raise the others)
  const size_t k = std::min(means.size() - 1, static_cast<size_t>(quantile * static_cast<double>(means.size())));
  std::nth_element(means.begin(), means.begin() + static_cast<long>(k), means.end());
  // Immerkaer 1996: sigma = sqrt(pi / 2) / 6 x mean |response|
  return std::sqrt(M_PI / 2.0) / 6.0 * means[k];
}

}  // namespace detection
}  // namespace wind_turbine_inspection
