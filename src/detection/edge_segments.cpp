#include "wind_turbine_inspection/detection/edge_segments.h"
#include "wind_turbine_inspection/detection/angles.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace wind_turbine_inspection {
namespace detection {
namespace {

// the edge pixels (x, y) in row-major order (numpy.nonzero's)
std::vector<cv::Point> edgePixels(const cv::Mat& edges) {
  if (edges.type() != CV_8U) throw std::invalid_argument("edges: expected a uint8 image");
  std::vector<cv::Point> points;
  for (int y = 0; y < edges.rows; ++y) {
    const uint8_t* row = edges.ptr<uint8_t>(y);
    for (int x = 0; x < edges.cols; ++x)
      if (row[x]) points.emplace_back(x, y);
  }
  return points;
}

// the lines that are no near-duplicate of a stronger one (lines._distinct_lines)
std::vector<cv::Vec2d> distinctLines(const std::vector<cv::Vec2f>& lines, size_t max_lines) {
  const double two_deg = 2.0 * kPi / 180.0;
  std::vector<cv::Vec2d> kept;
  for (size_t k = 0; k < std::min(lines.size(), max_lines); ++k) {
    const double rho = lines[k][0], theta = lines[k][1];
    bool duplicate = false;
    for (const cv::Vec2d& other : kept) {
      const double dt = std::abs(theta - other[1]);
      if ((dt < two_deg && std::abs(rho - other[0]) < 2.0) || (std::abs(dt - kPi) < two_deg && std::abs(rho + other[0]) < 2.0)) {
        duplicate = true;
        break;
      }
    }
    if (!duplicate) kept.emplace_back(rho, theta);
  }
  return kept;
}

}  // namespace

std::vector<cv::Vec4f> houghRuns(const cv::Mat& edges, const std::vector<cv::Vec2f>& lines,
                                 const HoughRunParameters& parameters) {
  const std::vector<cv::Point> points = edgePixels(edges);
  std::vector<cv::Vec4f> out;
  std::vector<float> along;
  const float max_step = static_cast<float>(parameters.max_gap_px + 1.0);
  for (const cv::Vec2d& line : distinctLines(lines, static_cast<size_t>(std::max(0, parameters.max_lines)))) {
    const double rho = line[0], c = std::cos(line[1]), s = std::sin(line[1]);
    const float rho32 = static_cast<float>(rho), c32 = static_cast<float>(c), s32 = static_cast<float>(s);
    along.clear();
    for (const cv::Point& p : points) {
      const float x = static_cast<float>(p.x), y = static_cast<float>(p.y);
      const float distance = x * c32 + y * s32 - rho32;
      if (std::abs(distance) <= 1.0f) along.push_back(x * -s32 + y * c32);
    }
    if (along.size() < 2) continue;
    std::sort(along.begin(), along.end());
    // runs of pixels along the line, split where the gap exceeds max_gap_px
    size_t start = 0;
    for (size_t k = 1; k <= along.size(); ++k) {
      if (k < along.size() && !(along[k] - along[k - 1] > max_step)) continue;
      const float a = along[start], b = along[k - 1];
      if (b - a >= parameters.min_length_px) {
        out.emplace_back(static_cast<float>(rho * c - a * s), static_cast<float>(rho * s + a * c),
                         static_cast<float>(rho * c - b * s), static_cast<float>(rho * s + b * c));
      }
      start = k;
    }
  }
  return out;
}

std::vector<cv::Vec4f> refineSegments(const cv::Mat& edges, const std::vector<cv::Vec4f>& segments) {
  const std::vector<cv::Point> points = edgePixels(edges);
  std::vector<cv::Vec4f> out(segments);
  if (points.size() < 2) return out;
  std::vector<cv::Point2d> near;
  for (size_t i = 0; i < segments.size(); ++i) {
    const double u1 = segments[i][0], v1 = segments[i][1], u2 = segments[i][2], v2 = segments[i][3];
    const double length = std::hypot(u2 - u1, v2 - v1);
    if (length < 1e-6) continue;
    const double dx = (u2 - u1) / length, dy = (v2 - v1) / length;
    near.clear();
    for (const cv::Point& p : points) {
      const double rx = p.x - u1, ry = p.y - v1;
      const double along = rx * dx + ry * dy, across = rx * -dy + ry * dx;
      if (std::abs(across) <= 1.5 && along >= -1.0 && along <= length + 1.0) near.emplace_back(p.x, p.y);
    }
    if (near.size() < 4) continue;
    cv::Point2d centre(0.0, 0.0);
    for (const cv::Point2d& p : near) centre += p;
    centre /= static_cast<double>(near.size());
    double sxx = 0.0, sxy = 0.0, syy = 0.0;
    for (const cv::Point2d& p : near) {
      const cv::Point2d q = p - centre;
      sxx += q.x * q.x;
      sxy += q.x * q.y;
      syy += q.y * q.y;
    }
    // the major axis of the scatter (the covariance's eigenvector of the larger eigenvalue; its
    // scale, numpy's 1 / (n - 1), does not change it)
    const double half_trace = 0.5 * (sxx + syy), det = sxx * syy - sxy * sxy;
    const double major = half_trace + std::sqrt(std::max(half_trace * half_trace - det, 0.0));
    cv::Point2d direction = std::abs(sxy) > 1e-12 * std::max(1.0, major)
                                ? (sxx >= syy ? cv::Point2d(major - syy, sxy) : cv::Point2d(sxy, major - sxx))
                                : (sxx >= syy ? cv::Point2d(1.0, 0.0) : cv::Point2d(0.0, 1.0));
    direction /= std::hypot(direction.x, direction.y);
    if (direction.x * dx + direction.y * dy < 0.0) direction = -direction;
    double t_min = std::numeric_limits<double>::infinity(), t_max = -t_min;
    for (const cv::Point2d& p : near) {
      const double t = (p - centre).dot(direction);
      t_min = std::min(t_min, t);
      t_max = std::max(t_max, t);
    }
    const cv::Point2d a = centre + direction * t_min, b = centre + direction * t_max;
    out[i] = {static_cast<float>(a.x), static_cast<float>(a.y), static_cast<float>(b.x), static_cast<float>(b.y)};
  }
  return out;
}

}  // namespace detection
}  // namespace wind_turbine_inspection
