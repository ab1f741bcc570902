// The image's sensor noise from the image itself (detection/noise.py explains the method).
#include "wind_turbine_inspection/detection/noise_estimate.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <vector>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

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
  // (16 bits: every response below stays within 16 x 255, and SSE2 takes 8 of them at a time)
  cv::Mat grey(height, width, CV_16S);
  for (int y = 0; y < height; ++y) {
    const uint8_t* in = rgb.ptr<uint8_t>(y * step);
    int16_t* out = grey.ptr<int16_t>(y);
    for (int x = 0; x < width; ++x) {
      const uint8_t* p = in + 3 * x * step;
      out[x] = static_cast<int16_t>((p[0] * 4899 + p[1] * 9617 + p[2] * 1868 + (1 << 13)) >> 14);
    }
  }
  // per block of block x block samples, the mean absolute response of the difference of two
  // Laplacians ([1 -2 1; -2 4 -2; 1 -2 1]: zero on any locally planar intensity): a row of responses
  // at a time, then their sums per block
  std::vector<double> means;
  means.reserve(static_cast<size_t>(rows) * cols);
  std::vector<long> sums(cols);
  const int span = cols * block;  // responses at samples 1 .. span of a row
  std::vector<int16_t> responses(span);
  for (int by = 0; by < rows; ++by) {
    std::fill(sums.begin(), sums.end(), 0L);
    for (int y = 1 + by * block; y < 1 + (by + 1) * block; ++y) {
      const int16_t* up = grey.ptr<int16_t>(y - 1);
      const int16_t* mid = grey.ptr<int16_t>(y);
      const int16_t* down = grey.ptr<int16_t>(y + 1);
      int16_t* response = responses.data();
      int i = 0;
#if defined(__SSE2__)
      auto second = [](const int16_t* row) {  // row[x - 1] - 2 row[x] + row[x + 1], 8 at a time
        const __m128i before = _mm_loadu_si128(reinterpret_cast<const __m128i*>(row - 1));
        const __m128i here = _mm_loadu_si128(reinterpret_cast<const __m128i*>(row));
        const __m128i after = _mm_loadu_si128(reinterpret_cast<const __m128i*>(row + 1));
        return _mm_sub_epi16(_mm_add_epi16(before, after), _mm_add_epi16(here, here));
      };
      for (; i + 8 <= span; i += 8) {
        const int x = i + 1;
        const __m128i centre = second(mid + x);
        const __m128i r = _mm_sub_epi16(_mm_add_epi16(second(up + x), second(down + x)), _mm_add_epi16(centre, centre));
        _mm_storeu_si128(reinterpret_cast<__m128i*>(response + i), _mm_max_epi16(r, _mm_sub_epi16(_mm_setzero_si128(), r)));
      }
#endif
      for (; i < span; ++i) {
        const int x = i + 1;
        const int r = (up[x - 1] - 2 * up[x] + up[x + 1]) - 2 * (mid[x - 1] - 2 * mid[x] + mid[x + 1]) +
                      (down[x - 1] - 2 * down[x] + down[x + 1]);
        response[i] = static_cast<int16_t>(std::abs(r));
      }
      for (int bx = 0; bx < cols; ++bx) {
        int sum = 0;
        for (int j = 0; j < block; ++j) sum += response[bx * block + j];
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
