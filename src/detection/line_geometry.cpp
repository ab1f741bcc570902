#include "wind_turbine_inspection/detection/line_geometry.h"
#include "wind_turbine_inspection/detection/angles.h"
#include "wind_turbine_inspection/detection/mask_morphology.h"
#include "wind_turbine_inspection/detection/principal_axis.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>

namespace wind_turbine_inspection {
namespace detection {
namespace {

constexpr size_t kMaxVoteSegments = 120;  // the vote is quadratic in segments: only the longest take part
constexpr double kVoteLengthCapPx = 30.0;

// Whether the mask dilated by OpenCV's elliptical element (half_widths: ellipseHalfWidths) is set at
// (x, y), nothing set beyond the image: a vote counts only there, and testing its point alone, not
// dilating the whole mask, gives the same bits for a fifth of the vote's time (rows nearest first)
bool nearMask(const cv::Mat& mask, int x, int y, const std::vector<int>& half_widths) {
  const int centre = static_cast<int>(half_widths.size()) / 2;
  auto rowNear = [&](int i) {  // element row i: image row y + i - centre within its half-width of x
    const int row = y + i - centre, reach = half_widths[i];
    if (reach < 0 || row < 0 || row >= mask.rows) return false;
    const uint8_t* in = mask.ptr<uint8_t>(row);
    for (int u = std::max(0, x - reach); u <= std::min(mask.cols - 1, x + reach); ++u)
      if (in[u]) return true;
    return false;
  };
  for (int d = 0; d <= centre; ++d)
    if (rowNear(centre - d) || (d > 0 && rowNear(centre + d))) return true;
  return false;
}

// numpy's float floor division (via fmod, as npy_divmod does)
double floorDivide(double a, double b) {
  const double mod = std::fmod(a, b);
  double div = (a - mod) / b;
  if (mod != 0.0 && ((b < 0.0) != (mod < 0.0))) div -= 1.0;
  if (div == 0.0) return std::copysign(0.0, a / b);
  double floor_div = std::floor(div);
  if (div - floor_div > 0.5) floor_div += 1.0;
  return floor_div;
}

double length(const SegmentPx& s) { return std::hypot(s[2] - s[0], s[3] - s[1]); }

}  // namespace

bool withinDistance(double dx, double dy, double radius) {
  // hypot is within an ulp of the distance, dx^2 + dy^2 within a few of its square: beyond 1e-12 of
  // r^2 either way the squares decide as hypot would; nearer (and for NaN), hypot itself
  const double squared = dx * dx + dy * dy, limit = radius * radius;
  if (squared < limit * (1.0 - 1e-12)) return true;
  if (squared > limit * (1.0 + 1e-12)) return false;
  return std::hypot(dx, dy) <= radius;
}

namespace {

struct Intersection {
  cv::Point2d point;
  double weight;
  int i, j;
};

// the pairs of segment lines crossing at >= min_cross_deg (hub.pairwise_intersections), i < j in
// numpy.triu_indices' order
std::vector<Intersection> pairwiseIntersections(const std::vector<SegmentPx>& segments, double min_cross_deg) {
  const size_t n = segments.size();
  std::vector<cv::Point2d> normals(n);
  std::vector<double> offsets(n), lengths(n);
  for (size_t k = 0; k < n; ++k) {
    const SegmentPx& s = segments[k];
    const double dx = s[2] - s[0], dy = s[3] - s[1];
    lengths[k] = std::hypot(dx, dy);
    const double safe = std::max(lengths[k], 1e-9);
    normals[k] = {-dy / safe, dx / safe};
    offsets[k] = normals[k].x * s[0] + normals[k].y * s[1];
  }
  const double min_sine = std::sin(min_cross_deg * kPi / 180.0);
  std::vector<Intersection> found;
  for (size_t i = 0; i < n; ++i) {
    for (size_t j = i + 1; j < n; ++j) {
      const cv::Point2d &ni = normals[i], &nj = normals[j];
      const double det = ni.x * nj.y - ni.y * nj.x;  // the sine of the crossing angle
      if (!(std::abs(det) >= min_sine)) continue;
      const double x = (offsets[i] * nj.y - offsets[j] * ni.y) / det;
      const double y = (ni.x * offsets[j] - nj.x * offsets[i]) / det;
      found.push_back({{x, y}, std::sqrt(lengths[i] * lengths[j]) * std::abs(det), static_cast<int>(i),
                       static_cast<int>(j)});
    }
  }
  return found;
}

// how far beyond segment s's ends the point lies, and whether it lies well inside it
// (hub._gap_to_segments, one segment)
void gapToSegment(const cv::Point2d& p, const SegmentPx& s, double& gap, bool& crossing) {
  const double dx = s[2] - s[0], dy = s[3] - s[1];
  const double len = std::max(std::hypot(dx, dy), 1e-9);
  const double t = ((p.x - s[0]) * dx + (p.y - s[1]) * dy) / len;
  gap += std::max(0.0, -t) + std::max(0.0, t - len);
  crossing = crossing || std::min(t, len - t) > 3.0 + 0.1 * len;
}

// the point nearest to the lines in the weighted least-squares sense; none when they are (nearly)
// parallel: the normal matrix's condition number beyond 1e6 (hub.nearest_point)
std::optional<cv::Point2d> nearestPoint(const std::vector<Line>& lines, const std::vector<double>& w) {
  double total = 0.0, a00 = 0.0, a01 = 0.0, a11 = 0.0, b0 = 0.0, b1 = 0.0, c0 = 0.0, c1 = 0.0;
  for (size_t k = 0; k < lines.size(); ++k) {
    const double norm = std::max(std::hypot(lines[k].direction.x, lines[k].direction.y), 1e-12);
    const double dx = lines[k].direction.x / norm, dy = lines[k].direction.y / norm;
    const cv::Point2d& p = lines[k].point;
    total += w[k];
    a00 += w[k] * dx * dx;
    a01 += w[k] * dx * dy;
    a11 += w[k] * dy * dy;
    b0 += w[k] * p.x;
    b1 += w[k] * p.y;
    const double along = dx * p.x + dy * p.y;
    c0 += w[k] * dx * along;
    c1 += w[k] * dy * along;
  }
  // sum of w (I - d d^T), and of the same times p
  a00 = total - a00;
  a11 = total - a11;
  a01 = -a01;
  b0 -= c0;
  b1 -= c1;
  const double half_trace = 0.5 * (a00 + a11), det = a00 * a11 - a01 * a01;
  const double root = std::sqrt(std::max(half_trace * half_trace - det, 0.0));
  const double largest = half_trace + root, smallest = half_trace - root;
  if (!(smallest > 0.0) || largest > 1e6 * smallest) return std::nullopt;
  return cv::Point2d((a11 * b0 - a01 * b1) / det, (a00 * b1 - a01 * b0) / det);
}

// the weighted centroid of the lines' pairwise intersections (the paper's hub;
// hub.centroid_of_intersections)
std::optional<cv::Point2d> centroidOfIntersections(const std::vector<Line>& lines, const std::vector<double>& w,
                                                   double min_cross_deg = 10.0) {
  const double min_sine = std::sin(min_cross_deg * kPi / 180.0);
  cv::Point2d found(0.0, 0.0);
  double total = 0.0;
  for (size_t a = 0; a < lines.size(); ++a) {
    for (size_t b = a + 1; b < lines.size(); ++b) {
      const cv::Point2d &da = lines[a].direction, &db = lines[b].direction;
      const double det = da.x * db.y - da.y * db.x;
      if (std::abs(det) < min_sine) continue;
      const cv::Point2d delta = lines[b].point - lines[a].point;
      const double t = (delta.x * db.y - delta.y * db.x) / det;
      const double weight = w[a] * w[b] * det * det;
      found += weight * (lines[a].point + t * da);
      total += weight;
    }
  }
  if (!(total > 0.0)) return std::nullopt;
  return found / total;
}

}  // namespace

std::vector<cv::Point2d> voteHubs(const std::vector<SegmentPx>& all_segments, const cv::Mat& mask,
                                  const HubVoteParameters& parameters) {
  if (mask.type() != CV_8U) throw std::invalid_argument("voteHubs: expected a uint8 mask");
  if (!(parameters.cell_px > 0.0)) throw std::invalid_argument("voteHubs: the cell must be positive");
  std::vector<cv::Point2d> guesses;
  if (all_segments.size() < 2) return guesses;
  const std::vector<SegmentPx> segments(all_segments.begin(),
                                        all_segments.begin() + std::min(all_segments.size(), kMaxVoteSegments));
  std::vector<Intersection> found = pairwiseIntersections(segments, parameters.min_cross_deg);
  const int height = mask.rows, width = mask.cols;
  found.erase(std::remove_if(found.begin(), found.end(),
                             [&](const Intersection& x) {
                               return !(x.point.x >= 0 && x.point.x <= width - 1 && x.point.y >= 0 &&
                                        x.point.y <= height - 1);
                             }),
              found.end());
  if (found.empty()) return guesses;
  const std::vector<int> near = ellipseHalfWidths(2 * static_cast<int>(parameters.near_px) + 1);
  std::vector<double> capped(segments.size());
  for (size_t k = 0; k < segments.size(); ++k) capped[k] = std::min(length(segments[k]), kVoteLengthCapPx);
  // each pair's vote: min(length_i, length_j) (capped) times the sine of the crossing angle, dropped
  // off the mask or well inside a segment, shrinking with the distance beyond the segments' ends
  double sum = 0.0;
  for (Intersection& x : found) {
    const bool on = nearMask(mask, static_cast<int>(x.point.x), static_cast<int>(x.point.y), near);
    double gap = 0.0;
    bool crossing = false;
    gapToSegment(x.point, segments[x.i], gap, crossing);
    gapToSegment(x.point, segments[x.j], gap, crossing);
    const double pair_length = std::min(capped[x.i], capped[x.j]);
    double weight = (x.weight / std::sqrt(std::max(capped[x.i] * capped[x.j], 1e-9))) * pair_length;
    weight = weight * ((on && !crossing) ? 1.0 : 0.0) * std::exp(-gap / (2.0 * pair_length + 10.0));
    x.weight = weight;
    sum += weight;
  }
  if (sum <= 0.0) return guesses;
  const double cell = parameters.cell_px;
  const int cols = static_cast<int>(std::ceil(width / cell)), rows = static_cast<int>(std::ceil(height / cell));
  cv::Mat votes(rows, cols, CV_64F, cv::Scalar(0.0));
  for (const Intersection& x : found) {
    const int row = std::min(static_cast<int>(floorDivide(x.point.y, cell)), rows - 1);
    const int col = std::min(static_cast<int>(floorDivide(x.point.x, cell)), cols - 1);
    votes.at<double>(row, col) += x.weight;
  }
  cv::Mat grid;
  votes.convertTo(grid, CV_32F);
  cv::GaussianBlur(grid, grid, cv::Size(0, 0), 1.5);
  const int suppress = std::max(1, static_cast<int>(std::nearbyint(parameters.separation_px / cell)));
  for (int k = 0; k < std::max(1, parameters.count); ++k) {
    cv::Point peak;
    double best = 0.0;
    cv::minMaxLoc(grid, nullptr, &best, nullptr, &peak);  // the first maximum in row-major order
    if (!(best > 0.0)) break;
    cv::Point2d centre((peak.x + 0.5) * cell, (peak.y + 0.5) * cell);
    for (const double radius : {4.0 * cell, 3.0 * cell, 2.0 * cell}) {
      double total = 0.0;
      cv::Point2d moved(0.0, 0.0);
      for (const Intersection& x : found) {
        if (withinDistance(x.point.x - centre.x, x.point.y - centre.y, radius)) {
          total += x.weight;
          moved += x.weight * x.point;
        }
      }
      if (total <= 0.0) break;
      centre = moved / total;
    }
    guesses.push_back(centre);
    const int r0 = std::max(0, peak.y - suppress), r1 = std::min(rows, peak.y + suppress + 1);
    const int c0 = std::max(0, peak.x - suppress), c1 = std::min(cols, peak.x + suppress + 1);
    grid(cv::Range(r0, r1), cv::Range(c0, c1)).setTo(0.0f);
  }
  return guesses;
}

std::optional<Line> edgeAxis(const std::vector<SegmentPx>& segments, const cv::Point2d& axis_point,
                             const cv::Point2d& axis_direction) {
  const cv::Point2d across(-axis_direction.y, axis_direction.x);
  Line sides[2];
  for (int side = 0; side < 2; ++side) {
    // every start point, then every end point, each weighted by its segment's length
    std::vector<double> xs, ys, weights;
    for (int end = 0; end < 2; ++end) {
      for (const SegmentPx& s : segments) {
        const cv::Point2d middle(0.5 * (s[0] + s[2]), 0.5 * (s[1] + s[3]));
        const double offset = (middle - axis_point).dot(across);
        if (side == 0 ? !(offset > 0.0) : !(offset < 0.0)) continue;
        xs.push_back(s[2 * end]);
        ys.push_back(s[2 * end + 1]);
        weights.push_back(length(s));
      }
    }
    if (xs.empty()) return std::nullopt;
    principalAxis(xs, ys, weights, std::vector<char>(xs.size(), 1), sides[side].point, sides[side].direction);
    if (sides[side].direction.dot(axis_direction) < 0.0) sides[side].direction = -sides[side].direction;
  }
  const cv::Point2d direction = sides[0].direction + sides[1].direction;
  return Line{0.5 * (sides[0].point + sides[1].point),
              direction / std::sqrt(direction.x * direction.x + direction.y * direction.y)};
}

LinesMeeting intersectLines(const std::vector<Line>& lines, const std::vector<double>& weights, bool least_squares,
                            double outlier_px) {
  if (weights.size() != lines.size()) throw std::invalid_argument("intersectLines: one weight per line");
  const size_t n = lines.size();
  std::vector<bool> active(n, true);
  LinesMeeting meeting;
  while (true) {
    std::vector<Line> kept;
    std::vector<double> kept_weights;
    for (size_t k = 0; k < n; ++k) {
      if (!active[k]) continue;
      kept.push_back(lines[k]);
      kept_weights.push_back(weights[k]);
    }
    std::optional<cv::Point2d> hub;
    if (kept.size() >= 2) hub = least_squares ? nearestPoint(kept, kept_weights) : centroidOfIntersections(kept, kept_weights);
    if (!hub) return {std::nullopt, std::vector<double>(n, std::numeric_limits<double>::infinity())};
    meeting.hub = hub;
    meeting.residuals.assign(n, 0.0);
    for (size_t k = 0; k < n; ++k) {
      const cv::Point2d &p = lines[k].point, &d = lines[k].direction;
      meeting.residuals[k] = std::abs((hub->x - p.x) * d.y - (hub->y - p.y) * d.x) / std::max(std::hypot(d.x, d.y), 1e-12);
    }
    if (kept.size() < 3) return meeting;
    size_t worst = 0;
    double worst_residual = -std::numeric_limits<double>::infinity();
    for (size_t k = 0; k < n; ++k) {
      const double candidate = active[k] ? meeting.residuals[k] : -1.0;
      if (candidate > worst_residual) worst_residual = candidate, worst = k;
    }
    double others = -std::numeric_limits<double>::infinity();
    for (size_t k = 0; k < n; ++k)
      if (active[k] && k != worst) others = std::max(others, meeting.residuals[k]);
    if (meeting.residuals[worst] > outlier_px && meeting.residuals[worst] > 3.0 * std::max(others, 1.0)) {
      active[worst] = false;
      continue;
    }
    return meeting;
  }
}

std::vector<ArmEdges> assignSegments(const std::vector<SegmentPx>& segments, const cv::Point2d& hub,
                                     const std::vector<ArmCone>& arms, double arm_margin_rad,
                                     double radial_tolerance, double max_edge_turn_rad) {
  std::vector<ArmEdges> edges(arms.size());
  if (segments.empty() || arms.empty()) return edges;
  const size_t n = segments.size();
  std::vector<double> lengths(n), r_mid(n), offset(n), theta(n);
  std::vector<cv::Point2d> unit(n);
  for (size_t k = 0; k < n; ++k) {
    const SegmentPx& s = segments[k];
    const cv::Point2d a(s[0] - hub.x, s[1] - hub.y), b(s[2] - hub.x, s[3] - hub.y);
    const cv::Point2d middle = 0.5 * (a + b), d = b - a;
    lengths[k] = std::max(std::hypot(d.x, d.y), 1e-9);
    unit[k] = d / lengths[k];
    r_mid[k] = std::hypot(middle.x, middle.y);
    offset[k] = std::abs(a.x * d.y - a.y * d.x) / lengths[k];  // the segment line's distance from the hub
    theta[k] = imageAngle(middle.x, middle.y);
  }
  std::vector<size_t> order(arms.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](size_t x, size_t y) { return -arms[x].extent < -arms[y].extent; });
  std::vector<bool> taken(n, false);
  // the bound on |sin| of the turn; from 90 deg on above any |sin|, so every line passes (the test off)
  const double max_turn = max_edge_turn_rad >= 0.5 * CV_PI ? 2.0 : std::sin(std::max(0.0, max_edge_turn_rad));
  for (const size_t index : order) {
    const ArmCone& arm = arms[index];
    if (!arm.has_axis) continue;
    ArmEdges& mine = edges[index];
    mine.assigned = true;
    const double direction = imageAngle(arm.axis_direction.x, arm.axis_direction.y);
    const double half_width = 0.5 * std::max(arm.root_width, 2.0) + 3.0;
    for (size_t k = 0; k < n; ++k) {
      if (taken[k]) continue;
      const double cone = std::atan2(half_width, std::max(r_mid[k], 1.0)) + arm_margin_rad;
      const bool along = std::abs(wrapPi(theta[k] - direction)) <= cone && r_mid[k] <= arm.length + 5.0;
      const bool radial = offset[k] <= half_width + radial_tolerance * r_mid[k] + 3.0;
      // |sin| of the angle between the segment's line and the axis: an edge runs along its arm
      const bool parallel = std::abs(unit[k].x * arm.axis_direction.y - unit[k].y * arm.axis_direction.x) <= max_turn;
      if (!(along && radial && parallel)) continue;
      taken[k] = true;
      mine.segment_ids.push_back(static_cast<int>(k));
      mine.edge_length += lengths[k];
    }
  }
  return edges;
}

}  // namespace detection
}  // namespace wind_turbine_inspection
