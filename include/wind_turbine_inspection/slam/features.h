// What one image yields, immutable once extracted and shared by its Frame and, if it becomes
// one, its KeyFrame: keypoints (measured and undistorted), descriptors, a depth and a virtual
// right coordinate per keypoint, a grid over the undistorted keypoints for fast window search,
// and a small blurred thumbnail that ranks keyframes for relocalisation.
#pragma once

#include <opencv2/core.hpp>

#include <memory>
#include <vector>

#include "wind_turbine_inspection/slam/camera_rig.h"
#include "wind_turbine_inspection/slam/scale_pyramid.h"

namespace wti::slam {

class OrbExtractor;

// Keypoint indices bucketed by undistorted position (counting sort: one index array, one offset
// per cell), as ORB-SLAM2's 64 x 48 frame grid.
class FeatureGrid {
 public:
  static constexpr int kCols = 64;
  static constexpr int kRows = 48;

  void build(const std::vector<cv::KeyPoint>& keypoints_un, const CameraRig& rig);
  // Indices of keypoints within a square window of half-size r around (x, y) and closer than r
  // in each axis, at levels [min_level, max_level] (negative: no bound).
  std::vector<size_t> inArea(const std::vector<cv::KeyPoint>& keypoints_un, float x, float y, float r,
                             int min_level = -1, int max_level = -1) const;

 private:
  float min_x_ = 0.0f, min_y_ = 0.0f;
  float inv_cell_w_ = 1.0f, inv_cell_h_ = 1.0f;
  std::vector<int> cell_start_;  // kCols * kRows + 1
  std::vector<int> indices_;
};

struct Features {
  std::shared_ptr<const CameraRig> rig;
  std::shared_ptr<const ScalePyramid> pyramid;
  std::vector<cv::KeyPoint> keypoints;     // as measured (distorted image)
  std::vector<cv::KeyPoint> keypoints_un;  // on the ideal pinhole
  cv::Mat descriptors;                     // CV_8U N x 32
  std::vector<float> depth;                // m, negative = none
  std::vector<float> u_right;              // px, negative = none
  int depth_count = 0;                     // keypoints with a depth
  FeatureGrid grid;
  cv::Mat thumbnail;  // CV_32F, zero mean, unit norm (empty when the image is flat)

  size_t size() const { return keypoints.size(); }
  bool hasDepth(size_t i) const { return depth[i] > 0.0f; }
  std::vector<size_t> inArea(float x, float y, float r, int min_level = -1, int max_level = -1) const {
    return grid.inArea(keypoints_un, x, y, r, min_level, max_level);
  }
};

// Extracts the features of an image. depth: empty (no depth at all) or CV_32FC1 of the image's
// size in metres, where NaN, inf, 0 and readings outside the rig's range mean "no depth"; it is
// read at each keypoint's measured pixel. Throws std::invalid_argument for other inputs.
std::shared_ptr<const Features> extractFeatures(const cv::Mat& gray, const cv::Mat& depth, OrbExtractor& extractor,
                                                const std::shared_ptr<const CameraRig>& rig);

// Similarity of two thumbnails in [-1, 1] (normalised cross-correlation); -1 if either is empty.
double thumbnailSimilarity(const cv::Mat& a, const cv::Mat& b);

}  // namespace wti::slam
