// Tracking (ORB-SLAM2's Tracking, RGB-D flavour, that also runs on frames without depth):
// initialisation from the first frame with enough depth-valid keypoints (the map's scale is the
// depth's), then per frame: the constant-velocity motion model with projection matching, the
// reference keyframe by descriptor when that fails, relocalisation when lost, and in every case
// local-map tracking (the points of the keyframes that share points with the frame, projected
// and matched, then a pose-only optimisation). It decides when a frame becomes a keyframe and
// creates map points from its close depth readings. Everything runs under the map lock.
#pragma once

#include <Eigen/Geometry>

#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "wind_turbine_inspection/slam/frame.h"
#include "wind_turbine_inspection/slam/key_frame.h"
#include "wind_turbine_inspection/slam/local_mapper.h"
#include "wind_turbine_inspection/slam/map.h"
#include "wind_turbine_inspection/slam/relocaliser.h"
#include "wind_turbine_inspection/slam/slam_config.h"
#include "wind_turbine_inspection/slam/tracking_state.h"

namespace wti::slam {

struct TrackOutcome {
  TrackingState state = TrackingState::NOT_INITIALISED;
  bool initialised = false;   // this frame initialised the map
  bool relocalised = false;
  bool keyframe_inserted = false;
  bool reset_needed = false;  // lost with too small a map: the caller should reset
  int tracked_points = 0;     // inlier matches to map points
  std::shared_ptr<KeyFrame> reference_keyframe;
  Eigen::Isometry3d T_frame_reference = Eigen::Isometry3d::Identity();  // valid when state is OK
};

class Tracker {
 public:
  Tracker(const SlamConfig& config, Map& map, LocalMapper& mapper);

  // Tracks the frame (under the map lock) and keeps it as the last frame.
  TrackOutcome track(Frame frame);
  void reset();

  TrackingState state() const { return state_; }
  const std::optional<Frame>& lastFrame() const { return last_frame_; }

 private:
  bool initialise(Frame& frame);
  bool trackWithMotionModel(Frame& frame, const Eigen::Isometry3d& predicted_Tcw);
  // The pose the odometry's motion since the last frame predicts (and sets the frame's centre
  // prior), when both frames have odometry and the last one was tracked.
  std::optional<Eigen::Isometry3d> predictFromOdometry(Frame& frame) const;
  // The map height (along up_) the altimeter gives for the frame, once the offset is learnt.
  std::optional<double> altimeterHeight(const Frame& frame) const;
  // Learns the map height's offset from the odometry's after a tracked frame.
  void learnHeightOffset(const Frame& frame);
  bool trackReferenceKeyFrame(Frame& frame, const Eigen::Isometry3d& initial_Tcw);
  bool trackLocalMap(Frame& frame);
  void updateLocalKeyFrames(Frame& frame);
  void updateLocalPoints(const Frame& frame);
  void searchLocalPoints(Frame& frame);
  bool needNewKeyFrame(const Frame& frame) const;
  void createNewKeyFrame(Frame& frame);
  void updateLastFramePose();
  int discardOutliers(Frame& frame) const;
  std::shared_ptr<KeyFrame> goodReference() const;

  SlamConfig config_;
  Map& map_;
  LocalMapper& mapper_;
  Relocaliser relocaliser_;

  TrackingState state_ = TrackingState::NOT_INITIALISED;
  std::optional<Frame> last_frame_;
  bool last_frame_ok_ = false;  // the last frame was tracked (its pose is an estimate)
  Eigen::Isometry3d last_T_frame_reference_ = Eigen::Isometry3d::Identity();
  std::optional<Eigen::Isometry3d> velocity_;  // T_current_last
  std::optional<double> height_offset_;        // map height - odometry height, along up_
  Eigen::Vector3d up_ = Eigen::Vector3d::UnitZ();  // the odometry's up in the map, learnt
  double height_offset_stamp_ = 0.0;
  std::shared_ptr<KeyFrame> reference_keyframe_;
  uint64_t last_keyframe_frame_id_ = 0;
  uint64_t last_relocalisation_frame_id_ = 0;
  int matches_inliers_ = 0;
  std::vector<std::shared_ptr<KeyFrame>> local_keyframes_;
  std::vector<std::shared_ptr<MapPoint>> local_points_;
};

}  // namespace wti::slam
