#include "wind_turbine_inspection/slam/local_mapper.h"

#include <algorithm>
#include <chrono>

#include "wind_turbine_inspection/slam/local_bundle_adjuster.h"
#include "wind_turbine_inspection/slam/matcher.h"
#include "wind_turbine_inspection/slam/triangulation.h"

namespace wti::slam {

namespace {

double millisecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

RecentPointVerdict judgeRecentPoint(const MapPoint& point, uint64_t current_keyframe_id, int max_obs_to_cull,
                                    double min_found_ratio) {
  if (point.bad) {
    return RecentPointVerdict::CULL;
  }
  if (point.foundRatio() < min_found_ratio) {
    return RecentPointVerdict::CULL;
  }
  const uint64_t age = current_keyframe_id >= point.first_keyframe_id ? current_keyframe_id - point.first_keyframe_id : 0;
  if (age >= 2 && point.n_obs <= max_obs_to_cull) {
    return RecentPointVerdict::CULL;
  }
  if (age >= 3) {
    return RecentPointVerdict::MATURE;
  }
  return RecentPointVerdict::KEEP_WATCHING;
}

bool isRedundant(const KeyFrame& kf, double ratio, double close_depth) {
  constexpr int kThObs = 3;
  const Features& f = *kf.features;
  const bool depth = kf.hasDepth();
  int points = 0;
  int redundant = 0;
  for (size_t i = 0; i < kf.map_points.size(); ++i) {
    const auto& mp = kf.map_points[i];
    if (!mp || mp->bad) {
      continue;
    }
    if (depth && (!f.hasDepth(i) || f.depth[i] > close_depth)) {
      continue;
    }
    ++points;
    if (mp->n_obs <= kThObs) {
      continue;
    }
    const int level = f.keypoints_un[i].octave;
    int seen = 0;
    for (const auto& [id, obs] : mp->observations) {
      if (id == kf.id) {
        continue;
      }
      const auto other = obs.keyframe.lock();
      if (!other || other->bad) {
        continue;
      }
      if (other->features->keypoints_un[obs.index].octave <= level + 1 && ++seen >= kThObs) {
        break;
      }
    }
    if (seen >= kThObs) {
      ++redundant;
    }
  }
  return points > 0 && redundant > ratio * points;
}

LocalMapper::LocalMapper(const SlamConfig& config, Map& map) : config_(config), map_(map) {
  if (config_.mapping.threaded) {
    thread_ = std::thread([this] { run(); });
  }
}

LocalMapper::~LocalMapper() {
  {
    std::lock_guard<std::mutex> lock(queue_mutex_);
    stop_ = true;
  }
  abort_ba_ = true;
  queue_cv_.notify_all();
  if (thread_.joinable()) {
    thread_.join();
  }
}

void LocalMapper::insertKeyFrame(const std::shared_ptr<KeyFrame>& kf) {
  {
    std::lock_guard<std::mutex> lock(queue_mutex_);
    queue_.push_back(kf);
  }
  abort_ba_ = true;
  queue_cv_.notify_all();
}

bool LocalMapper::acceptsKeyFrames() const {
  std::lock_guard<std::mutex> lock(queue_mutex_);
  return queue_.empty() && !busy_;
}

size_t LocalMapper::queued() const {
  std::lock_guard<std::mutex> lock(queue_mutex_);
  return queue_.size();
}

MappingStats LocalMapper::stats() const {
  std::lock_guard<std::mutex> lock(stats_mutex_);
  return stats_;
}

std::shared_ptr<KeyFrame> LocalMapper::takeNext(bool wait) {
  std::unique_lock<std::mutex> lock(queue_mutex_);
  if (wait) {
    queue_cv_.wait(lock, [this] { return stop_ || !queue_.empty(); });
    if (stop_) {
      return nullptr;
    }
  }
  if (queue_.empty()) {
    return nullptr;
  }
  std::shared_ptr<KeyFrame> kf = queue_.front();
  queue_.pop_front();
  busy_ = true;
  return kf;
}

void LocalMapper::processTaken(const std::shared_ptr<KeyFrame>& kf) {
  process(kf);
  {
    std::lock_guard<std::mutex> lock(queue_mutex_);
    busy_ = false;
  }
  queue_cv_.notify_all();
}

void LocalMapper::processAll() {
  while (const auto kf = takeNext(false)) {
    processTaken(kf);
  }
}

void LocalMapper::run() {
  while (const auto kf = takeNext(true)) {
    processTaken(kf);
  }
}

void LocalMapper::reset() {
  std::unique_lock<std::mutex> lock(queue_mutex_);
  reset_requested_ = true;
  abort_ba_ = true;
  queue_.clear();
  queue_cv_.wait(lock, [this] { return !busy_; });
  recent_points_.clear();
  reset_requested_ = false;
}

void LocalMapper::process(const std::shared_ptr<KeyFrame>& kf) {
  auto new_keyframes_waiting = [this] {
    std::lock_guard<std::mutex> lock(queue_mutex_);
    return !queue_.empty();
  };
  MappingStats step;  // this keyframe's times, added to the totals at the end
  auto finish = [&] {
    std::lock_guard<std::mutex> stats_lock(stats_mutex_);
    ++stats_.keyframes_processed;
    stats_.ms_insertion += step.ms_insertion;
    stats_.ms_triangulation += step.ms_triangulation;
    stats_.ms_fusion += step.ms_fusion;
    stats_.ms_bundle_adjustment += step.ms_bundle_adjustment;
    stats_.ms_keyframe_culling += step.ms_keyframe_culling;
    stats_.bundle_adjustments += step.bundle_adjustments;
  };
  auto start = std::chrono::steady_clock::now();
  {
    std::lock_guard<std::mutex> lock(map_.mutex());
    if (reset_requested_ || kf->bad) {
      return;
    }
    processNewKeyFrame(kf);
    cullRecentPoints(kf);
  }
  step.ms_insertion = millisecondsSince(start);
  start = std::chrono::steady_clock::now();
  {
    std::lock_guard<std::mutex> lock(map_.mutex());
    if (reset_requested_) {
      return;
    }
    createNewMapPoints(kf);
  }
  step.ms_triangulation = millisecondsSince(start);
  if (!new_keyframes_waiting()) {
    start = std::chrono::steady_clock::now();
    std::lock_guard<std::mutex> lock(map_.mutex());
    if (reset_requested_) {
      return;
    }
    searchInNeighbours(kf);
    step.ms_fusion = millisecondsSince(start);
  }
  abort_ba_ = false;
  if (!new_keyframes_waiting()) {
    start = std::chrono::steady_clock::now();
    std::unique_lock<std::mutex> lock(map_.mutex());
    if (reset_requested_) {
      return;
    }
    if (map_.keyFrameCount() > 2) {
      localBundleAdjustment(kf, map_, lock, config_.mapping, config_.optimizer, &abort_ba_);
      step.bundle_adjustments = 1;
    }
    step.ms_bundle_adjustment = millisecondsSince(start);
    start = std::chrono::steady_clock::now();
    if (config_.mapping.cull_keyframes && !reset_requested_) {
      cullKeyFrames(kf);
    }
    step.ms_keyframe_culling = millisecondsSince(start);
  }
  finish();
}

void LocalMapper::processNewKeyFrame(const std::shared_ptr<KeyFrame>& kf) {
  for (size_t i = 0; i < kf->map_points.size(); ++i) {
    auto mp = kf->map_points[i];
    if (!mp) {
      continue;
    }
    mp = resolve(mp);
    if (!mp) {
      kf->map_points[i] = nullptr;
      continue;
    }
    if (!mp->isIn(kf->id)) {
      map_.addObservation(mp, kf, i);
      mp->updateNormalAndDepth();
      mp->computeDistinctiveDescriptor();
    } else if (mp->indexIn(kf->id) == static_cast<int>(i)) {
      recent_points_.push_back(mp);  // created by the tracker from this keyframe's depth
    } else {
      kf->map_points[i] = nullptr;  // the same point matched twice in this keyframe
    }
  }
  map_.updateConnections(kf, config_.mapping.min_covisibility_weight);
  map_.addKeyFrame(kf);
}

void LocalMapper::cullRecentPoints(const std::shared_ptr<KeyFrame>& kf) {
  const int max_obs = kf->hasDepth() ? 3 : 2;
  uint64_t culled = 0;
  for (auto it = recent_points_.begin(); it != recent_points_.end();) {
    const auto verdict = judgeRecentPoint(**it, kf->id, max_obs, config_.mapping.min_found_ratio);
    if (verdict == RecentPointVerdict::CULL) {
      if (!(*it)->bad) {
        map_.setBad(*it);
        ++culled;
      }
      it = recent_points_.erase(it);
    } else if (verdict == RecentPointVerdict::MATURE) {
      it = recent_points_.erase(it);
    } else {
      ++it;
    }
  }
  std::lock_guard<std::mutex> stats_lock(stats_mutex_);
  stats_.points_culled += culled;
}

void LocalMapper::createNewMapPoints(const std::shared_ptr<KeyFrame>& kf) {
  const bool depth = kf->hasDepth();
  const size_t nn = static_cast<size_t>(config_.mapping.triangulation_neighbours * (depth ? 1 : 2));
  const auto neighbours = kf->bestCovisibles(nn);
  const Matcher matcher(0.6f, false);
  const Eigen::Vector3d center = kf->cameraCenter();
  const View view1{*kf->features, kf->pose()};
  std::vector<std::pair<size_t, size_t>> pairs;
  uint64_t created = 0;
  for (const auto& other : neighbours) {
    const double baseline = (other->cameraCenter() - center).norm();
    if (depth) {
      if (baseline < other->features->rig->baseline) {
        continue;
      }
    } else {
      const double median_depth = other->sceneDepth(0.5);
      if (median_depth <= 0.0 || baseline / median_depth < 0.01) {
        continue;
      }
    }
    matcher.searchForTriangulation(*kf, *other, fundamental12(*kf, *other), pairs);
    const View view2{*other->features, other->pose()};
    for (const auto& [i1, i2] : pairs) {
      if (kf->map_points[i1] || other->map_points[i2]) {
        continue;
      }
      const auto point = triangulateMatch(view1, i1, view2, i2, config_.optimizer);
      if (!point) {
        continue;
      }
      auto mp = map_.createMapPoint(*point, *kf);
      map_.addObservation(mp, kf, i1);
      map_.addObservation(mp, other, i2);
      mp->computeDistinctiveDescriptor();
      mp->updateNormalAndDepth();
      recent_points_.push_back(mp);
      ++created;
    }
  }
  std::lock_guard<std::mutex> stats_lock(stats_mutex_);
  stats_.points_created += created;
}

void LocalMapper::searchInNeighbours(const std::shared_ptr<KeyFrame>& kf) {
  const bool depth = kf->hasDepth();
  const size_t nn = static_cast<size_t>(config_.mapping.fusion_neighbours * (depth ? 1 : 2));
  std::vector<std::shared_ptr<KeyFrame>> targets;
  for (const auto& other : kf->bestCovisibles(nn)) {
    if (other->fuse_target_for_keyframe == kf->id) {
      continue;
    }
    other->fuse_target_for_keyframe = kf->id;
    targets.push_back(other);
  }
  const size_t first_ring = targets.size();
  for (size_t t = 0; t < first_ring; ++t) {
    for (const auto& second : targets[t]->bestCovisibles(5)) {
      if (second->fuse_target_for_keyframe == kf->id || second->id == kf->id) {
        continue;
      }
      second->fuse_target_for_keyframe = kf->id;
      targets.push_back(second);
    }
  }
  const Matcher matcher;
  uint64_t fused = 0;
  std::vector<std::shared_ptr<MapPoint>> own;
  for (const auto& mp : kf->map_points) {
    if (mp && !mp->bad) {
      own.push_back(mp);
    }
  }
  for (const auto& target : targets) {
    fused += static_cast<uint64_t>(matcher.fuse(target, own, map_));
  }
  std::vector<std::shared_ptr<MapPoint>> candidates;
  for (const auto& target : targets) {
    for (const auto& mp : target->map_points) {
      if (mp && !mp->bad && mp->fuse_candidate_for_keyframe != kf->id) {
        mp->fuse_candidate_for_keyframe = kf->id;
        candidates.push_back(mp);
      }
    }
  }
  fused += static_cast<uint64_t>(matcher.fuse(kf, candidates, map_));
  for (const auto& mp : kf->map_points) {
    if (mp && !mp->bad) {
      mp->computeDistinctiveDescriptor();
      mp->updateNormalAndDepth();
    }
  }
  map_.updateConnections(kf, config_.mapping.min_covisibility_weight);
  std::lock_guard<std::mutex> stats_lock(stats_mutex_);
  stats_.points_fused += fused;
}

void LocalMapper::cullKeyFrames(const std::shared_ptr<KeyFrame>& kf) {
  const double close_depth = kf->features->rig->close_depth;
  uint64_t culled = 0;
  for (const auto& other : kf->covisibles()) {
    if (other->id == 0 || other->bad) {
      continue;
    }
    if (isRedundant(*other, config_.mapping.redundant_ratio, close_depth)) {
      map_.setBad(other);
      ++culled;
    }
  }
  std::lock_guard<std::mutex> stats_lock(stats_mutex_);
  stats_.keyframes_culled += culled;
}

}  // namespace wti::slam
