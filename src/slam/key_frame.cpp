#include "wind_turbine_inspection/slam/key_frame.h"

#include <algorithm>

#include "wind_turbine_inspection/slam/frame.h"

namespace wti::slam {

KeyFrame::KeyFrame(uint64_t kf_id, const Frame& frame)
    : id(kf_id),
      frame_id(frame.id),
      timestamp(frame.timestamp),
      features(frame.features),
      map_points(frame.map_points),
      Tcw_(frame.pose()) {}

Eigen::Isometry3d KeyFrame::resolvedPose() const {
  if (!bad) {
    return Tcw_;
  }
  Eigen::Isometry3d T = T_this_parent;
  const KeyFrame* kf = parent.get();
  for (int hops = 0; kf != nullptr && hops < 100000; ++hops) {
    if (!kf->bad) {
      return T * kf->Tcw_;
    }
    T = T * kf->T_this_parent;
    kf = kf->parent.get();
  }
  return Tcw_;  // no good ancestor (cannot happen: the first keyframe is never culled)
}

void KeyFrame::addConnection(const std::shared_ptr<KeyFrame>& other, int w) {
  weights_[other->id] = w;
  connected_[other->id] = other;
  sortConnections();
}

void KeyFrame::eraseConnection(uint64_t other_id) {
  if (weights_.erase(other_id) != 0) {
    connected_.erase(other_id);
    sortConnections();
  }
}

int KeyFrame::weight(uint64_t other_id) const {
  const auto it = weights_.find(other_id);
  return it == weights_.end() ? 0 : it->second;
}

void KeyFrame::sortConnections() {
  std::vector<std::pair<int, uint64_t>> by_weight;
  by_weight.reserve(weights_.size());
  for (const auto& [other, w] : weights_) {
    by_weight.emplace_back(w, other);
  }
  std::sort(by_weight.begin(), by_weight.end(), [](const auto& a, const auto& b) {
    return a.first != b.first ? a.first > b.first : a.second < b.second;
  });
  ordered_.clear();
  for (const auto& [w, other] : by_weight) {
    ordered_.push_back(connected_[other]);
  }
}

std::vector<std::shared_ptr<KeyFrame>> KeyFrame::bestCovisibles(size_t n) const {
  std::vector<std::shared_ptr<KeyFrame>> out;
  for (const auto& weak : ordered_) {
    if (out.size() >= n) {
      break;
    }
    auto kf = weak.lock();
    if (kf && !kf->bad) {
      out.push_back(std::move(kf));
    }
  }
  return out;
}

void KeyFrame::releaseFeatures() {
  auto light = std::make_shared<Features>();
  light->rig = features->rig;
  light->pyramid = features->pyramid;
  light->depth_count = features->depth_count;
  light->descriptors = cv::Mat(0, 32, CV_8U);
  features = std::move(light);
  map_points.clear();
  map_points.shrink_to_fit();
}

int KeyFrame::trackedMapPoints(int min_obs) const {
  int n = 0;
  for (const auto& mp : map_points) {
    if (mp && !mp->bad && (min_obs <= 0 || mp->n_obs >= min_obs)) {
      ++n;
    }
  }
  return n;
}

double KeyFrame::sceneDepth(double q) const {
  std::vector<double> depths;
  depths.reserve(map_points.size());
  for (const auto& mp : map_points) {
    if (mp && !mp->bad) {
      depths.push_back((Tcw_ * mp->position).z());
    }
  }
  if (depths.empty()) {
    return -1.0;
  }
  const size_t k = std::min(depths.size() - 1, static_cast<size_t>(q * static_cast<double>(depths.size() - 1)));
  std::nth_element(depths.begin(), depths.begin() + static_cast<long>(k), depths.end());
  return depths[k];
}

}  // namespace wti::slam
