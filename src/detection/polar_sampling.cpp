// The mask's polar view round a hub guess (grouping.polar_view): cv::warpPolar's samples, every one
// of them or only those measureArms reads.
#include "wind_turbine_inspection/detection/arm_measurement.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

namespace wind_turbine_inspection {
namespace detection {
namespace {

constexpr int kChunkColumns = 32;  // the rays still in the mask are sampled this many radii at a time

// A ray's reach found while its samples come in, column by column from `start`: the first column of
// the first run of `gap` empty columns, or of an empty run that reaches the ray's end.
class ReachScan {
 public:
  ReachScan(int start, int gap, int columns) : next_(start), gap_(gap), columns_(columns) {}
  bool done() const { return done_; }
  int end() const { return end_; }
  // `binary` holds the ray's samples up to column `filled` (exclusive)
  void advance(const uint8_t* binary, int filled) {
    for (; next_ < filled && !done_; ++next_) {
      if (binary[next_]) {
        empty_from_ = -1;
      } else {
        if (empty_from_ < 0) empty_from_ = next_;
        if (next_ - empty_from_ + 1 >= gap_) finish(empty_from_);
      }
    }
    if (!done_ && next_ >= columns_) finish(empty_from_ >= 0 ? empty_from_ : columns_);
  }

 private:
  void finish(int end) {
    end_ = end;
    done_ = true;
  }
  int next_, gap_, columns_, empty_from_ = -1, end_ = 0;
  bool done_ = false;
};

// cv::warpPolar's map for a few of its rows and a range of its columns (its own arithmetic: float
// radii, double products, float coordinates), so that cv::remap on it gives warpPolar's samples.
class PolarMap {
 public:
  PolarMap(const cv::Point2d& hub, double radius, int columns, int rays)
      : centre_(static_cast<float>(hub.x), static_cast<float>(hub.y)), radii_(columns), cos_(rays), sin_(rays) {
    const double radius_step = radius / columns;
    for (int c = 0; c < columns; ++c) radii_[c] = static_cast<float>(c * radius_step);
    const double angle_step = CV_2PI / rays;
    for (int k = 0; k < rays; ++k) {
      const int phi = k == 0 ? 0 : rays - k;  // our row k is OpenCV's row -k
      cos_[k] = std::cos(angle_step * phi);
      sin_[k] = std::sin(angle_step * phi);
    }
  }

  // samples of our rows `rows` (counter-clockwise; OpenCV's row -k) over columns [from[i], to[i]),
  // into view.samples / view.binary; one cv::remap over the widest range, the rest of each map row
  // pointed off the image
  void sample(const cv::Mat& mask, const std::vector<int>& rows, const std::vector<int>& from,
              const std::vector<int>& to, PolarImage& view) {
    if (rows.empty()) return;
    const int lo = *std::min_element(from.begin(), from.end());
    int hi = lo;
    for (size_t i = 0; i < rows.size(); ++i) hi = std::max(hi, to[i]);
    if (hi <= lo) return;
    const int height = static_cast<int>(rows.size()), width = hi - lo;
    map_x_.create(height, width, CV_32F);
    map_y_.create(height, width, CV_32F);
    for (int i = 0; i < height; ++i) {
      const double cp = cos_[rows[i]], sp = sin_[rows[i]];
      float* __restrict mx = map_x_.ptr<float>(i) - lo;  // indexed by column
      float* __restrict my = map_y_.ptr<float>(i) - lo;
      const float* __restrict radii = radii_.data();
      const double cx = centre_.x, cy = centre_.y;
      // outside [from, to): wholly off the image, cheap, and never copied; inside, branch-free (vectorised)
      std::fill(mx + lo, mx + from[i], -16.0f);
      std::fill(my + lo, my + from[i], -16.0f);
      for (int c = from[i]; c < to[i]; ++c) {
        mx[c] = static_cast<float>(radii[c] * cp + cx);
        my[c] = static_cast<float>(radii[c] * sp + cy);
      }
      std::fill(mx + to[i], mx + hi, -16.0f);
      std::fill(my + to[i], my + hi, -16.0f);
    }
    cv::remap(mask, out_, map_x_, map_y_, cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar(0));
    for (int i = 0; i < height; ++i) {
      const uint8_t* __restrict in = out_.ptr<uint8_t>(i) - lo;
      uint8_t* __restrict samples = view.samples.ptr<uint8_t>(rows[i]);
      uint8_t* __restrict binary = view.binary.ptr<uint8_t>(rows[i]);
      for (int c = from[i]; c < to[i]; ++c) {
        samples[c] = in[c];
        binary[c] = in[c] >= 128 ? 1 : 0;
      }
    }
  }

