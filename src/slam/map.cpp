#include "wind_turbine_inspection/slam/map.h"

#include <algorithm>
#include <set>
#include <utility>

namespace wti::slam {

std::shared_ptr<MapPoint> Map::createMapPoint(const Eigen::Vector3d& position, const KeyFrame& reference) {
  auto point = std::make_shared<MapPoint>(next_point_id_++, position, reference.id, reference.frame_id);
  points_[point->id] = point;
  return point;
}

void Map::addKeyFrame(const std::shared_ptr<KeyFrame>& kf) { keyframes_[kf->id] = kf; }

void Map::addObservation(const std::shared_ptr<MapPoint>& point, const std::shared_ptr<KeyFrame>& kf, size_t index) {
  if (point->observations.count(kf->id) != 0) {
    return;
  }
  point->observations[kf->id] = Observation{kf, index};
  point->n_obs += kf->features->hasDepth(index) ? 2 : 1;
  if (point->reference_keyframe.expired()) {
    point->reference_keyframe = kf;
  }
  kf->map_points[index] = point;
}

void Map::eraseObservation(const std::shared_ptr<MapPoint>& point, const std::shared_ptr<KeyFrame>& kf) {
  const auto it = point->observations.find(kf->id);
  if (it == point->observations.end()) {
    return;
  }
  const size_t index = it->second.index;
  point->n_obs -= kf->features->hasDepth(index) ? 2 : 1;
  point->observations.erase(it);
  if (index < kf->map_points.size() && kf->map_points[index] == point) {
    kf->map_points[index] = nullptr;
  }
  const auto reference = point->reference_keyframe.lock();
  if (!reference || reference->id == kf->id) {
    point->reference_keyframe.reset();
    for (const auto& [id, obs] : point->observations) {
      auto other = obs.keyframe.lock();
      if (other && !other->bad) {
        point->reference_keyframe = other;
        break;
      }
    }
  }
  if (point->n_obs <= 2) {
    setBad(point);
  }
}

void Map::setBad(const std::shared_ptr<MapPoint>& point) {
  if (point->bad) {
    return;
  }
  point->bad = true;
  for (const auto& [id, obs] : point->observations) {
    if (auto kf = obs.keyframe.lock()) {
      if (obs.index < kf->map_points.size() && kf->map_points[obs.index] == point) {
        kf->map_points[obs.index] = nullptr;
      }
    }
  }
  point->observations.clear();
  point->n_obs = 0;
  points_.erase(point->id);
}

void Map::replace(const std::shared_ptr<MapPoint>& point, const std::shared_ptr<MapPoint>& by) {
  if (point == by || point->bad || by->bad) {
    return;
  }
  const auto observations = point->observations;
  point->observations.clear();
  point->n_obs = 0;
  point->bad = true;
  point->replaced_by = by;
  for (const auto& [id, obs] : observations) {
    auto kf = obs.keyframe.lock();
    if (!kf) {
      continue;
    }
    if (!by->isIn(kf->id)) {
      kf->map_points[obs.index] = nullptr;
      addObservation(by, kf, obs.index);
    } else if (kf->map_points[obs.index] == point) {
      kf->map_points[obs.index] = nullptr;  // kf already sees `by` at another keypoint
    }
  }
  by->found += point->found;
  by->visible += point->visible;
  by->computeDistinctiveDescriptor();
  points_.erase(point->id);
}

void Map::setBad(const std::shared_ptr<KeyFrame>& kf) {
  if (kf->bad || kf->id == 0) {
    return;
  }
  for (const auto& other : kf->covisibles()) {
    other->eraseConnection(kf->id);
  }
  for (const auto& [other_id, w] : std::map<uint64_t, int>(kf->connectionWeights())) {
    (void)w;
    kf->eraseConnection(other_id);
  }
  for (auto& point : kf->map_points) {
    if (point) {
      auto keep = point;  // eraseObservation clears the slot
      eraseObservation(keep, kf);
    }
  }
  // Spanning tree: each child takes, among the keyframes already re-parented (starting with this
  // one's parent), the one it is most covisible with (ORB-SLAM2's rule).
  std::vector<std::shared_ptr<KeyFrame>> children;
  for (const auto& [id, weak] : kf->children) {
    if (auto child = weak.lock(); child && !child->bad) {
      children.push_back(child);
    }
  }
  std::set<uint64_t> candidates;
  std::map<uint64_t, std::shared_ptr<KeyFrame>> candidate_ptr;
  if (kf->parent) {
    candidates.insert(kf->parent->id);
    candidate_ptr[kf->parent->id] = kf->parent;
  }
  while (!children.empty()) {
    int best_weight = -1;
    size_t best_child = 0;
    std::shared_ptr<KeyFrame> best_parent;
    for (size_t c = 0; c < children.size(); ++c) {
      for (const auto& [other_id, w] : children[c]->connectionWeights()) {
        if (candidates.count(other_id) != 0 && w > best_weight) {
          best_weight = w;
          best_child = c;
          best_parent = candidate_ptr[other_id];
        }
      }
    }
    if (!best_parent) {
      break;
    }
    auto child = children[best_child];
    child->parent = best_parent;
    best_parent->children[child->id] = child;
    candidates.insert(child->id);
    candidate_ptr[child->id] = child;
    children.erase(children.begin() + static_cast<long>(best_child));
  }
  for (const auto& child : children) {  // no covisible candidate: to this keyframe's parent
    child->parent = kf->parent;
    if (kf->parent) {
      kf->parent->children[child->id] = child;
    }
  }
  kf->children.clear();
  if (kf->parent) {
    kf->parent->children.erase(kf->id);
    kf->T_this_parent = kf->pose() * kf->parent->inversePose();
  }
  kf->bad = true;
  kf->releaseFeatures();
  keyframes_.erase(kf->id);
}

void Map::updateConnections(const std::shared_ptr<KeyFrame>& kf, int min_weight) {
  std::map<uint64_t, int> counter;
  std::map<uint64_t, std::shared_ptr<KeyFrame>> ptr;
  for (const auto& point : kf->map_points) {
    if (!point || point->bad) {
      continue;
    }
    for (const auto& [id, obs] : point->observations) {
      if (id == kf->id) {
        continue;
      }
      auto other = obs.keyframe.lock();
      if (!other || other->bad) {
        continue;
      }
      ++counter[id];
      ptr[id] = other;
    }
  }
  if (counter.empty()) {
    return;
  }
  uint64_t best_id = counter.begin()->first;
  int best = 0;
  for (const auto& [id, n] : counter) {
    if (n > best) {
      best = n;
      best_id = id;
    }
  }
  // drop edges that no longer hold, then set the current ones
  for (const auto& [other_id, w] : std::map<uint64_t, int>(kf->connectionWeights())) {
    (void)w;
    if (counter.count(other_id) == 0 || (counter[other_id] < min_weight && other_id != best_id)) {
      kf->eraseConnection(other_id);
      if (auto other = keyFrame(other_id)) {
        other->eraseConnection(kf->id);
      }
    }
  }
  for (const auto& [id, n] : counter) {
    if (n >= min_weight || id == best_id) {
      kf->addConnection(ptr[id], n);
      ptr[id]->addConnection(kf, n);
    }
  }
  if (!kf->parent && kf->id != 0) {
    const auto best_kf = kf->bestCovisibles(1);
    if (!best_kf.empty()) {
      kf->parent = best_kf.front();
      best_kf.front()->children[kf->id] = kf;
    }
  }
}

std::vector<std::shared_ptr<KeyFrame>> Map::keyFrames() const {
  std::vector<std::shared_ptr<KeyFrame>> out;
  out.reserve(keyframes_.size());
  for (const auto& [id, kf] : keyframes_) {
    out.push_back(kf);
  }
  return out;
}

std::vector<std::shared_ptr<MapPoint>> Map::mapPoints() const {
  std::vector<std::shared_ptr<MapPoint>> out;
  out.reserve(points_.size());
  for (const auto& [id, point] : points_) {
    out.push_back(point);
  }
  return out;
}

std::shared_ptr<KeyFrame> Map::keyFrame(uint64_t id) const {
  const auto it = keyframes_.find(id);
  return it == keyframes_.end() ? nullptr : it->second;
}

void Map::clear() {
  // break the parent chains so that the keyframes are freed even if someone holds one
  for (auto& [id, kf] : keyframes_) {
    kf->children.clear();
  }
  keyframes_.clear();
  points_.clear();
  next_keyframe_id_ = 0;
  next_point_id_ = 0;
}

}  // namespace wti::slam
