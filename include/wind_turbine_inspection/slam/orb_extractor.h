// ORB features as ORB-SLAM2 extracts them: FAST corners on a scale pyramid, a per-level budget
// that falls geometrically with the level, an even spread over each level by a quadtree (the best
// corner of every leaf), the intensity-centroid orientation, and OpenCV's rotated BRIEF descriptor.
#pragma once

#include <opencv2/core.hpp>
#include <opencv2/features2d.hpp>

#include <vector>

#include "wind_turbine_inspection/slam/scale_pyramid.h"
#include "wind_turbine_inspection/slam/slam_config.h"

namespace wti::slam {

class OrbExtractor {
 public:
  explicit OrbExtractor(const OrbConfig& config);

  // gray: CV_8UC1. Keypoints in level-0 pixels (octave = level, angle in degrees, size = the
  // patch at that level), descriptors CV_8U N x 32, row i for keypoint i.
  void extract(const cv::Mat& gray, std::vector<cv::KeyPoint>& keypoints, cv::Mat& descriptors);

  const ScalePyramid& pyramid() const { return pyramid_; }
  const std::vector<int>& featuresPerLevel() const { return features_per_level_; }

 private:
  void buildPyramid(const cv::Mat& gray);
  void detectLevel(int level, std::vector<cv::KeyPoint>& out) const;

  OrbConfig config_;
  ScalePyramid pyramid_;
  std::vector<int> features_per_level_;
  std::vector<int> umax_;  // the circular patch of the orientation, row half-widths
  std::vector<cv::Mat> levels_;
  cv::Ptr<cv::ORB> descriptor_;
};

// Keeps at most n of the keypoints, spread over [x0, x1) x [y0, y1): the region is split like a
// quadtree (the most populated cell first) until there are n cells or none can be split, and the
// strongest corner of each cell is kept. Exposed for tests.
std::vector<cv::KeyPoint> distributeQuadtree(const std::vector<cv::KeyPoint>& keypoints, float x0, float x1,
                                             float y0, float y1, int n);

// Keeps at most n of the keypoints in [0, width) x [0, height), spread by a fixed grid of about
// n / per_cell square cells: every cell's strongest corner first, then every cell's second
// strongest, and so on, until n are kept. Fixed cells make the choice more repeatable from frame
// to frame than the quadtree, whose cells follow the corners themselves. Exposed for tests.
std::vector<cv::KeyPoint> distributeGrid(const std::vector<cv::KeyPoint>& keypoints, float width, float height, int n,
                                         double per_cell);

}  // namespace wti::slam
