// The pinhole camera of the SLAM core: intrinsics, distortion, projection of map points.
// ROS-free. Keypoints are undistorted once with OpenCV (the same model as the Python side's
// PinholeCamera); after that the SLAM works on the ideal pinhole, as ORB-SLAM2 does.
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <array>
#include <optional>
#include <vector>

namespace wti::slam {

class PinholeCamera {
 public:
  // distortion: plumb_bob k1 k2 p1 p2 [k3] or rational_polynomial (8); empty = none.
  PinholeCamera(int width, int height, double fx, double fy, double cx, double cy,
                std::vector<double> distortion = {});

  int width() const { return width_; }
  int height() const { return height_; }
  double fx() const { return fx_; }
  double fy() const { return fy_; }
  double cx() const { return cx_; }
  double cy() const { return cy_; }
  bool isDistorted() const;
  const cv::Mat& K() const { return K_; }
  const cv::Mat& distortion() const { return D_; }

  // Ideal-pinhole pixel of a camera-frame point; nullopt when the point is not in front (z <= min_depth).
  std::optional<Eigen::Vector2d> project(const Eigen::Vector3d& point_camera, double min_depth = 1e-6) const;
  // Camera-frame point seen at an ideal-pinhole pixel at depth z.
  Eigen::Vector3d backProject(const Eigen::Vector2d& pixel, double depth) const;
  // Removes the lens distortion: where each measured pixel would be on the ideal pinhole.
  std::vector<cv::Point2f> undistort(const std::vector<cv::Point2f>& pixels) const;
  // True when the ideal-pinhole pixel lies inside the image bounds of the undistorted image.
  bool inImage(const Eigen::Vector2d& pixel, double margin = 0.0) const;

 private:
  int width_;
  int height_;
  double fx_, fy_, cx_, cy_;
  cv::Mat K_;
  cv::Mat D_;
};

}  // namespace wti::slam
