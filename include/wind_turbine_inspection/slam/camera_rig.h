// The camera as the SLAM core uses it: the pinhole model (keypoints are undistorted once, then
// everything works on the ideal pinhole), the virtual stereo baseline that turns a depth reading
// into a right-image coordinate (ORB-SLAM2's RGB-D model), the "close point" threshold, and the
// bounds of the undistorted image.
#pragma once

#include "wind_turbine_inspection/slam/pinhole_camera.h"
#include "wind_turbine_inspection/slam/slam_config.h"

namespace wti::slam {

struct CameraRig {
  CameraRig(const PinholeCamera& camera, const DepthConfig& depth);

  PinholeCamera camera;
  double fx, fy, cx, cy;
  double bf;           // pixel x metre
  double baseline;     // m, bf / fx
  double close_depth;  // m, bf * th_depth / fx: closer points count as "close"
  double min_depth;    // m, valid depth readings lie in [min_depth, max_depth]
  double max_depth;    // m, infinity when unlimited
  double max_depth_variation;  // relative spread allowed in a reading's 3x3 neighbourhood; 0 = any
  // bounds of the undistorted image (the corners of the distorted one, undistorted)
  float min_x, max_x, min_y, max_y;

  bool inBounds(double u, double v) const { return u >= min_x && u < max_x && v >= min_y && v < max_y; }
  // A depth reading as the core uses it: the value, or a negative number for "no depth".
  float validDepth(float reading) const;
};

}  // namespace wti::slam
