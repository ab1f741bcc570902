#include "wind_turbine_inspection/detection/standard_hough.h"

#include "wind_turbine_inspection/detection/hough_rho.h"

#include <opencv2/imgproc.hpp>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <initializer_list>
#include <stdexcept>

namespace wind_turbine_inspection {
namespace detection {
namespace {

// The accumulator: theta rows n = -1 .. angles (the first and last empty, OpenCV's padding), each the
// rho indices low - 1 .. high + 1 (the ends empty); cell (n, r) at (n + 1) * stride + r - low + 1.
struct Layout {
  int angles, rhos, low, high, stride, offset;  // offset: OpenCV's (rhos - 1) / 2, added to each rounded rho
  float rho, theta;
};

template <typename Count>
std::vector<Count> vote(const std::vector<cv::Point>& pixels, const Layout& a, const std::vector<float>& cosines,
                        const std::vector<float>& sines) {
  const int padded = static_cast<int>(cosines.size());  // a multiple of four (houghRhoCells)
  std::vector<Count> counts(static_cast<size_t>(a.angles + 2) * a.stride, 0);
  std::vector<int> base(padded, 0), cells(padded);
  for (int n = 0; n < a.angles; ++n) base[n] = (n + 1) * a.stride + a.offset - a.low + 1;
  for (const cv::Point& p : pixels) {
    houghRhoCells(p.x, p.y, cosines.data(), sines.data(), base.data(), 0, a.angles, cells.data());
    for (int n = 0; n < a.angles; ++n) ++counts[cells[n]];
  }
  return counts;
}

struct Peak {
  int votes;
  int cell;  // in OpenCV's accumulator: (n + 1) * (rhos + 2) + r + 1
};

// OpenCV's local maxima: above the threshold, above the cell before in rho and in theta, not below the
// cell after in either
template <typename Count>
std::vector<Peak> localMaxima(const std::vector<Count>& counts, const Layout& a, int threshold) {
  std::vector<Peak> peaks;
  const int width = a.high - a.low + 1;
  for (int n = 0; n < a.angles; ++n) {
    const Count* row = &counts[static_cast<size_t>(n + 1) * a.stride];
    auto test = [&](int k) {
      const int v = row[k];
      if (v > threshold && v > row[k - 1] && v >= row[k + 1] && v > row[k - a.stride] && v >= row[k + a.stride])
        peaks.push_back({v, (n + 1) * (a.rhos + 2) + (k - 1 + a.low) + 1});
    };
    int k = 1;
#if defined(__SSE2__)
    if (sizeof(Count) == 2 && threshold >= 0) {
      // eight 16-bit cells at a time, passed over when none is above the threshold: most of them
      const __m128i limit = _mm_set1_epi16(static_cast<int16_t>(std::min(threshold, 32767)));
      for (; k + 7 <= width; k += 8) {
        const __m128i v = _mm_loadu_si128(reinterpret_cast<const __m128i*>(row + k));
        if (_mm_movemask_epi8(_mm_cmpgt_epi16(v, limit)) == 0) continue;
        for (int i = k; i < k + 8; ++i) test(i);
      }
    }
#endif
    for (; k <= width; ++k) test(k);
  }
  return peaks;
}

}  // namespace

std::vector<cv::Vec2f> standardHough(const cv::Mat& edges, double rho_step, double theta_step, int threshold) {
  if (edges.type() != CV_8U) throw std::invalid_argument("standardHough: expected a uint8 edge image");
  if (!(rho_step > 0.0) || !(theta_step > 0.0))
    throw std::invalid_argument("standardHough: rho and theta must be positive");
  Layout a{};
  // cv::HoughLines hands HoughLinesStandard its steps as floats, and works in floats where it does
  a.rho = static_cast<float>(rho_step);
  a.theta = static_cast<float>(theta_step);
  const float irho = 1 / a.rho;
  const int max_rho = edges.cols + edges.rows, min_rho = -max_rho;
  a.angles = cvRound(CV_PI / a.theta);
  a.rhos = cvRound(((max_rho - min_rho) + 1) / a.rho);
  if (a.angles < 1 || a.rhos < 1) return {};
  // OpenCV's tables: the angle summed in float, each value sin(angle) / rho rounded to float; padded to
  // whole groups of four
  const int padded = (a.angles + 3) / 4 * 4;
  std::vector<float> sines(padded, 0.0f), cosines(padded, 0.0f);
  float angle = 0.0f;
  for (int n = 0; n < a.angles; angle += a.theta, ++n) {
    sines[n] = static_cast<float>(std::sin(static_cast<double>(angle)) * irho);
    cosines[n] = static_cast<float>(std::cos(static_cast<double>(angle)) * irho);
  }
  std::vector<cv::Point> pixels;
  cv::findNonZero(edges, pixels);
  if (pixels.empty()) return {};
  // the rho the pixels reach, x cos + y sin over their box's corners, a margin of 2 for the float
  // products' rounding
  const cv::Rect box = cv::boundingRect(pixels);
  a.offset = (a.rhos - 1) / 2;
  a.low = a.rhos;
  a.high = -1;
  for (int n = 0; n < a.angles; ++n) {
    for (int x : {box.x, box.x + box.width - 1})
      for (int y : {box.y, box.y + box.height - 1}) {
        const double r = x * static_cast<double>(cosines[n]) + y * static_cast<double>(sines[n]);
        a.low = std::min(a.low, static_cast<int>(std::floor(r)) - 2 + a.offset);
        a.high = std::max(a.high, static_cast<int>(std::ceil(r)) + 2 + a.offset);
      }
  }
  a.low = std::max(a.low, 0);
  a.high = std::min(a.high, a.rhos - 1);
  a.stride = a.high - a.low + 3;
  // 16-bit counts when fewer than 32768 pixels vote (a cell holds at most a vote a pixel): half the
  // memory to clear, fill and scan
  std::vector<Peak> peaks = pixels.size() < 32768 ? localMaxima(vote<int16_t>(pixels, a, cosines, sines), a, threshold)
                                                  : localMaxima(vote<int32_t>(pixels, a, cosines, sines), a, threshold);
  // strongest first, then by cell (OpenCV's sort)
  std::sort(peaks.begin(), peaks.end(),
            [](const Peak& p, const Peak& q) { return p.votes > q.votes || (p.votes == q.votes && p.cell < q.cell); });
  std::vector<cv::Vec2f> lines;
  lines.reserve(peaks.size());
  const double scale = 1. / (a.rhos + 2);
  for (const Peak& peak : peaks) {
    const int n = cvFloor(peak.cell * scale) - 1;
    const int r = peak.cell - (n + 1) * (a.rhos + 2) - 1;
    lines.emplace_back((r - (a.rhos - 1) * 0.5f) * a.rho, 0.0f + n * a.theta);
  }
  return lines;
}

}  // namespace detection
}  // namespace wind_turbine_inspection
