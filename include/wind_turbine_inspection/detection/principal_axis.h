// The weighted principal axis of a point set, shared by the arm measurement's line fits and the
// blades' edge axes (grouping._principal_axis before both moved to C++).
#pragma once

#include <opencv2/core.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

namespace wind_turbine_inspection {
namespace detection {

// The centroid and unit major axis of the points (xs, ys) weighted by w, those with keep[i] == 0 left
// out: the covariance's eigenvector of its larger eigenvalue in closed form (an axis-aligned scatter
// takes the axis it spreads along).
inline void principalAxis(const std::vector<double>& xs, const std::vector<double>& ys, const std::vector<double>& w,
                          const std::vector<char>& keep, cv::Point2d& centre, cv::Point2d& axis) {
  double total = 0.0, sx = 0.0, sy = 0.0;
  for (size_t i = 0; i < xs.size(); ++i) {
    if (!keep[i]) continue;
    total += w[i];
    sx += xs[i] * w[i];
    sy += ys[i] * w[i];
  }
  const double mx = sx / total, my = sy / total;
  double sxx = 0.0, syy = 0.0, sxy = 0.0;
  for (size_t i = 0; i < xs.size(); ++i) {
    if (!keep[i]) continue;
    const double dx = xs[i] - mx, dy = ys[i] - my;
    sxx += w[i] * dx * dx;
    syy += w[i] * dy * dy;
    sxy += w[i] * dx * dy;
  }
  sxx /= total;
  syy /= total;
  sxy /= total;
  const double half_trace = 0.5 * (sxx + syy), det = sxx * syy - sxy * sxy;
  const double major = half_trace + std::sqrt(std::max(half_trace * half_trace - det, 0.0));
  cv::Point2d a;
  if (std::abs(sxy) > 1e-12) {
    a = {major - syy, sxy};
  } else {
    a = sxx >= syy ? cv::Point2d(1.0, 0.0) : cv::Point2d(0.0, 1.0);
  }
  centre = {mx, my};
  axis = a / std::hypot(a.x, a.y);
}

}  // namespace detection
}  // namespace wind_turbine_inspection
