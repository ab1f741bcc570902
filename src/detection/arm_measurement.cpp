// Arm measurement on the polar image: a line-for-line port of what grouping.py documents, so that
// the Python and C++ results agree to rounding (the unit tests hold the method's behaviour).
#include "wind_turbine_inspection/detection/arm_measurement.h"
#include "wind_turbine_inspection/detection/angles.h"
#include "wind_turbine_inspection/detection/mask_morphology.h"
#include "wind_turbine_inspection/detection/principal_axis.h"
#include "wind_turbine_inspection/detection/small_statistics.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <memory>
#include <numeric>
#include <optional>
#include <stdexcept>

namespace wind_turbine_inspection {
namespace detection {
namespace {

constexpr double kMinWidthPx = 0.3;               // a circle cutting less coverage has left the arm
constexpr double kBulgeRatio = 1.25, kBulgePx = 1.5;  // centre points where the width bulges are not used

double mean(const std::vector<double>& values, size_t first, size_t last) {
  double sum = 0.0;
  for (size_t i = first; i < last; ++i) sum += values[i];
  return sum / static_cast<double>(last - first);
}

double meanWidth(const std::vector<double>& widths, double start, double stop) {
  const size_t n = widths.size();
  const size_t first = static_cast<size_t>(start * static_cast<double>(n));
  const size_t last = std::max(static_cast<size_t>(stop * static_cast<double>(n)), first + 1);
  return mean(widths, first, std::min(last, n));
}

std::vector<int> splitPoints(const std::vector<double>& smooth, double depth) {
  // where the smoothed reach has a valley below `depth` x the lower of the peaks either side
  const size_t n = smooth.size();
  std::vector<double> right_peak(n);
  double peak = -HUGE_VAL;
  for (size_t i = n; i-- > 0;) right_peak[i] = peak = std::max(peak, smooth[i]);
  std::vector<int> cuts;
  size_t start = 0;
  double left_peak = 0.0;  // the running maximum from `start` (reach is never negative)
  size_t scanned = 0;
  for (size_t k = 1; k + 1 < n; ++k) {
    for (; scanned <= k; ++scanned) left_peak = std::max(left_peak, smooth[scanned]);
    const bool valley = smooth[k] <= smooth[k - 1] && smooth[k] < smooth[k + 1];
    if (valley && smooth[k] < depth * std::min(left_peak, right_peak[k]) && k + 1 > start) {
      cuts.push_back(static_cast<int>(k + 1));
      start = k + 1;
      left_peak = 0.0;
      scanned = start;
    }
  }
  return cuts;
}

// grouping._split_at_valleys: two blades seen through the hub blob, a blade beside the tower
void splitAtValleys(const std::vector<int>& run, const std::vector<double>& reach,
                    std::vector<std::vector<int>>& runs, double depth = 0.6) {
  const size_t n = run.size();
  if (n < 5) {
    runs.push_back(run);
    return;
  }
  std::vector<double> smooth(n);
  for (size_t i = 0; i < n; ++i) {
    double sum = 0.0;
    for (int m = -2; m <= 2; ++m) {
      const long j = std::clamp(static_cast<long>(i) + m, 0L, static_cast<long>(n) - 1);
      sum += reach[run[j]] * 0.2;
    }
    smooth[i] = sum;
  }
  size_t start = 0;
  for (int cut : splitPoints(smooth, depth)) {
    runs.emplace_back(run.begin() + start, run.begin() + cut);
    start = cut;
  }
  if (start < n) runs.emplace_back(run.begin() + start, run.end());
}

struct Line {
  cv::Point2d centre, axis;
  double rms = 0.0;
  int used = 0;
};

// a weighted total-least-squares line, re-fitted without the points beyond 3 robust sigmas
std::optional<Line> robustLine(const std::vector<double>& xs, const std::vector<double>& ys,
                               const std::vector<double>& w, int rounds = 2) {
  const size_t n = xs.size();
  std::vector<char> keep(n, 1);
  std::optional<Line> result;
  std::vector<double> distance(n), kept;
  kept.reserve(n);
  for (int round = 0; round <= rounds; ++round) {
    const int count = static_cast<int>(std::count(keep.begin(), keep.end(), 1));
    if (count < 3) break;
    Line line;
    principalAxis(xs, ys, w, keep, line.centre, line.axis);
    double weighted = 0.0, weight = 0.0;
    kept.clear();
    for (size_t i = 0; i < n; ++i) {
      distance[i] = std::abs((xs[i] - line.centre.x) * line.axis.y - (ys[i] - line.centre.y) * line.axis.x);
      if (keep[i]) {
        weighted += w[i] * distance[i] * distance[i];
        weight += w[i];
        kept.push_back(distance[i]);
      }
    }
    line.rms = std::sqrt(weighted / weight);
    line.used = count;
    result = line;
    const double sigma = 1.4826 * median(kept) + 0.2;
    std::vector<char> new_keep(n);
    for (size_t i = 0; i < n; ++i) new_keep[i] = distance[i] <= 3.0 * sigma;
    if (std::count(new_keep.begin(), new_keep.end(), 1) < 3 || new_keep == keep) break;
    keep.swap(new_keep);
  }
  return result;
}

// (intercept, slope) of the width along an arm, fitted without the radii where it bulges
std::optional<std::pair<double, double>> widthTrend(const std::vector<double>& rho, const std::vector<double>& widths,
                                                    int rounds = 3) {
  const size_t n = rho.size();
  if (n < 3) return std::nullopt;
  std::vector<char> keep(n, 1);
  std::optional<std::pair<double, double>> fit;
  std::vector<double> residual(n), kept;
  kept.reserve(n);
  for (int round = 0; round < rounds; ++round) {
    const long count = std::count(keep.begin(), keep.end(), 1);
    if (count < 3) break;
    double sx = 0.0, sy = 0.0;
    for (size_t i = 0; i < n; ++i) {
      if (keep[i]) {
        sx += rho[i];
        sy += widths[i];
      }
    }
    const double mx = sx / static_cast<double>(count), my = sy / static_cast<double>(count);
    double sxx = 0.0, sxy = 0.0;
    for (size_t i = 0; i < n; ++i) {
      if (keep[i]) {
        sxx += (rho[i] - mx) * (rho[i] - mx);
        sxy += (rho[i] - mx) * (widths[i] - my);
      }
    }
    const double slope = sxx > 1e-12 ? sxy / sxx : 0.0;
    fit = std::make_pair(my - slope * mx, slope);
    kept.clear();
    for (size_t i = 0; i < n; ++i) {
      residual[i] = widths[i] - (fit->first + fit->second * rho[i]);
      if (keep[i]) kept.push_back(std::abs(residual[i]));
    }
    const double spread = 1.4826 * median(kept) + 0.3;
    std::vector<char> new_keep(n);
    for (size_t i = 0; i < n; ++i) new_keep[i] = residual[i] <= 2.5 * spread;
    if (new_keep == keep) break;
    keep.swap(new_keep);
  }
  return fit;
}

// each ray's angle from the run's middle ray, and that middle ray's angle
std::vector<double> rayOffsets(const PolarImage& view, const std::vector<int>& rows, double& middle) {
  middle = static_cast<double>(rows[rows.size() / 2]) * view.step;
  std::vector<double> offsets(rows.size());
  for (size_t i = 0; i < rows.size(); ++i) offsets[i] = wrapPi(rows[i] * view.step - middle);
  return offsets;
}

// per radius (column) j < n, the coverage-weighted mean of the rays' offsets: the arm's centre there.
// The sums run along the rows of `cover` (rows x columns), each column's in the order of its rays as
// a column at a time would add them: down the columns they were most of an arm's measurement.
std::vector<double> centreOffsets(const std::vector<double>& offsets, const float* cover,
                                  const std::vector<float>& total, int columns, size_t n) {
  std::vector<double> weighted(n, 0.0);
  for (size_t i = 0; i < offsets.size(); ++i) {
    const float* row = &cover[i * columns];
    for (size_t j = 0; j < n; ++j) weighted[j] += offsets[i] * static_cast<double>(row[j]);
  }
  for (size_t j = 0; j < n; ++j) weighted[j] /= total[j] > 1e-6f ? static_cast<double>(total[j]) : 1.0;
  return weighted;
}

// The outline across an arm at each radius: `spans`, the width with the gaps between its first and
// last half-covered rays filled (two things side by side are one span, a blade alone its width), and
// `lateral`, its centre (centreOffsets), px from the run's middle ray.
struct CrossSections {
  std::vector<double> spans, lateral;
};

CrossSections crossSections(const PolarImage& view, const std::vector<double>& centres,
                            const float* cover, const std::vector<double>& rho,
                            const std::vector<double>& widths, int columns, size_t nrows, size_t n) {
  CrossSections out{std::vector<double>(n), std::vector<double>(n)};
  // each radius's first and last half-covered ray, then the gaps between them (row by row, as above)
  std::vector<size_t> lo(n, nrows), hi(n, 0);
  for (size_t i = 0; i < nrows; ++i) {
    const float* row = &cover[i * columns];
    for (size_t j = 0; j < n; ++j) {
      if (row[j] >= 0.5f) {
        lo[j] = std::min(lo[j], i);
        hi[j] = i;
      }
    }
  }
  std::vector<double> gaps(n, 0.0);
  for (size_t i = 0; i < nrows; ++i) {
    const float* row = &cover[i * columns];
    for (size_t j = 0; j < n; ++j)
      if (i > lo[j] && i < hi[j]) gaps[j] += 1.0 - static_cast<double>(row[j]);
  }
  for (size_t j = 0; j < n; ++j) {
    out.spans[j] = widths[j] + gaps[j] * rho[j] * view.step;
    out.lateral[j] = rho[j] * centres[j];
  }
  return out;
}

// Where the width suddenly grows beyond `jump` x its narrowest so far (a cloud merged with a tip).
// With `sections` and `bulge` > 0 samples, a growth is passed over when, within `bulge` samples, the
// arm is one piece no wider than the limit again (two samples running) and its centre is within half
// its narrowest width of where it was before: the blade goes on past something merged beside it for a
// stretch, which the horizon's band running on from a blade it crossed, at another angle, does not.
size_t cutAtJump(const std::vector<double>& widths, size_t n, double jump, double jump_px, size_t bulge = 0,
                 const CrossSections* sections = nullptr) {
  if (n < 8 || jump <= 0.0) return n;
  std::vector<double> running(n);
  double lowest = HUGE_VAL;
  for (size_t i = 0; i < n; ++i) running[i] = lowest = std::min(lowest, std::max(widths[i], kMinWidthPx));
  const size_t start = std::max<size_t>(4, n / 4);
  for (size_t i = start; i < n; ++i) {
    const double limit = jump * running[i - 1] + jump_px;
    const double next = i + 1 < n ? widths[i + 1] : widths[n - 1];
    if (widths[i] <= limit || next <= limit) continue;
    if (!sections || bulge == 0) return i;
    size_t back = 0;
    for (size_t j = i + 2; j + 1 < n && j <= i + bulge; ++j) {
      if (sections->spans[j] <= limit && sections->spans[j + 1] <= limit) {
        back = std::abs(sections->lateral[j] - sections->lateral[i - 1]) <= 0.5 * running[i - 1] ? j : 0;
        break;
      }
    }
    if (back == 0) return i;
    i = back;
  }
  return n;
}

// the width's linear trend along an arm: width = intercept + slope * radius, when `fitted`
struct Trend {
  bool fitted = false;
  double intercept = 0.0, slope = 0.0;
  double at(double radius) const { return intercept + slope * radius; }
};

// the width's robust trend out to `end`, over the radii where the arm has width
Trend widthTrendTo(const std::vector<double>& rho, const std::vector<double>& widths, size_t end, double scale) {
  std::vector<double> r, w;
  r.reserve(end);
  w.reserve(end);
  for (size_t j = 0; j < end; ++j) {
    if (widths[j] > kMinWidthPx * scale) {
      r.push_back(rho[j]);
      w.push_back(widths[j]);
    }
  }
  const auto fit = widthTrend(r, w);
  return fit ? Trend{true, fit->first, fit->second} : Trend{};
}

// the relative change of the width from the root out to `end` by its trend (negative: the arm
// narrows); 0 without a trend
double relativeTaper(const Trend& trend, const std::vector<double>& rho, size_t end, double extent) {
  if (!trend.fitted) return 0.0;
  double absolute = 0.0;
  for (size_t j = 0; j < end; ++j) absolute += std::abs(trend.at(rho[j]));
  return trend.slope * extent / (absolute / static_cast<double>(end) + 1e-6);
}

void measure(ArmMeasurement& arm, const PolarImage& view, const std::vector<int>& rows, int first,
             const cv::Mat& region, const ArmParameters& p) {
  const double scale = p.scale;
  const cv::Point2d hub(view.hub_u, view.hub_v);
  // the region grown by one sample keeps the partial coverage of the edges (sub-pixel)
  const cv::Mat grown = dilate3x3(region);
  const int columns = region.cols;
  const size_t nrows = rows.size();
  const float inv255 = static_cast<float>(1.0 / 255.0);
  // every element written below: not zeroed first (zeroing it was a tenth of the arms' measurement)
  const std::unique_ptr<float[]> cover_buffer(new float[nrows * columns]);
  float* cover = cover_buffer.get();
  std::vector<float> total(columns, 0.0f);
  for (size_t i = 0; i < nrows; ++i) {
    const uint8_t* sample = view.samples.ptr<uint8_t>(rows[i]) + first;
    const uint8_t* g = grown.ptr<uint8_t>(static_cast<int>(i));
    float* c = &cover[i * columns];
    for (int j = 0; j < columns; ++j) {
      c[j] = static_cast<float>(sample[j]) * inv255 * static_cast<float>(g[j]);
      total[j] += c[j];
    }
  }
  std::vector<double> rho(columns), widths(columns);
  size_t last_present = 0, present = 0;
  for (int j = 0; j < columns; ++j) {
    rho[j] = (first + j) * view.radius_step;
    widths[j] = static_cast<double>(total[j]) * rho[j] * view.step;  // px across, per radius
    if (widths[j] > kMinWidthPx * scale) {
      ++present;
      last_present = j;
    }
  }
  if (present < 3) {
    arm.reason = "too small";
    return;
  }
  size_t end = cutAtJump(widths, last_present + 1, p.width_jump, 2.0 * scale);
  Trend trend = widthTrendTo(rho, widths, end, scale);  // the width's trend out to `end`
  double middle = 0.0;
  const std::vector<double> offsets = rayOffsets(view, rows, middle);
  // every radius the arm may keep (`end` never passes last_present + 1)
  const std::vector<double> centres = centreOffsets(offsets, cover, total, columns, last_present + 1);
  if (end <= last_present && p.width_bulge_px > 0.0 &&
      relativeTaper(trend, rho, end, rho[end - 1] - view.disk_radius) > -p.min_taper) {
    // Cut there, the arm would not taper, but a blade's chord can hold out to mid-span: a blade with
    // a cloud beside it two thirds of the way out was cut at the cloud and lost as "untapered"
    // (random scenario 26's Bebop 2 view). Such an arm is measured past a growth it comes back from.
    const CrossSections sections =
        crossSections(view, centres, cover, rho, widths, columns, nrows, last_present + 1);
    const size_t past = cutAtJump(widths, last_present + 1, p.width_jump, 2.0 * scale,
                                  static_cast<size_t>(std::ceil(p.width_bulge_px * scale / view.radius_step)),
                                  &sections);
    if (past != end) {
      end = past;
      trend = widthTrendTo(rho, widths, end, scale);
    }
  }
  widths.resize(end);
  rho.resize(end);
  const double extent = rho.back() - view.disk_radius;
  arm.extent = std::max(extent, 0.0);
  std::vector<char> ok(end);
  size_t on = 0;
  for (size_t j = 0; j < end; ++j) on += ok[j] = widths[j] > kMinWidthPx * scale;
  arm.fill = static_cast<double>(on) / static_cast<double>(end);
  const size_t part = std::max<size_t>(1, end / 4);
  arm.root_width = mean(widths, 0, part);
  arm.far_width = mean(widths, end - part, end);
  arm.outer_taper = meanWidth(widths, 0.8, 0.95) / std::max(meanWidth(widths, 0.45, 0.55), 1e-6);
  // the centre line: per radius, the coverage-weighted mean angle
  std::vector<double> cx(end), cy(end);
  for (size_t j = 0; j < end; ++j) {
    const double angle = middle + centres[j];
    cx[j] = hub.x + rho[j] * std::cos(angle);
    cy[j] = hub.y - rho[j] * std::sin(angle);
  }
  arm.taper = relativeTaper(trend, rho, end, extent);
  for (size_t j = 0; trend.fitted && j < end; ++j)
    ok[j] = ok[j] && widths[j] <= kBulgeRatio * std::max(trend.at(rho[j]), 0.0) + kBulgePx * scale;
  std::vector<double> px, py, pw, pr;
  for (auto* points : {&px, &py, &pw, &pr}) points->reserve(end);
  for (size_t j = 0; j < end; ++j) {
    if (ok[j]) {
      px.push_back(cx[j]);
      py.push_back(cy[j]);
      pw.push_back(widths[j]);
      pr.push_back(rho[j]);
    }
  }
  const size_t points = px.size();
  if (points < 3 || extent < 3.0 * scale) {
    arm.reason = "too short";
    return;
  }
  const auto [xmin, xmax] = std::minmax_element(px.begin(), px.end());
  const auto [ymin, ymax] = std::minmax_element(py.begin(), py.end());
  arm.reaches_border = *xmin <= 1 || *ymin <= 1 || *xmax >= view.image_width - 2 || *ymax >= view.image_height - 2;
  arm.centre_line.resize(points);
  for (size_t i = 0; i < points; ++i) arm.centre_line[i] = {px[i], py[i]};
  const double tail_from = pr.back() - std::max(1.5 * scale, p.tip_fraction * extent);
  double tw = 0.0, tx = 0.0, ty = 0.0;
  for (size_t i = 0; i < points; ++i) {
    if (pr[i] >= tail_from) {
      tw += pw[i];
      tx += px[i] * pw[i];
      ty += py[i] * pw[i];
    }
  }
  arm.has_tip = true;
  arm.tip = {tx / tw, ty / tw};
  arm.length = std::hypot(arm.tip.x - hub.x, arm.tip.y - hub.y);
  std::vector<double> weights(points);
  for (size_t i = 0; i < points; ++i) weights[i] = std::sqrt(pw[i]);
  std::vector<double> rx, ry, rw;
  for (auto* root : {&rx, &ry, &rw}) root->reserve(points);
  double root_min = HUGE_VAL, root_max = -HUGE_VAL;
  for (size_t i = 0; i < points; ++i) {
    if (pr[i] <= view.disk_radius + p.root_fraction * extent) {
      rx.push_back(px[i]);
      ry.push_back(py[i]);
      rw.push_back(weights[i]);
      root_min = std::min(root_min, pr[i]);
      root_max = std::max(root_max, pr[i]);
    }
  }
  const bool whole = rx.size() < 3 || rx.size() == points;
  if (rx.size() < 3) {
    rx = px;
    ry = py;
    rw = weights;
    root_min = *std::min_element(pr.begin(), pr.end());
    root_max = *std::max_element(pr.begin(), pr.end());
  }
  const auto fitted = robustLine(rx, ry, rw);
  if (!fitted) {
    arm.reason = "no axis";
    return;
  }
  cv::Point2d direction = fitted->axis;
  if (direction.dot(fitted->centre - hub) < 0) direction = -direction;
  arm.has_axis = true;
  arm.axis_point = fitted->centre;
  arm.axis_direction = direction;
  arm.direction = imageAngle(direction.x, direction.y);
  arm.hub_offset = std::abs((hub.x - fitted->centre.x) * direction.y - (hub.y - fitted->centre.y) * direction.x);
  const double span = root_max - root_min + 1.0;
  // a line's weight: how well its direction is known (points, their scatter, the span they cover)
  arm.axis_weight = std::sqrt(static_cast<double>(fitted->used)) * span / (fitted->rms + 0.3 * scale);
  cv::Point2d full_direction = fitted->axis;
  if (!whole) {
    if (const auto full = robustLine(px, py, weights)) full_direction = full->axis;
    else full_direction = direction;
  }
  arm.full_direction = full_direction.dot(direction) >= 0 ? full_direction : -full_direction;
}

}  // namespace

namespace {

// The distance transform's value at (u, v) on the window of half-size `window` round it
double blobDistance(const cv::Mat& mask, int u, int v, int window) {
  const int x0 = std::max(0, u - window), y0 = std::max(0, v - window);
  const int x1 = std::min(mask.cols, u + window + 1), y1 = std::min(mask.rows, v + window + 1);
  cv::Mat patch;
  cv::threshold(mask(cv::Range(y0, y1), cv::Range(x0, x1)), patch, 127, 255, cv::THRESH_BINARY);  // >= 128
  // the image border counts as background only where the mask does not run into it
  cv::Mat padded, distance;
  cv::copyMakeBorder(patch, padded, 1, 1, 1, 1, cv::BORDER_REPLICATE);
  cv::distanceTransform(padded, distance, cv::DIST_L2, 5);
  return distance.at<float>(v - y0 + 1, u - x0 + 1);
}

// Most hub blobs are small (the simulator's: median 9 px, 99 % within 24): the transform is made on a
// window of this half-size first (a quarter of the pixels of the usual 48)
constexpr int kFirstWindow = 24;

}  // namespace

double hubBlobRadius(const cv::Mat& mask, const cv::Point2d& hub, int window) {
  if (mask.type() != CV_8U) throw std::invalid_argument("hubBlobRadius: expected a uint8 mask");
  if (!std::isfinite(hub.x) || !std::isfinite(hub.y) || std::abs(hub.x) > 1e9 || std::abs(hub.y) > 1e9) return 0.0;
  const int u = static_cast<int>(std::nearbyint(hub.x)), v = static_cast<int>(std::nearbyint(hub.y));
  if (u < 0 || u >= mask.cols || v < 0 || v >= mask.rows || mask.at<uint8_t>(v, u) < 128) return 0.0;
  if (window > kFirstWindow) {
    // the chamfer distance (integer steps, exact) to a pixel beyond the small window is at least
    // kFirstWindow + 1, its replicated border is background only beside its own nearer background,
    // and within it both windows hold the same pixels: a distance up to kFirstWindow found there is
    // the large window's too (test_line_geometry.py: a nearer background just beyond it)
    const double nearby = blobDistance(mask, u, v, kFirstWindow);
    if (nearby <= kFirstWindow) return nearby;
  }
  return blobDistance(mask, u, v, window);
}

int PolarImage::firstColumn() const {
  return std::min(samples.cols - 1, static_cast<int>(std::ceil(disk_radius / radius_step)));
}

std::vector<std::vector<int>> rayRuns(const PolarImage& view, double min_ray) {
  const int n = static_cast<int>(view.reach.size());
  std::vector<char> good(n);
  int count = 0;
  for (int i = 0; i < n; ++i) count += good[i] = view.reach[i] >= view.disk_radius + min_ray;
  std::vector<std::vector<int>> runs;
  if (count == 0) return runs;
  if (count == n) {
    std::vector<int> all(n);
    std::iota(all.begin(), all.end(), 0);
    splitAtValleys(all, view.reach, runs);
    return runs;
  }
  const int shift = static_cast<int>(std::find(good.begin(), good.end(), 0) - good.begin());  // a bad ray
  std::vector<int> run;
  for (int k = 0; k <= n; ++k) {
    const int row = (k + shift) % n;
    if (k < n && good[row]) {
      run.push_back(row);
    } else if (!run.empty()) {
      splitAtValleys(run, view.reach, runs);
      run.clear();
    }
  }
  return runs;
}

std::vector<ArmMeasurement> measureArms(const PolarImage& view, const ArmParameters& p) {
  CV_Assert(view.samples.type() == CV_8U && view.binary.type() == CV_8U && view.samples.size() == view.binary.size());
  CV_Assert(static_cast<int>(view.reach.size()) == view.samples.rows);
  const int n = view.samples.rows;
  std::vector<std::vector<int>> runs;
  for (auto& run : rayRuns(view, p.min_ray_px)) {
    double longest = -HUGE_VAL;
    for (int row : run) longest = std::max(longest, view.reach[row]);
    if (longest >= std::min(p.min_length_px, view.disk_radius + 3.0 * p.scale)) runs.push_back(std::move(run));
  }
  const int margin = static_cast<int>(std::ceil(p.arm_margin_rad / view.step));
  const int first = view.firstColumn();
  std::vector<int> claimed(n, -1);
  for (size_t k = 0; k < runs.size(); ++k)
    for (int row : runs[k]) claimed[row] = static_cast<int>(k);
  std::vector<ArmMeasurement> arms;
  for (size_t k = 0; k < runs.size(); ++k) {
    const auto& run = runs[k];
    const int own_id = static_cast<int>(k);
    std::vector<int> rows;
    std::vector<char> own;
    auto take = [&](int row) {
      row = ((row % n) + n) % n;
      if (claimed[row] == own_id || claimed[row] == -1) {  // not into a neighbour's rays
        rows.push_back(row);
        own.push_back(claimed[row] == own_id);
      }
    };
    for (int row = run.front() - margin; row < run.front(); ++row) take(row);
    for (int row : run) take(row);
    for (int row = run.back() + 1; row < run.back() + 1 + margin; ++row) take(row);
    double longest = -HUGE_VAL;
    for (int row : run) longest = std::max(longest, view.reach[row]);
    const int last = std::min(view.binary.cols, static_cast<int>(std::ceil(longest / view.radius_step)) + 2);
    if (last <= first + 2) continue;
    cv::Mat window(static_cast<int>(rows.size()), last - first, CV_8U);
    for (size_t i = 0; i < rows.size(); ++i)
      std::copy_n(view.binary.ptr<uint8_t>(rows[i]) + first, last - first, window.ptr<uint8_t>(static_cast<int>(i)));
    cv::Mat labels;
    const int count = cv::connectedComponents(window, labels, 8, CV_32S);
    cv::Mat region = window;
    if (count > 2) {
      // keep only what is connected to the disk through this run's own rays
      std::vector<uint8_t> keep(count, 0);
      bool any = false;
      for (size_t i = 0; i < rows.size(); ++i) {
        if (!own[i]) continue;
        const int* label = labels.ptr<int>(static_cast<int>(i));
        for (int j = 0; j < std::min(2, window.cols); ++j) {
          if (label[j] > 0) keep[label[j]] = 1, any = true;
        }
      }
      if (!any) continue;
      region = cv::Mat(window.size(), CV_8U);
      for (int i = 0; i < window.rows; ++i) {
        const int* label = labels.ptr<int>(i);
        uint8_t* out = region.ptr<uint8_t>(i);
        for (int j = 0; j < window.cols; ++j) out[j] = keep[label[j]];
      }
    }
    ArmMeasurement arm;
    arm.index = own_id;
    arm.reach = longest;
    measure(arm, view, rows, first, region, p);
    arms.push_back(std::move(arm));
  }
  return arms;
}

cv::Point2d traceTip(const cv::Mat& mask, const cv::Point2d& tip, const cv::Point2d& hub,
                     const cv::Point2d& full_direction, const std::vector<cv::Point2d>& centre_line,
                     double far_width, double step_px, int max_steps) {
  CV_Assert(mask.type() == CV_8U);
  cv::Point2d point = tip, direction = tip - hub;
  const double norm = std::hypot(direction.x, direction.y);
  if (norm < 1e-6) return tip;
  direction /= norm;
  if (full_direction.dot(direction) > 0.5 && centre_line.size() >= 6) {
    // the outer part of the centre line points the way the blade goes on
    const size_t tail = std::max<size_t>(3, centre_line.size() / 5);
    const cv::Point2d d = centre_line.back() - centre_line[centre_line.size() - tail];
    if (std::hypot(d.x, d.y) > 1.0) direction = d / std::hypot(d.x, d.y);
  }
  double half = std::max(3.0, 0.5 * far_width + 2.0);
  for (int step = 0; step < max_steps; ++step) {
    const cv::Point2d ahead = point + step_px * direction;
    const cv::Point2d across(-direction.y, direction.x);
    const int reach = static_cast<int>(std::ceil(half));
    int inside = 0, hits = 0;
    double offset_sum = 0.0;
    for (int offset = -reach; offset <= reach; ++offset) {
      const cv::Point2d sample = ahead + static_cast<double>(offset) * across;
      // nearbyint rounds half to even, as numpy's round does
      const long u = std::lrint(std::nearbyint(sample.x)), v = std::lrint(std::nearbyint(sample.y));
      if (u < 0 || u >= mask.cols || v < 0 || v >= mask.rows) continue;
      ++inside;
      if (mask.at<uint8_t>(static_cast<int>(v), static_cast<int>(u)) >= 128) {
        ++hits;
        offset_sum += offset;
      }
    }
    if (!inside || !hits) break;
    const cv::Point2d centre = ahead + (offset_sum / hits) * across;
    const cv::Point2d turn = centre - point;
    const double length = std::hypot(turn.x, turn.y);
    if (length < 1e-6) break;
    const cv::Point2d new_direction = turn / length;
    // a sharp turn is something else touching the blade; the cosine takes lattice values (a shift of
    // 1.5 px over a 2 px step gives 0.8 exactly), so the threshold sits just below one of them and
    // rounding does not decide
    if (new_direction.dot(direction) < 0.8 - 1e-9) break;
    direction = 0.5 * (direction + new_direction);
    direction /= std::hypot(direction.x, direction.y);
    point = centre;
    // the slice narrows with the blade, so a neighbour beside the tip is not followed
    half = std::max(2.0, std::min(half, 0.5 * hits + 2.0));
  }
  return point;
}

}  // namespace detection
}  // namespace wind_turbine_inspection
