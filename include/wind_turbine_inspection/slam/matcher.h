// Feature matching, as ORB-SLAM2's ORBmatcher: by projection (a window around where a map point
// should appear, the best Hamming distance inside it, a ratio test between the two best when
// they are at the same level) and by descriptor alone (a keyframe's map points against a frame,
// where ORB-SLAM2 used its bag of words; here all pairs with a ratio test, cheap at our sizes).
// Both check rotation consistency: the keypoint angle differences of all matches go in a 30-bin
// histogram and only the three largest bins survive.
#pragma once

#include <Eigen/Core>

#include <memory>
#include <set>
#include <utility>
#include <vector>

#include "wind_turbine_inspection/slam/frame.h"
#include "wind_turbine_inspection/slam/key_frame.h"
#include "wind_turbine_inspection/slam/map_point.h"

namespace wti::slam {

class Map;

class Matcher {
 public:
  static constexpr int kThHigh = 100;
  static constexpr int kThLow = 50;
  static constexpr int kHistogramBins = 30;

  explicit Matcher(float nn_ratio = 0.6f, bool check_orientation = true)
      : nn_ratio_(nn_ratio), check_orientation_(check_orientation) {}

  // Local map: each point with track_in_view (see Frame::isInFrustum) is searched in a window of
  // th x (2.5 or 4 px by viewing angle) x level scale around its projection.
  int searchByProjection(Frame& frame, const std::vector<std::shared_ptr<MapPoint>>& points, float th) const;

  // Motion model: the last frame's matched points projected into the current frame (whose pose
  // must be set), in a window of th x the last keypoint's scale. With depth, a camera moving
  // forward (backward) by more than the baseline only searches coarser (finer) levels.
  int searchByProjection(Frame& current, const Frame& last, float th, bool use_depth) const;

  // Relocalisation: the keyframe's points not in `already` projected with the frame's pose.
  int searchByProjection(Frame& frame, const KeyFrame& kf, const std::set<uint64_t>& already_found, float th,
                         int max_distance) const;

  // The keyframe's map points matched to the frame's keypoints by descriptor; matches[i] is the
  // point for the frame's keypoint i (null if none).
  int searchByDescriptor(const KeyFrame& kf, const Frame& frame, std::vector<std::shared_ptr<MapPoint>>& matches) const;

  // Pairs (i1, i2) of keypoints without map points in kf1 and kf2 that satisfy the epipolar
  // constraint x1^T F12 x2 = 0 (3.84 sigma^2) and match by descriptor; without depth on either
  // side, keypoints too close to the epipole are skipped.
  int searchForTriangulation(const KeyFrame& kf1, const KeyFrame& kf2, const Eigen::Matrix3d& F12,
                             std::vector<std::pair<size_t, size_t>>& pairs) const;

  // Projects the points into kf; where one lands on a keypoint with a matching descriptor it is
  // either added as an observation or merged with the point kf already has there (the one with
  // fewer observations is replaced). Returns the points fused.
  int fuse(const std::shared_ptr<KeyFrame>& kf, const std::vector<std::shared_ptr<MapPoint>>& points, Map& map,
           float th = 3.0f) const;

 private:
  float nn_ratio_;
  bool check_orientation_;
};

// Fundamental matrix with x1^T F12 x2 = 0 between two keyframes (ideal pinhole pixels).
Eigen::Matrix3d fundamental12(const KeyFrame& kf1, const KeyFrame& kf2);

}  // namespace wti::slam