 private:
  cv::Point2f centre_;
  std::vector<float> radii_;
  std::vector<double> cos_, sin_;
  cv::Mat map_x_, map_y_, out_;
};

void checkGeometry(const cv::Mat& mask, double radius, int columns, int rays, int start, int gap) {
  if (mask.type() != CV_8U || mask.empty()) throw std::invalid_argument("samplePolar: expected a uint8 mask");
  if (columns < 1 || rays < 1 || !(radius > 0.0) || start < 0 || start >= columns || gap < 1)
    throw std::invalid_argument("samplePolar: bad view geometry");
}

}  // namespace

void samplePolar(const cv::Mat& mask, const cv::Point2d& hub, double radius, int columns, int rays, int start, int gap,
                 PolarImage& view) {
  checkGeometry(mask, radius, columns, rays, start, gap);
  // WARP_FILL_OUTLIERS: without it warpPolar remaps with BORDER_TRANSPARENT and leaves the samples
  // beyond the image as whatever the new buffer held
  cv::Mat polar;
  cv::warpPolar(mask, polar, cv::Size(columns, rays), cv::Point2f(static_cast<float>(hub.x), static_cast<float>(hub.y)),
                radius, cv::INTER_LINEAR + cv::WARP_POLAR_LINEAR + cv::WARP_FILL_OUTLIERS);
  // OpenCV's rows turn clockwise on the screen from +u; ours turn counter-clockwise: row k is its -k
  view.samples.create(rays, columns, CV_8U);
  view.binary.create(rays, columns, CV_8U);
  view.reach.assign(rays, 0.0);
  view.radius_step = radius / columns;
  for (int k = 0; k < rays; ++k) {
    const uint8_t* in = polar.ptr<uint8_t>(k == 0 ? 0 : rays - k);
    uint8_t* samples = view.samples.ptr<uint8_t>(k);
    uint8_t* binary = view.binary.ptr<uint8_t>(k);
    std::copy(in, in + columns, samples);
    for (int c = 0; c < columns; ++c) binary[c] = samples[c] >= 128 ? 1 : 0;
    ReachScan scan(start, gap, columns);
    scan.advance(binary, columns);
    view.reach[k] = static_cast<double>(scan.end()) * view.radius_step;
  }
}

void samplePolarForArms(const cv::Mat& mask, const cv::Point2d& hub, double radius, int columns, int rays, int start,
                        int gap, double disk_radius, const ArmParameters& p, PolarImage& view) {
  checkGeometry(mask, radius, columns, rays, start, gap);
  view.disk_radius = disk_radius;
  // not zeroed here: a ray's samples are written out from `start`, and what lies before that and
  // past its last sample is zeroed at the end, within the columns kept (zeroing two whole views was
  // more than their sampling)
  view.samples.create(rays, columns, CV_8U);
  view.binary.create(rays, columns, CV_8U);
  view.reach.assign(rays, 0.0);
  view.radius_step = radius / columns;
  view.step = CV_2PI / rays;
  PolarMap map(hub, radius, columns, rays);
  std::vector<int> filled(rays, start);
  // 1. every ray out to its reach, a chunk of columns at a time for the rays not yet out of the mask
  std::vector<ReachScan> scans(rays, ReachScan(start, gap, columns));
  std::vector<int> open(rays), from, to;
  for (int k = 0; k < rays; ++k) open[k] = k;
  while (!open.empty()) {
    from.assign(open.size(), 0);
    to.assign(open.size(), 0);
    for (size_t i = 0; i < open.size(); ++i) {
      from[i] = filled[open[i]];
      to[i] = std::min(columns, from[i] + kChunkColumns);
    }
    map.sample(mask, open, from, to, view);
    std::vector<int> still;
    for (size_t i = 0; i < open.size(); ++i) {
      const int k = open[i];
      filled[k] = to[i];
      scans[k].advance(view.binary.ptr<uint8_t>(k), filled[k]);
      if (scans[k].done()) {
        view.reach[k] = static_cast<double>(scans[k].end()) * view.radius_step;
      } else {
        still.push_back(k);
      }
    }
    open.swap(still);
  }
  // 2. what measureArms reads beyond that: each run's rays and margins out to the run's longest reach
  // (+ 2 columns), the same runs and margins it takes
  std::vector<int> needed(rays, 0);
  const int margin = static_cast<int>(std::ceil(p.arm_margin_rad / view.step));
  for (const auto& run : rayRuns(view, p.min_ray_px)) {
    double longest = -HUGE_VAL;
    for (int row : run) longest = std::max(longest, view.reach[row]);
    const int last = std::min(columns, static_cast<int>(std::ceil(longest / view.radius_step)) + 2);
    auto need = [&](int row) {
      const int k = ((row % rays) + rays) % rays;
      needed[k] = std::max(needed[k], last);
    };
    // a run may wrap round from the last ray to the first: its rows, then the margins beyond its ends
    for (int row : run) need(row);
    for (int i = 1; i <= margin; ++i) {
      need(run.front() - i);
      need(run.back() + i);
    }
  }
  std::vector<int> rows;
  from.clear();
  to.clear();
  for (int k = 0; k < rays; ++k) {
    if (needed[k] > filled[k]) {
      rows.push_back(k);
      from.push_back(filled[k]);
      to.push_back(needed[k]);
    }
  }
  map.sample(mask, rows, from, to, view);
  // the columns beyond every ray's last sample are dropped (a narrower view, the same radius_step)
  int used = start + 1;
  for (int k = 0; k < rays; ++k) used = std::max(used, std::max(filled[k], needed[k]));
  for (int k = 0; k < rays; ++k) {
    const int end = std::min(used, std::max(filled[k], needed[k]));
    for (cv::Mat* image : {&view.samples, &view.binary}) {
      uint8_t* row = image->ptr<uint8_t>(k);
      std::fill(row, row + start, 0);
      std::fill(row + end, row + used, 0);
    }
  }
  view.samples = view.samples.colRange(0, used);
  view.binary = view.binary.colRange(0, used);
}

}  // namespace detection
}  // namespace wind_turbine_inspection
