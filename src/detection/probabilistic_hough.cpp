#include "wind_turbine_inspection/detection/probabilistic_hough.h"

#include "wind_turbine_inspection/detection/hough_rho.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>

namespace wind_turbine_inspection {
namespace detection {
namespace {

constexpr int kShift = 16;  // the line walk's fixed point
constexpr int kBlockShift = 3, kBlock = 1 << kBlockShift;  // theta rows interleaved in the accumulator

// cv::HoughLinesP's theta rows: floor(pi / step) + 1, less the last when it is pi itself
int thetaRows(float theta) {
  int rows = cvFloor(CV_PI / theta) + 1;
  const double step = theta;  // OpenCV computes this in double
  if (rows > 1 && std::fabs(CV_PI - (rows - 1) * step) < step / 2) --rows;
  return rows;
}

template <typename Count>
class Accumulator {
 public:
  // `box`: the edge pixels' bounding box; each theta row holds only the rho its pixels can reach. The
  // rows are interleaved in blocks of kBlock (cell (n, r) at block(n) + kBlock r + n % kBlock): a
  // pixel's votes in neighbouring thetas fall on neighbouring rho, so they share cache lines, where
  // a row at a time each vote had a line of its own.
  Accumulator(const cv::Rect& box, float rho, float theta)
      : rows_(thetaRows(theta)), cos_(rows_ + 3), sin_(rows_ + 3), base_(rows_ + 3) {
    const float irho = 1 / rho;
    std::vector<int> first(rows_), last(rows_);
    for (int n = 0; n < rows_; ++n) {
      cos_[n] = static_cast<float>(std::cos(static_cast<double>(n) * theta) * irho);
      sin_[n] = static_cast<float>(std::sin(static_cast<double>(n) * theta) * irho);
      // x cos + y sin over the box's corners, a margin of 2 for the float products' rounding
      const double c = cos_[n], s = sin_[n], x0 = box.x, x1 = box.x + box.width - 1, y0 = box.y,
                   y1 = box.y + box.height - 1;
      const double low = std::min(std::min(x0 * c + y0 * s, x1 * c + y0 * s), std::min(x0 * c + y1 * s, x1 * c + y1 * s));
      const double high = std::max(std::max(x0 * c + y0 * s, x1 * c + y0 * s), std::max(x0 * c + y1 * s, x1 * c + y1 * s));
      first[n] = static_cast<int>(std::floor(low)) - 2;
      last[n] = static_cast<int>(std::ceil(high)) + 2;
    }
    size_t size = 0;
    for (int block = 0; block * kBlock < rows_; ++block) {
      const int n0 = block * kBlock, n1 = std::min(rows_, n0 + kBlock);
      const int low = *std::min_element(&first[n0], &first[n0] + (n1 - n0));
      const int high = *std::max_element(&last[n0], &last[n0] + (n1 - n0));
      for (int n = n0; n < n1; ++n) base_[n] = static_cast<int>(size) - kBlock * low + (n - n0);
      size += static_cast<size_t>(kBlock) * (high - low + 1);
    }
    for (int n = rows_; n < rows_ + 3; ++n) base_[n] = 0;  // padding to whole groups of four, never counted
    counts_.assign(size, 0);
    cells_.resize(rows_ + 3);
  }

  float cosine(int n) const { return cos_[n]; }
  float sine(int n) const { return sin_[n]; }

  // one vote in every theta row for pixel (x, y); the first row with the most votes and their count
  // (cv::HoughLinesP's search, which starts from threshold - 1 and row 0). The rows are searched as
  // four interleaved sets, each with its own running maximum, and the four merged (the largest, the
  // first row of it on a tie): one maximum over all was a chain of dependent compares 360 long.
  void vote(int x, int y, int threshold, int& best_count, int& best_row) {
    cellsOf(x, y);
    int most[4] = {threshold - 1, threshold - 1, threshold - 1, threshold - 1}, row[4] = {0, 0, 0, 0};
    Count* counts = counts_.data();
    int n = 0;
    for (; n + 4 <= rows_; n += 4) {
      for (int lane = 0; lane < 4; ++lane) {
        const int value = ++counts[cells_[n + lane]];
        if (most[lane] < value) {
          most[lane] = value;
          row[lane] = n + lane;
        }
      }
    }
    for (; n < rows_; ++n) {
      const int value = ++counts[cells_[n]];
      if (most[0] < value) {
        most[0] = value;
        row[0] = n;
      }
    }
    best_count = threshold - 1;
    best_row = 0;
    for (int lane = 0; lane < 4; ++lane) {
      if (most[lane] > best_count || (most[lane] == best_count && most[lane] > threshold - 1 && row[lane] < best_row)) {
        best_count = most[lane];
        best_row = row[lane];
      }
    }
  }

  void withdraw(int x, int y) {
    cellsOf(x, y);
    Count* counts = counts_.data();
    for (int n = 0; n < rows_; ++n) --counts[cells_[n]];
  }

 private:
  // each row's cell for pixel (x, y): kBlock cvRound(x cos + y sin), as OpenCV rounds it, plus the row's base
  void cellsOf(int x, int y) {
    houghRhoCells(x, y, cos_.data(), sin_.data(), base_.data(), kBlockShift, rows_, cells_.data());
  }

