#include "wind_turbine_inspection/slam/pinhole_camera.h"

#include <opencv2/calib3d.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace wti::slam {

PinholeCamera::PinholeCamera(int width, int height, double fx, double fy, double cx, double cy,
                             std::vector<double> distortion)
    : width_(width), height_(height), fx_(fx), fy_(fy), cx_(cx), cy_(cy) {
  if (width <= 0 || height <= 0) {
    throw std::invalid_argument("camera image size must be positive, got " + std::to_string(width) + "x" +
                                std::to_string(height));
  }
  if (!(fx > 0.0) || !(fy > 0.0) || !std::isfinite(fx) || !std::isfinite(fy) || !std::isfinite(cx) ||
      !std::isfinite(cy)) {
    throw std::invalid_argument("camera focal lengths must be positive and the principal point finite");
  }
  const auto n = distortion.size();
  if (n != 0 && n != 4 && n != 5 && n != 8) {
    throw std::invalid_argument("camera distortion takes 4, 5 or 8 coefficients, got " + std::to_string(n));
  }
  if (std::any_of(distortion.begin(), distortion.end(), [](double d) { return !std::isfinite(d); })) {
    throw std::invalid_argument("camera distortion coefficients must be finite");
  }
  K_ = (cv::Mat_<double>(3, 3) << fx, 0.0, cx, 0.0, fy, cy, 0.0, 0.0, 1.0);
  if (!distortion.empty()) {  // cv::Mat::reshape refuses an empty matrix
    D_ = cv::Mat(distortion, true).reshape(1, 1);
  }
}

bool PinholeCamera::isDistorted() const {
  return !D_.empty() && cv::countNonZero(D_) > 0;
}

std::optional<Eigen::Vector2d> PinholeCamera::project(const Eigen::Vector3d& p, double min_depth) const {
  if (!(p.z() > min_depth) || !p.allFinite()) {
    return std::nullopt;
  }
  const double inv_z = 1.0 / p.z();
  return Eigen::Vector2d(fx_ * p.x() * inv_z + cx_, fy_ * p.y() * inv_z + cy_);
}

Eigen::Vector3d PinholeCamera::backProject(const Eigen::Vector2d& pixel, double depth) const {
  return Eigen::Vector3d((pixel.x() - cx_) / fx_ * depth, (pixel.y() - cy_) / fy_ * depth, depth);
}

std::vector<cv::Point2f> PinholeCamera::undistort(const std::vector<cv::Point2f>& pixels) const {
  if (pixels.empty() || !isDistorted()) {
    return pixels;
  }
  std::vector<cv::Point2f> ideal;
  // iterate to convergence: the default 5 iterations leave up to 0.5 px at a strong lens's corners
  cv::undistortPoints(pixels, ideal, K_, D_, cv::noArray(), K_,
                      cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 200, 1e-12));
  return ideal;
}

bool PinholeCamera::inImage(const Eigen::Vector2d& pixel, double margin) const {
  return pixel.x() >= -0.5 + margin && pixel.x() <= width_ - 0.5 - margin && pixel.y() >= -0.5 + margin &&
         pixel.y() <= height_ - 0.5 - margin;
}

}  // namespace wti::slam
