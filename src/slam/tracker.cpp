#include "wind_turbine_inspection/slam/tracker.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <utility>

#include "wind_turbine_inspection/slam/matcher.h"
#include "wind_turbine_inspection/slam/pose_optimizer.h"

namespace wti::slam {

Tracker::Tracker(const SlamConfig& config, Map& map, LocalMapper& mapper)
    : config_(config),
      map_(map),
      mapper_(mapper),
      relocaliser_(config.relocalisation, config.optimizer, config.tracking.min_inliers_after_relocalisation) {}

void Tracker::reset() {
  state_ = TrackingState::NOT_INITIALISED;
  last_frame_.reset();
  last_frame_ok_ = false;
  velocity_.reset();
  height_offset_.reset();
  reference_keyframe_.reset();
  last_keyframe_frame_id_ = 0;
  last_relocalisation_frame_id_ = 0;
  matches_inliers_ = 0;
  local_keyframes_.clear();
  local_points_.clear();
}

std::shared_ptr<KeyFrame> Tracker::goodReference() const {
  auto kf = reference_keyframe_;
  while (kf && kf->bad) {
    kf = kf->parent;
  }
  return kf;
}

TrackOutcome Tracker::track(Frame frame) {
  TrackOutcome outcome;
  if (state_ == TrackingState::NOT_INITIALISED) {
    if (initialise(frame)) {
      state_ = TrackingState::OK;
      outcome.initialised = true;
      outcome.keyframe_inserted = true;
    }
  } else {
    bool ok = false;
    if (state_ == TrackingState::OK) {
      // points replaced by the mapper since the last frame
      for (auto& mp : last_frame_->map_points) {
        if (mp && mp->bad) {
          mp = resolve(mp);
        }
      }
      updateLastFramePose();
      const bool just_relocalised = frame.id < last_relocalisation_frame_id_ + 2;
      const auto from_odometry = predictFromOdometry(frame);
      if (from_odometry && config_.odometry.motion_model) {
        ok = trackWithMotionModel(frame, *from_odometry);
      } else if (velocity_ && !just_relocalised) {
        ok = trackWithMotionModel(frame, *velocity_ * last_frame_->pose());
      }
      if (!ok) {
        ok = trackReferenceKeyFrame(frame, from_odometry ? *from_odometry : last_frame_->pose());
      }
    } else {
      if (auto kf = relocaliser_.relocalise(frame, map_)) {
        ok = true;
        outcome.relocalised = true;
        last_relocalisation_frame_id_ = frame.id;
        reference_keyframe_ = kf;
      }
    }
    frame.reference_keyframe = goodReference();
    if (ok) {
      ok = trackLocalMap(frame);
    }
    state_ = ok ? TrackingState::OK : TrackingState::LOST;
    if (ok) {
      learnHeightOffset(frame);
      if (last_frame_ && last_frame_ok_) {
        velocity_ = frame.pose() * last_frame_->pose().inverse();
      } else {
        velocity_.reset();
      }
      if (needNewKeyFrame(frame)) {
        createNewKeyFrame(frame);
        outcome.keyframe_inserted = true;
      }
      // outliers may go into the keyframe (the BA decides), not into the next frame's tracking
      for (size_t i = 0; i < frame.size(); ++i) {
        if (frame.map_points[i] && frame.outliers[i]) {
          frame.map_points[i] = nullptr;
          frame.outliers[i] = false;
        }
      }
    } else {
      velocity_.reset();
      if (static_cast<int>(map_.keyFrameCount()) <= config_.tracking.reset_if_lost_with_keyframes) {
        outcome.reset_needed = true;
      }
    }
  }
  if (!frame.reference_keyframe) {
    frame.reference_keyframe = goodReference();
  }
  outcome.state = state_;
  outcome.reference_keyframe = frame.reference_keyframe;
  if (state_ == TrackingState::OK && frame.reference_keyframe) {
    outcome.T_frame_reference = frame.pose() * frame.reference_keyframe->inversePose();
    outcome.tracked_points = frame.matchCount();
    last_T_frame_reference_ = outcome.T_frame_reference;
  }
  if (state_ != TrackingState::OK) {
    frame.clearMatches();
  }
  last_frame_ = std::move(frame);
  last_frame_ok_ = state_ == TrackingState::OK;
  return outcome;
}

bool Tracker::initialise(Frame& frame) {
  if (frame.features->depth_count < config_.depth.min_init_points) {
    return false;
  }
  frame.setPose(Eigen::Isometry3d::Identity());
  auto kf = std::make_shared<KeyFrame>(map_.nextKeyFrameId(), frame);
  map_.addKeyFrame(kf);
  for (size_t i = 0; i < frame.size(); ++i) {
    if (!frame.features->hasDepth(i)) {
      continue;
    }
    auto mp = map_.createMapPoint(frame.unproject(i), *kf);
    map_.addObservation(mp, kf, i);
    mp->computeDistinctiveDescriptor();
    mp->updateNormalAndDepth();
    frame.map_points[i] = mp;
  }
  mapper_.insertKeyFrame(kf);
  last_keyframe_frame_id_ = frame.id;
  reference_keyframe_ = kf;
  frame.reference_keyframe = kf;
  local_keyframes_ = {kf};
  local_points_ = map_.mapPoints();
  velocity_.reset();
  return true;
}

void Tracker::updateLastFramePose() {
  // the last frame's pose follows its reference keyframe, which the mapper may have moved
  if (last_frame_ && last_frame_->reference_keyframe) {
    last_frame_->setPose(last_T_frame_reference_ * last_frame_->reference_keyframe->resolvedPose());
  }
}

int Tracker::discardOutliers(Frame& frame) const {
  int in_map = 0;
  for (size_t i = 0; i < frame.size(); ++i) {
    auto& mp = frame.map_points[i];
    if (!mp) {
      continue;
    }
    if (frame.outliers[i]) {
      mp->track_in_view = false;
      mp->last_frame_seen = frame.id;
      mp = nullptr;
      frame.outliers[i] = false;
    } else if (mp->n_obs > 0) {
      ++in_map;
    }
  }
  return in_map;
}

bool Tracker::trackReferenceKeyFrame(Frame& frame, const Eigen::Isometry3d& initial_Tcw) {
  const auto reference = goodReference();
  if (!reference || !last_frame_) {
    return false;
  }
  const Matcher matcher(0.7f, true);
  std::vector<std::shared_ptr<MapPoint>> matches;
  if (matcher.searchByDescriptor(*reference, frame, matches) < config_.tracking.min_reference_matches) {
    return false;
  }
  frame.map_points = std::move(matches);
  std::fill(frame.outliers.begin(), frame.outliers.end(), false);
  frame.setPose(initial_Tcw);
  optimizeFramePose(frame, config_.optimizer);
  return discardOutliers(frame) >= config_.tracking.min_pose_inliers;
}

std::optional<Eigen::Isometry3d> Tracker::predictFromOdometry(Frame& frame) const {
  const auto& c = config_.odometry;
  if (!(c.motion_model || c.prior) || !frame.T_odom_camera || !last_frame_ || !last_frame_ok_ ||
      !last_frame_->T_odom_camera || !(frame.timestamp - last_frame_->timestamp <= c.max_gap_s)) {
    return std::nullopt;
  }
  // T_current_last from the odometry, applied to the last frame's (tracked) pose
  const Eigen::Isometry3d motion = frame.T_odom_camera->inverse() * *last_frame_->T_odom_camera;
  const Eigen::Isometry3d predicted = motion * last_frame_->pose();
  if (c.prior) {
    CentrePrior prior;
    const double sigma = c.prior_sigma_m + c.prior_sigma_fraction * motion.translation().norm();
    prior.centre = predicted.inverse().translation();
    prior.sqrt_information = Eigen::Matrix3d::Identity() / sigma;
    prior.huber = c.prior_huber;
    if (const auto target = altimeterHeight(frame)) {
      // the height the odometry gives along its (learnt) up in the map, fused with the prediction
      const double w_rel = 1.0 / (sigma * sigma);
      const double w_height = 1.0 / (c.height_sigma_m * c.height_sigma_m);
      prior.centre += up_ * (*target - up_.dot(prior.centre)) * (w_height / (w_rel + w_height));
      const Eigen::Matrix3d along = up_ * up_.transpose();
      prior.sqrt_information = (Eigen::Matrix3d::Identity() - along) / sigma + std::sqrt(w_rel + w_height) * along;
    }
    frame.centre_prior = prior;
  }
  return predicted;
}

std::optional<double> Tracker::altimeterHeight(const Frame& frame) const {
  if (!config_.odometry.height_prior || !height_offset_ || !frame.T_odom_camera) {
    return std::nullopt;
  }
  return frame.T_odom_camera->translation().z() + *height_offset_;
}

void Tracker::learnHeightOffset(const Frame& frame) {
  if (!frame.T_odom_camera || !config_.odometry.height_prior) {
    return;
  }
  // the odometry's up in the map (constant but for the two attitudes' noise, hence averaged like
  // the offset: 0.1 deg off at 20 m from the map's origin is 3 cm of height)
  const Eigen::Vector3d up = frame.pose().linear().transpose() * frame.T_odom_camera->linear().transpose().col(2);
  if (!up.allFinite()) {
    return;
  }
  double gain = 1.0;
  if (height_offset_) {
    gain = std::min(1.0, std::max(0.0, frame.timestamp - height_offset_stamp_) / config_.odometry.height_offset_time_s);
  }
  up_ = (height_offset_ ? (up_ + gain * (up - up_)) : up).normalized();
  const double offset = up_.dot(frame.cameraCenter()) - frame.T_odom_camera->translation().z();
  if (!std::isfinite(offset)) {
    return;
  }
  height_offset_ = height_offset_ ? *height_offset_ + gain * (offset - *height_offset_) : offset;
  height_offset_stamp_ = frame.timestamp;
}

bool Tracker::trackWithMotionModel(Frame& frame, const Eigen::Isometry3d& predicted_Tcw) {
  const Matcher matcher(0.9f, true);
  const bool depth = frame.features->depth_count > 0;
  frame.setPose(predicted_Tcw);
  frame.clearMatches();
  const float th = static_cast<float>(config_.tracking.motion_model_radius * (depth ? 1 : 2));
  int matches = matcher.searchByProjection(frame, *last_frame_, th, depth);
  if (matches < config_.tracking.min_motion_matches) {
    frame.clearMatches();
    matches = matcher.searchByProjection(frame, *last_frame_, 2.0f * th, depth);
  }
  if (matches < config_.tracking.min_motion_matches) {
    return false;
  }
  optimizeFramePose(frame, config_.optimizer);
  const int kept = discardOutliers(frame);
  return kept >= config_.tracking.min_pose_inliers;
}

void Tracker::updateLocalKeyFrames(Frame& frame) {
  std::map<uint64_t, std::pair<int, std::shared_ptr<KeyFrame>>> counter;
  for (size_t i = 0; i < frame.size(); ++i) {
    auto& mp = frame.map_points[i];
    if (!mp) {
      continue;
    }
    if (mp->bad) {
      mp = nullptr;
      continue;
    }
    for (const auto& [id, obs] : mp->observations) {
      auto kf = obs.keyframe.lock();
      if (kf && !kf->bad) {
        auto& entry = counter[id];
        ++entry.first;
        entry.second = std::move(kf);
      }
    }
  }
  if (counter.empty()) {
    return;
  }
  local_keyframes_.clear();
  std::shared_ptr<KeyFrame> best;
  int best_count = 0;
  for (const auto& [id, entry] : counter) {
    if (entry.first > best_count) {
      best_count = entry.first;
      best = entry.second;
    }
    entry.second->track_reference_for_frame = frame.id;
    local_keyframes_.push_back(entry.second);
  }
  // plus neighbours, children and parents of those, up to the budget
  const size_t direct = local_keyframes_.size();
  const size_t budget = static_cast<size_t>(config_.tracking.local_map_max_keyframes);
  for (size_t k = 0; k < direct && local_keyframes_.size() < budget; ++k) {
    const auto kf = local_keyframes_[k];
    auto add = [&](const std::shared_ptr<KeyFrame>& other) {
      if (other && !other->bad && other->track_reference_for_frame != frame.id) {
        other->track_reference_for_frame = frame.id;
        local_keyframes_.push_back(other);
        return true;
      }
      return false;
    };
    for (const auto& neighbour : kf->bestCovisibles(static_cast<size_t>(config_.tracking.local_map_neighbours))) {
      if (add(neighbour)) {
        break;
      }
    }
    for (const auto& [id, weak] : kf->children) {
      if (add(weak.lock())) {
        break;
      }
    }
    add(kf->parent);
  }
  if (best) {
    reference_keyframe_ = best;
    frame.reference_keyframe = best;
  }
}

void Tracker::updateLocalPoints(const Frame& frame) {
  local_points_.clear();
  for (const auto& kf : local_keyframes_) {
    for (const auto& mp : kf->map_points) {
      if (mp && !mp->bad && mp->track_reference_for_frame != frame.id) {
        mp->track_reference_for_frame = frame.id;
        local_points_.push_back(mp);
      }
    }
  }
}

void Tracker::searchLocalPoints(Frame& frame) {
  for (auto& mp : frame.map_points) {
    if (!mp) {
      continue;
    }
    if (mp->bad) {
      mp = nullptr;
      continue;
    }
    ++mp->visible;
    mp->last_frame_seen = frame.id;
    mp->track_in_view = false;
  }
  int to_match = 0;
  for (const auto& mp : local_points_) {
    if (mp->last_frame_seen == frame.id || mp->bad) {
      continue;
    }
    if (frame.isInFrustum(*mp, 0.5f)) {
      ++mp->visible;
      ++to_match;
    }
  }
  if (to_match == 0) {
    return;
  }
  const Matcher matcher(0.8f, true);
  float th = static_cast<float>(config_.tracking.local_map_radius);
  if (frame.id < last_relocalisation_frame_id_ + 2) {
    th = 5.0f;
  }
  matcher.searchByProjection(frame, local_points_, th);
}

bool Tracker::trackLocalMap(Frame& frame) {
  updateLocalKeyFrames(frame);
  updateLocalPoints(frame);
  searchLocalPoints(frame);
  optimizeFramePose(frame, config_.optimizer);
  matches_inliers_ = 0;
  for (size_t i = 0; i < frame.size(); ++i) {
    const auto& mp = frame.map_points[i];
    if (!mp) {
      continue;
    }
    if (!frame.outliers[i]) {
      ++mp->found;
      if (mp->n_obs > 0) {
        ++matches_inliers_;
      }
    }
  }
  const bool after_relocalisation =
      frame.id < last_relocalisation_frame_id_ + static_cast<uint64_t>(config_.tracking.max_frames_between_keyframes) &&
      last_relocalisation_frame_id_ > 0;
  if (after_relocalisation && matches_inliers_ < config_.tracking.min_inliers_after_relocalisation) {
    return false;
  }
  return matches_inliers_ >= config_.tracking.min_local_map_inliers;
}

bool Tracker::needNewKeyFrame(const Frame& frame) const {
  const auto& t = config_.tracking;
  const int n_keyframes = static_cast<int>(map_.keyFrameCount());
  if (last_relocalisation_frame_id_ > 0 &&
      frame.id < last_relocalisation_frame_id_ + static_cast<uint64_t>(t.max_frames_between_keyframes) &&
      n_keyframes > t.max_frames_between_keyframes) {
    return false;
  }
  const auto reference = goodReference();
  if (!reference) {
    return false;
  }
  const int min_obs = n_keyframes <= 2 ? 2 : 3;
  const int reference_matches = reference->trackedMapPoints(min_obs);
  const bool idle = mapper_.acceptsKeyFrames();
  const bool depth = frame.features->depth_count > 0;
  int tracked_close = 0;
  int untracked_close = 0;
  if (depth) {
    const double close = frame.features->rig->close_depth;
    for (size_t i = 0; i < frame.size(); ++i) {
      if (frame.features->hasDepth(i) && frame.features->depth[i] < close) {
        if (frame.map_points[i] && !frame.outliers[i]) {
          ++tracked_close;
        } else {
          ++untracked_close;
        }
      }
    }
  }
  const bool need_close = depth && tracked_close < t.close_tracked_min && untracked_close > t.close_untracked_min;
  double ref_ratio = depth ? t.ref_ratio_depth : t.ref_ratio_mono;
  if (n_keyframes < 2) {
    ref_ratio = 0.4;
  }
  const bool c1a = frame.id >= last_keyframe_frame_id_ + static_cast<uint64_t>(t.max_frames_between_keyframes);
  const bool c1b = frame.id >= last_keyframe_frame_id_ + static_cast<uint64_t>(t.min_frames_between_keyframes) && idle;
  const bool c1c = depth && (matches_inliers_ < reference_matches * 0.25 || need_close);
  const bool c2 = (matches_inliers_ < reference_matches * ref_ratio || need_close) && matches_inliers_ > 15;
  if (!((c1a || c1b || c1c) && c2)) {
    return false;
  }
  if (idle) {
    return true;
  }
  mapper_.interruptBundleAdjustment();
  return depth && mapper_.queued() < 3;
}

void Tracker::createNewKeyFrame(Frame& frame) {
  auto kf = std::make_shared<KeyFrame>(map_.nextKeyFrameId(), frame);
  if (const auto target = altimeterHeight(frame)) {
    const Eigen::Vector3d centre = frame.cameraCenter();
    CentrePrior prior;
    prior.centre = centre + up_ * (*target - up_.dot(centre));
    prior.sqrt_information = up_ * up_.transpose() / config_.odometry.height_sigma_m;
    prior.huber = config_.odometry.prior_huber;
    kf->height_prior = prior;
  }
  reference_keyframe_ = kf;
  frame.reference_keyframe = kf;
  if (frame.features->depth_count > 0) {
    // points from the close depth readings (all of them, or the nearest max_new_close_points)
    std::vector<std::pair<float, size_t>> by_depth;
    for (size_t i = 0; i < frame.size(); ++i) {
      if (frame.features->hasDepth(i)) {
        by_depth.emplace_back(frame.features->depth[i], i);
      }
    }
    std::sort(by_depth.begin(), by_depth.end());
    int n_points = 0;
    const double close = frame.features->rig->close_depth;
    for (const auto& [d, i] : by_depth) {
      const auto& existing = frame.map_points[i];
      if (!existing || existing->n_obs < 1) {
        auto mp = map_.createMapPoint(frame.unproject(i), *kf);
        map_.addObservation(mp, kf, i);
        mp->computeDistinctiveDescriptor();
        mp->updateNormalAndDepth();
        frame.map_points[i] = mp;
        frame.outliers[i] = false;
      }
      ++n_points;
      if (d > close && n_points > config_.tracking.max_new_close_points) {
        break;
      }
    }
  }
  mapper_.insertKeyFrame(kf);
  last_keyframe_frame_id_ = frame.id;
}

}  // namespace wti::slam