  int rows_;
  std::vector<float> cos_, sin_;
  std::vector<int> base_, cells_;
  std::vector<Count> counts_;
};

// `open`: 1 where an edge pixel is still to be visited (no line has taken it); `points`: the edge
// pixels, row-major
template <typename Count>
std::vector<cv::Vec4i> houghP(cv::Mat& open, std::vector<cv::Point>& points, float rho, float theta, int threshold,
                              int min_length, int max_gap) {
  const int width = open.cols, height = open.rows;
  Accumulator<Count> accumulator(cv::boundingRect(points), rho, theta);
  uint8_t* const open0 = open.ptr<uint8_t>();
  cv::RNG rng(static_cast<uint64>(-1));
  std::vector<cv::Vec4i> lines;
  for (int count = static_cast<int>(points.size()); count > 0; --count) {
    const int pick = rng.uniform(0, count);
    const cv::Point point = points[pick];
    points[pick] = points[count - 1];  // the last not yet drawn takes the drawn one's place
    if (!open0[point.y * width + point.x]) continue;
    int votes = 0, row = 0;
    accumulator.vote(point.x, point.y, threshold, votes, row);
    if (votes < threshold) continue;

    // walk both ways along the strongest line through the point, one pixel at a time along its
    // major axis, the other coordinate in 16.16 fixed point
    const float a = -accumulator.sine(row), b = accumulator.cosine(row);
    int x0 = point.x, y0 = point.y, dx0, dy0;
    const bool along_x = std::fabs(a) > std::fabs(b);
    if (along_x) {
      dx0 = a > 0 ? 1 : -1;
      dy0 = cvRound(b * (1 << kShift) / std::fabs(a));
      y0 = (y0 << kShift) + (1 << (kShift - 1));
    } else {
      dy0 = b > 0 ? 1 : -1;
      dx0 = cvRound(a * (1 << kShift) / std::fabs(b));
      x0 = (x0 << kShift) + (1 << (kShift - 1));
    }
    auto pixel = [&](int x, int y) { return along_x ? cv::Point(x, y >> kShift) : cv::Point(x >> kShift, y); };
    cv::Point ends[2];
    for (int k = 0; k < 2; ++k) {
      const int dx = k ? -dx0 : dx0, dy = k ? -dy0 : dy0;
      int gap = 0;
      for (int x = x0, y = y0;; x += dx, y += dy) {
        const cv::Point at = pixel(x, y);
        if (at.x < 0 || at.x >= width || at.y < 0 || at.y >= height) break;
        if (open0[at.y * width + at.x]) {
          gap = 0;
          ends[k] = at;
        } else if (++gap > max_gap) {
          break;
        }
      }
    }
    const bool long_enough = std::abs(ends[1].x - ends[0].x) >= min_length || std::abs(ends[1].y - ends[0].y) >= min_length;
    // the same walk again to each end: its pixels taken, and their votes withdrawn if it is a line
    for (int k = 0; k < 2; ++k) {
      const int dx = k ? -dx0 : dx0, dy = k ? -dy0 : dy0;
      for (int x = x0, y = y0;; x += dx, y += dy) {
        const cv::Point at = pixel(x, y);
        uint8_t& state = open0[at.y * width + at.x];
        if (state) {
          if (long_enough) accumulator.withdraw(at.x, at.y);
          state = 0;
        }
        if (at == ends[k]) break;
      }
    }
    if (long_enough) lines.emplace_back(ends[0].x, ends[0].y, ends[1].x, ends[1].y);
  }
  return lines;
}

}  // namespace

std::vector<cv::Vec4i> probabilisticHough(const cv::Mat& edges, const ProbabilisticHoughParameters& parameters) {
  if (edges.type() != CV_8U || edges.dims != 2) throw std::invalid_argument("probabilisticHough: expected a uint8 image");
  // cv::HoughLinesP's arguments as it passes them on: float steps, the lengths rounded
  const float rho = static_cast<float>(parameters.rho_px), theta = static_cast<float>(parameters.theta_rad);
  if (!(rho > 0.0f) || !(theta > 0.0f)) throw std::invalid_argument("probabilisticHough: rho and theta must be > 0");
  const int min_length = cvRound(parameters.min_length_px), max_gap = cvRound(parameters.max_gap_px);
  cv::Mat open(edges.rows, edges.cols, CV_8U);
  std::vector<cv::Point> points;
  for (int y = 0; y < edges.rows; ++y) {
    const uint8_t* row = edges.ptr<uint8_t>(y);
    uint8_t* state = open.ptr<uint8_t>(y);
    for (int x = 0; x < edges.cols; ++x) {
      state[x] = row[x] ? 1 : 0;
      if (row[x]) points.emplace_back(x, y);
    }
  }
  // A line's pixels take back votes they may not have cast yet (cv::HoughLinesP's way), so a count
  // can go below zero, never below minus the pixels or above them: 16 bits while they are fewer
  // than 2^15
  if (points.size() < 32768)
    return houghP<int16_t>(open, points, rho, theta, parameters.threshold, min_length, max_gap);
  return houghP<int32_t>(open, points, rho, theta, parameters.threshold, min_length, max_gap);
}

}  // namespace detection
}  // namespace wind_turbine_inspection
