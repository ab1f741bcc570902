#include "wind_turbine_inspection/slam/system.h"

#include <opencv2/imgproc.hpp>

#include <chrono>
#include <cmath>
#include <stdexcept>
#include <string>

#include "wind_turbine_inspection/slam/camera_rig.h"
#include "wind_turbine_inspection/slam/features.h"
#include "wind_turbine_inspection/slam/frame.h"
#include "wind_turbine_inspection/slam/key_frame.h"
#include "wind_turbine_inspection/slam/local_mapper.h"
#include "wind_turbine_inspection/slam/map.h"
#include "wind_turbine_inspection/slam/orb_extractor.h"
#include "wind_turbine_inspection/slam/tracker.h"

namespace wti::slam {

namespace {

double millisecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

System::System(const PinholeCamera& camera, const SlamConfig& config) : config_(config) {
  validate(config_);
  rig_ = std::make_shared<const CameraRig>(camera, config_.depth);
  extractor_ = std::make_unique<OrbExtractor>(config_.orb);
  map_ = std::make_unique<Map>();
  mapper_ = std::make_unique<LocalMapper>(config_, *map_);
  tracker_ = std::make_unique<Tracker>(config_, *map_, *mapper_);
}

System::~System() {
  mapper_.reset();  // joins the mapping thread before the map goes
}

TrackingResult System::track(const cv::Mat& image, const cv::Mat& depth_m, double timestamp,
                             const std::optional<Eigen::Isometry3d>& T_odom_camera) {
  const auto start = std::chrono::steady_clock::now();
  if (!std::isfinite(timestamp)) {
    throw std::invalid_argument("timestamp must be finite");
  }
  if (has_timestamp_ && !(timestamp > last_timestamp_)) {
    throw std::invalid_argument("timestamps must increase: " + std::to_string(timestamp) + " after " +
                                std::to_string(last_timestamp_));
  }
  cv::Mat gray;
  if (image.type() == CV_8UC1) {
    gray = image;
  } else if (image.type() == CV_8UC3) {
    cv::cvtColor(image, gray, cv::COLOR_BGR2GRAY);
  } else {
    throw std::invalid_argument("image must be CV_8UC1 or CV_8UC3 (BGR), got type " + std::to_string(image.type()));
  }
  const bool use_depth = config_.depth.use_depth_after_init || !map_initialised_;
  auto features = extractFeatures(gray, use_depth ? depth_m : cv::Mat(), *extractor_, rig_);
  has_timestamp_ = true;
  last_timestamp_ = timestamp;

  TrackingResult result;
  result.keypoints = static_cast<int>(features->size());
  result.depth_keypoints = features->depth_count;
  result.features_ms = millisecondsSince(start);
  bool reset_needed = false;
  {
    std::lock_guard<std::mutex> lock(map_->mutex());
    Frame frame(next_frame_id_++, timestamp, std::move(features));
    if (T_odom_camera && T_odom_camera->matrix().allFinite()) {
      frame.T_odom_camera = T_odom_camera;
    }
    const TrackOutcome outcome = tracker_->track(std::move(frame));
    result.state = outcome.state;
    result.initialised = outcome.initialised;
    result.relocalised = outcome.relocalised;
    result.keyframe_inserted = outcome.keyframe_inserted;
    result.tracked_points = outcome.tracked_points;
    if (outcome.initialised) {
      map_initialised_ = true;
    }
    if (outcome.state == TrackingState::OK && outcome.reference_keyframe) {
      const Eigen::Isometry3d Tcw = outcome.T_frame_reference * outcome.reference_keyframe->resolvedPose();
      result.pose_valid = true;
      result.T_world_camera = Tcw.inverse();
      trajectory_.push_back({timestamp, outcome.reference_keyframe, outcome.T_frame_reference});
    }
    reset_needed = outcome.reset_needed;
  }
  result.tracking_ms = millisecondsSince(start);
  if (reset_needed) {
    reset();
    result.reset = true;
  } else if (!config_.mapping.threaded) {
    const auto mapping_start = std::chrono::steady_clock::now();
    mapper_->processAll();
    result.mapping_ms = millisecondsSince(mapping_start);
  }
  {
    std::lock_guard<std::mutex> lock(map_->mutex());
    result.keyframes = static_cast<int>(map_->keyFrameCount());
    result.map_points = static_cast<int>(map_->mapPointCount());
  }
  return result;
}

void System::reset() {
  mapper_->reset();
  std::lock_guard<std::mutex> lock(map_->mutex());
  resetLocked();
}

void System::resetLocked() {
  tracker_->reset();
  map_->clear();
  trajectory_.clear();
  map_initialised_ = false;
  ++resets_;
}

TrackingState System::state() const {
  std::lock_guard<std::mutex> lock(map_->mutex());
  return tracker_->state();
}

std::vector<StampedPose> System::trajectory() const {
  std::lock_guard<std::mutex> lock(map_->mutex());
  std::vector<StampedPose> out;
  out.reserve(trajectory_.size());
  for (const auto& entry : trajectory_) {
    const Eigen::Isometry3d Tcw = entry.T_frame_reference * entry.reference->resolvedPose();
    out.push_back({entry.timestamp, Tcw.inverse()});
  }
  return out;
}

std::vector<Eigen::Vector3d> System::mapPoints() const {
  std::lock_guard<std::mutex> lock(map_->mutex());
  std::vector<Eigen::Vector3d> out;
  for (const auto& mp : map_->mapPoints()) {
    if (!mp->bad) {
      out.push_back(mp->position);
    }
  }
  return out;
}

MappingStats System::mappingStats() const { return mapper_->stats(); }

size_t System::keyFrameCount() const {
  std::lock_guard<std::mutex> lock(map_->mutex());
  return map_->keyFrameCount();
}

}  // namespace wti::slam
