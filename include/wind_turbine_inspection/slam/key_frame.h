// A keyframe: a frame kept in the map, with its pose (refined by local bundle adjustment), the
// map point seen at each keypoint, its covisibility edges (keyframes sharing points, weighted by
// how many) and its place in the spanning tree. A culled ("bad") keyframe keeps its pose relative
// to its parent, so the trajectory of the frames that referenced it can still be composed.
#pragma once

#include <Eigen/Geometry>

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <vector>

#include "wind_turbine_inspection/slam/features.h"
#include "wind_turbine_inspection/slam/frame.h"
#include "wind_turbine_inspection/slam/map_point.h"

namespace wti::slam {

class Frame;

class KeyFrame : public std::enable_shared_from_this<KeyFrame> {
 public:
  KeyFrame(uint64_t id, const Frame& frame);

  const uint64_t id;
  const uint64_t frame_id;
  const double timestamp;
  std::shared_ptr<const Features> features;  // emptied when the keyframe is culled (releaseFeatures)
  std::vector<std::shared_ptr<MapPoint>> map_points;  // per keypoint, null = none
  // the altimeter's height for this keyframe's centre (along the odometry's up), held in the local
  // bundle adjustment so that the map, not only the frame, keeps to it
  std::optional<CentrePrior> height_prior;

  const Eigen::Isometry3d& pose() const { return Tcw_; }  // world -> camera
  Eigen::Isometry3d inversePose() const { return Tcw_.inverse(); }
  Eigen::Vector3d cameraCenter() const { return Tcw_.inverse().translation(); }
  void setPose(const Eigen::Isometry3d& Tcw) { Tcw_ = Tcw; }
  // The world -> camera pose, through the parent chain if this keyframe was culled.
  Eigen::Isometry3d resolvedPose() const;

  // covisibility (kept by Map::updateConnections)
  void addConnection(const std::shared_ptr<KeyFrame>& other, int weight);
  void eraseConnection(uint64_t other_id);
  int weight(uint64_t other_id) const;
  std::vector<std::shared_ptr<KeyFrame>> bestCovisibles(size_t n) const;  // by weight, good ones only
  std::vector<std::shared_ptr<KeyFrame>> covisibles() const { return bestCovisibles(SIZE_MAX); }
  const std::map<uint64_t, int>& connectionWeights() const { return weights_; }

  // spanning tree
  std::shared_ptr<KeyFrame> parent;  // strong: a culled keyframe's chain must stay composable
  std::map<uint64_t, std::weak_ptr<KeyFrame>> children;
  bool bad = false;
  Eigen::Isometry3d T_this_parent = Eigen::Isometry3d::Identity();  // set when culled

  // Map points with at least min_obs observations.
  int trackedMapPoints(int min_obs) const;
  // Median depth of its map points in this camera (q = 0.5), or another quantile.
  double sceneDepth(double q = 0.5) const;
  bool hasDepth() const { return features->depth_count > 0; }
  // A culled keyframe only has to keep its pose: its keypoints and descriptors go (the trajectory
  // may hold it for the rest of the flight).
  void releaseFeatures();

  // scratch of the tracker and the mapper
  uint64_t track_reference_for_frame = MapPoint::kNone;
  uint64_t fuse_target_for_keyframe = MapPoint::kNone;
  uint64_t ba_local_for_keyframe = MapPoint::kNone;
  uint64_t ba_fixed_for_keyframe = MapPoint::kNone;
  uint64_t reloc_query = MapPoint::kNone;

 private:
  void sortConnections();

  Eigen::Isometry3d Tcw_;
  std::map<uint64_t, int> weights_;
  std::map<uint64_t, std::weak_ptr<KeyFrame>> connected_;
  std::vector<std::weak_ptr<KeyFrame>> ordered_;  // by weight, descending (ties: lower id first)
};

}  // namespace wti::slam
