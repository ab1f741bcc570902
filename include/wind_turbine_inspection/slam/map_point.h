// A 3-D point of the map: position in the world (SLAM map) frame, the keyframes that observe it
// (by keyframe id, so iteration order is deterministic), its representative descriptor, mean
// viewing direction and the distance range in which its descriptor is valid (from the pyramid
// level it was seen at). The graph operations that touch keyframes too (observe, forget, replace,
// cull) live in Map; the fields prefixed track_/fuse_/ba_ are per-frame scratch of the tracker
// and the mapper, which only ever touch them under the map lock.
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <cstdint>
#include <limits>
#include <map>
#include <memory>

namespace wti::slam {

class KeyFrame;
struct ScalePyramid;

struct Observation {
  std::weak_ptr<KeyFrame> keyframe;
  size_t index;  // keypoint index in that keyframe
};

class MapPoint {
 public:
  static constexpr uint64_t kNone = std::numeric_limits<uint64_t>::max();

  MapPoint(uint64_t id, const Eigen::Vector3d& position, uint64_t first_keyframe_id, uint64_t first_frame_id);

  const uint64_t id;
  const uint64_t first_keyframe_id;
  const uint64_t first_frame_id;
  Eigen::Vector3d position;
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();  // mean viewing direction, unit
  float min_distance = 0.0f;
  float max_distance = 0.0f;
  cv::Mat descriptor;  // 1 x 32 CV_8U

  std::map<uint64_t, Observation> observations;
  int n_obs = 0;  // observations; one with depth counts twice (ORB-SLAM2)
  std::weak_ptr<KeyFrame> reference_keyframe;
  bool bad = false;
  std::weak_ptr<MapPoint> replaced_by;

  int visible = 1;  // frames in which it was in view ...
  int found = 1;    // ... and in which it was matched
  float foundRatio() const { return static_cast<float>(found) / static_cast<float>(visible); }

  bool isIn(uint64_t keyframe_id) const { return observations.count(keyframe_id) != 0; }
  int indexIn(uint64_t keyframe_id) const;

  // The observation's descriptor with the least median distance to the others.
  void computeDistinctiveDescriptor();
  // Mean viewing direction and the distance range, from the observations and the reference keyframe.
  void updateNormalAndDepth();
  int predictLevel(float distance, const ScalePyramid& pyramid) const;

  // scratch of the tracker (projection into the current frame) and of the mapper
  bool track_in_view = false;
  float track_proj_x = 0.0f, track_proj_y = 0.0f, track_proj_xr = 0.0f;
  int track_level = 0;
  float track_view_cos = 0.0f;
  uint64_t track_reference_for_frame = kNone;
  uint64_t last_frame_seen = kNone;
  uint64_t fuse_candidate_for_keyframe = kNone;
  uint64_t ba_local_for_keyframe = kNone;
};

// Follows replaced_by to the point that stands for it now (null if that one is bad too).
std::shared_ptr<MapPoint> resolve(const std::shared_ptr<MapPoint>& point);

}  // namespace wti::slam
