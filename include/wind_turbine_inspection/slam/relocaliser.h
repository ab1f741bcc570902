// Relocalisation when tracking is lost: the keyframes whose thumbnails look most like the frame
// (a vocabulary-free ranking, after PTAM's small blurred images), descriptor matches against each,
// PnP RANSAC (cv::solvePnPRansac) on the matched map points, pose-only optimisation, and more
// matches by projection until enough inliers agree (ORB-SLAM2's Relocalization).
#pragma once

#include <memory>
#include <vector>

#include "wind_turbine_inspection/slam/frame.h"
#include "wind_turbine_inspection/slam/key_frame.h"
#include "wind_turbine_inspection/slam/map.h"
#include "wind_turbine_inspection/slam/slam_config.h"

namespace wti::slam {

class Relocaliser {
 public:
  Relocaliser(const RelocalisationConfig& config, const OptimizerConfig& optimizer, int min_inliers)
      : config_(config), optimizer_(optimizer), min_inliers_(min_inliers) {}

  // Under the map lock. On success the frame has its pose and inlier matches, and the keyframe
  // it was relocalised against is returned; null otherwise.
  std::shared_ptr<KeyFrame> relocalise(Frame& frame, const Map& map) const;

  // The keyframes ranked by thumbnail similarity to the frame, best first (at most n).
  static std::vector<std::shared_ptr<KeyFrame>> candidates(const Frame& frame, const Map& map, size_t n);

 private:
  RelocalisationConfig config_;
  OptimizerConfig optimizer_;
  int min_inliers_;
};

}  // namespace wti::slam
