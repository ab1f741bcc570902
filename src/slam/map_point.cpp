#include "wind_turbine_inspection/slam/map_point.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "wind_turbine_inspection/slam/hamming.h"
#include "wind_turbine_inspection/slam/key_frame.h"
#include "wind_turbine_inspection/slam/scale_pyramid.h"

namespace wti::slam {

MapPoint::MapPoint(uint64_t point_id, const Eigen::Vector3d& pos, uint64_t first_kf, uint64_t first_frame)
    : id(point_id), first_keyframe_id(first_kf), first_frame_id(first_frame), position(pos) {}

int MapPoint::indexIn(uint64_t keyframe_id) const {
  const auto it = observations.find(keyframe_id);
  return it == observations.end() ? -1 : static_cast<int>(it->second.index);
}

void MapPoint::computeDistinctiveDescriptor() {
  std::vector<cv::Mat> descriptors;
  descriptors.reserve(observations.size());
  for (const auto& [kf_id, obs] : observations) {
    const auto kf = obs.keyframe.lock();
    if (kf && !kf->bad) {
      descriptors.push_back(kf->features->descriptors.row(static_cast<int>(obs.index)));
    }
  }
  if (descriptors.empty()) {
    return;
  }
  const size_t n = descriptors.size();
  std::vector<std::vector<int>> distances(n, std::vector<int>(n, 0));
  for (size_t i = 0; i < n; ++i) {
    for (size_t j = i + 1; j < n; ++j) {
      distances[i][j] = distances[j][i] = hammingDistance(descriptors[i], descriptors[j]);
    }
  }
  int best_median = 257;
  size_t best = 0;
  for (size_t i = 0; i < n; ++i) {
    std::vector<int> row = distances[i];
    std::nth_element(row.begin(), row.begin() + static_cast<long>((n - 1) / 2), row.end());
    const int median = row[(n - 1) / 2];
    if (median < best_median) {
      best_median = median;
      best = i;
    }
  }
  descriptor = descriptors[best].clone();
}

void MapPoint::updateNormalAndDepth() {
  auto reference = reference_keyframe.lock();
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  int n = 0;
  for (const auto& [kf_id, obs] : observations) {
    const auto kf = obs.keyframe.lock();
    if (!kf || kf->bad) {
      continue;
    }
    const Eigen::Vector3d ray = position - kf->cameraCenter();
    if (ray.norm() > 0.0) {
      sum += ray.normalized();
      ++n;
    }
    if (!reference || reference->bad) {
      reference = kf;
    }
  }
  if (n == 0 || !reference) {
    return;
  }
  reference_keyframe = reference;
  normal = sum.normalized();
  const int index = indexIn(reference->id);
  if (index < 0) {
    return;
  }
  const auto& pyramid = *reference->features->pyramid;
  const float distance = static_cast<float>((position - reference->cameraCenter()).norm());
  const int level = reference->features->keypoints_un[static_cast<size_t>(index)].octave;
  max_distance = distance * pyramid.scale[level];
  min_distance = max_distance / pyramid.scale[pyramid.n_levels - 1];
}

int MapPoint::predictLevel(float distance, const ScalePyramid& pyramid) const {
  return pyramid.predictLevel(distance, max_distance);
}

std::shared_ptr<MapPoint> resolve(const std::shared_ptr<MapPoint>& point) {
  auto current = point;
  for (int hops = 0; current && current->bad && hops < 32; ++hops) {
    current = current->replaced_by.lock();
  }
  return current && !current->bad ? current : nullptr;
}

}  // namespace wti::slam
