// The map: it owns the keyframes and map points (by id, so every traversal is deterministic),
// and it is the one place that edits the graph between them: observations, covisibility, the
// spanning tree, culling and replacing points, culling keyframes. All of it happens under the map
// lock (mutex()), which the tracker holds for a whole frame and the local mapper for each step.
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <vector>

#include "wind_turbine_inspection/slam/key_frame.h"
#include "wind_turbine_inspection/slam/map_point.h"

namespace wti::slam {

class Map {
 public:
  std::mutex& mutex() { return mutex_; }

  uint64_t nextKeyFrameId() { return next_keyframe_id_++; }
  std::shared_ptr<MapPoint> createMapPoint(const Eigen::Vector3d& position, const KeyFrame& reference);
  void addKeyFrame(const std::shared_ptr<KeyFrame>& kf);

  // Point seen at keypoint index of kf: both sides of the edge.
  void addObservation(const std::shared_ptr<MapPoint>& point, const std::shared_ptr<KeyFrame>& kf, size_t index);
  // Forgets that kf sees the point; a point left with fewer than three observations (counting one
  // with depth twice) is culled.
  void eraseObservation(const std::shared_ptr<MapPoint>& point, const std::shared_ptr<KeyFrame>& kf);
  void setBad(const std::shared_ptr<MapPoint>& point);
  // Merges point into by: every observation moves to by (unless that keyframe already sees by).
  void replace(const std::shared_ptr<MapPoint>& point, const std::shared_ptr<MapPoint>& by);
  // Culls a keyframe: drops its edges, hands its children to other parents, keeps its pose
  // relative to its parent. The first keyframe is never culled.
  void setBad(const std::shared_ptr<KeyFrame>& kf);

  // Recomputes kf's covisibility edges (both directions) from the points it shares, and gives it a
  // parent the first time it has an edge.
  void updateConnections(const std::shared_ptr<KeyFrame>& kf, int min_weight);

  size_t keyFrameCount() const { return keyframes_.size(); }
  size_t mapPointCount() const { return points_.size(); }
  std::vector<std::shared_ptr<KeyFrame>> keyFrames() const;
  std::vector<std::shared_ptr<MapPoint>> mapPoints() const;
  std::shared_ptr<KeyFrame> keyFrame(uint64_t id) const;
  uint64_t maxKeyFrameId() const { return next_keyframe_id_ == 0 ? 0 : next_keyframe_id_ - 1; }

  void clear();

 private:
  std::mutex mutex_;
  std::map<uint64_t, std::shared_ptr<KeyFrame>> keyframes_;
  std::map<uint64_t, std::shared_ptr<MapPoint>> points_;
  uint64_t next_keyframe_id_ = 0;
  uint64_t next_point_id_ = 0;
};

}  // namespace wti::slam
