#include "wind_turbine_inspection/slam/matcher.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "wind_turbine_inspection/slam/hamming.h"
#include "wind_turbine_inspection/slam/map.h"

namespace wti::slam {

namespace {

// Angle differences of the matches; the ones outside the three most voted bins are rejected.
class RotationHistogram {
 public:
  void add(float angle1, float angle2, size_t index) {
    float rot = angle1 - angle2;
    if (rot < 0.0f) {
      rot += 360.0f;
    }
    int bin = static_cast<int>(std::lround(rot * (1.0f / 360.0f) * Matcher::kHistogramBins));
    if (bin == Matcher::kHistogramBins) {
      bin = 0;
    }
    bin = std::clamp(bin, 0, Matcher::kHistogramBins - 1);
    bins_[bin].push_back(index);
  }
  // Indices in bins other than the (up to) three largest; the second and third only count when
  // they hold at least a tenth of the largest.
  std::vector<size_t> rejected() const {
    int m1 = -1, m2 = -1, m3 = -1;
    size_t s1 = 0, s2 = 0, s3 = 0;
    for (int i = 0; i < Matcher::kHistogramBins; ++i) {
      const size_t s = bins_[i].size();
      if (s > s1) {
        s3 = s2, m3 = m2, s2 = s1, m2 = m1, s1 = s, m1 = i;
      } else if (s > s2) {
        s3 = s2, m3 = m2, s2 = s, m2 = i;
      } else if (s > s3) {
        s3 = s, m3 = i;
      }
    }
    if (static_cast<double>(s2) < 0.1 * static_cast<double>(s1)) {
      m2 = m3 = -1;
    } else if (static_cast<double>(s3) < 0.1 * static_cast<double>(s1)) {
      m3 = -1;
    }
    std::vector<size_t> out;
    for (int i = 0; i < Matcher::kHistogramBins; ++i) {
      if (i != m1 && i != m2 && i != m3) {
        out.insert(out.end(), bins_[i].begin(), bins_[i].end());
      }
    }
    return out;
  }

 private:
  std::vector<size_t> bins_[Matcher::kHistogramBins];
};

float radiusByViewingCos(float view_cos) { return view_cos > 0.998f ? 2.5f : 4.0f; }

const uint8_t* descriptorOf(const Features& f, size_t i) { return f.descriptors.ptr<uint8_t>(static_cast<int>(i)); }

struct BestMatch {
  int distance = 256;
  size_t index = 0;
};

// The candidate whose descriptor is nearest to `d`, among those `skip` does not exclude.
template <typename Skip>
BestMatch nearestCandidate(const uint8_t* d, const Features& f, const std::vector<size_t>& candidates, Skip skip) {
  BestMatch best;
  for (const size_t idx : candidates) {
    if (skip(idx)) {
      continue;
    }
    const int dist = hammingDistance(d, descriptorOf(f, idx));
    if (dist < best.distance) {
      best.distance = dist;
      best.index = idx;
    }
  }
  return best;
}

// Undoes the matches whose rotation the histogram rejects.
void undoRotationOutliers(const RotationHistogram& histogram, Frame& frame, int& matches) {
  for (const size_t idx : histogram.rejected()) {
    frame.map_points[idx] = nullptr;
    --matches;
  }
}

}  // namespace

int Matcher::searchByProjection(Frame& frame, const std::vector<std::shared_ptr<MapPoint>>& points, float th) const {
  const Features& f = *frame.features;
  const ScalePyramid& pyramid = *f.pyramid;
  int matches = 0;
  for (const auto& mp : points) {
    if (!mp || mp->bad || !mp->track_in_view || mp->descriptor.empty()) {
      continue;
    }
    const int level = mp->track_level;
    const float r = th * radiusByViewingCos(mp->track_view_cos) * pyramid.scale[level];
    const auto candidates = f.inArea(mp->track_proj_x, mp->track_proj_y, r, level - 1, level);
    if (candidates.empty()) {
      continue;
    }
    const uint8_t* d = mp->descriptor.ptr<uint8_t>();
    int best = 256, best2 = 256, best_level = -1, best_level2 = -1;
    size_t best_idx = 0;
    for (const size_t idx : candidates) {
      if (frame.map_points[idx] && frame.map_points[idx]->n_obs > 0) {
        continue;
      }
      if (f.hasDepth(idx) && std::fabs(mp->track_proj_xr - f.u_right[idx]) > r) {
        continue;
      }
      const int dist = hammingDistance(d, descriptorOf(f, idx));
      if (dist < best) {
        best2 = best;
        best_level2 = best_level;
        best = dist;
        best_level = f.keypoints_un[idx].octave;
        best_idx = idx;
      } else if (dist < best2) {
        best_level2 = f.keypoints_un[idx].octave;
        best2 = dist;
      }
    }
    if (best <= kThHigh) {
      if (best_level == best_level2 && static_cast<float>(best) > nn_ratio_ * static_cast<float>(best2)) {
        continue;
      }
      frame.map_points[best_idx] = mp;
      frame.outliers[best_idx] = false;
      ++matches;
    }
  }
  return matches;
}

int Matcher::searchByProjection(Frame& current, const Frame& last, float th, bool use_depth) const {
  const Features& fc = *current.features;
  const Features& fl = *last.features;
  const CameraRig& rig = *fc.rig;
  const ScalePyramid& pyramid = *fc.pyramid;
  const Eigen::Isometry3d& Tcw = current.pose();
  // the current camera centre in the last camera
  const Eigen::Vector3d tlc = last.pose() * current.cameraCenter();
  const bool forward = use_depth && tlc.z() > rig.baseline;
  const bool backward = use_depth && -tlc.z() > rig.baseline;
  RotationHistogram histogram;
  int matches = 0;
  for (size_t i = 0; i < last.size(); ++i) {
    const auto& mp = last.map_points[i];
    if (!mp || mp->bad || last.outliers[i] || mp->descriptor.empty()) {
      continue;
    }
    const Eigen::Vector3d pc = Tcw * mp->position;
    if (!(pc.z() > 0.0)) {
      continue;
    }
    const double inv_z = 1.0 / pc.z();
    const double u = rig.fx * pc.x() * inv_z + rig.cx;
    const double v = rig.fy * pc.y() * inv_z + rig.cy;
    if (!rig.inBounds(u, v)) {
      continue;
    }
    const int last_level = fl.keypoints[i].octave;
    const float radius = th * pyramid.scale[last_level];
    std::vector<size_t> candidates;
    if (forward) {
      candidates = fc.inArea(static_cast<float>(u), static_cast<float>(v), radius, last_level, -1);
    } else if (backward) {
      candidates = fc.inArea(static_cast<float>(u), static_cast<float>(v), radius, 0, last_level);
    } else {
      candidates = fc.inArea(static_cast<float>(u), static_cast<float>(v), radius, std::max(0, last_level - 1),
                             last_level + 1);
    }
    if (candidates.empty()) {
      continue;
    }
    const float ur = static_cast<float>(u - rig.bf * inv_z);
    const BestMatch best = nearestCandidate(mp->descriptor.ptr<uint8_t>(), fc, candidates, [&](size_t idx) {
      return (current.map_points[idx] && current.map_points[idx]->n_obs > 0) ||
             (fc.hasDepth(idx) && std::fabs(ur - fc.u_right[idx]) > radius);
    });
    if (best.distance <= kThHigh) {
      current.map_points[best.index] = mp;
      current.outliers[best.index] = false;
      ++matches;
      if (check_orientation_) {
        histogram.add(fl.keypoints_un[i].angle, fc.keypoints_un[best.index].angle, best.index);
      }
    }
  }
  if (check_orientation_) {
    undoRotationOutliers(histogram, current, matches);
  }
  return matches;
}

int Matcher::searchByProjection(Frame& frame, const KeyFrame& kf, const std::set<uint64_t>& already_found, float th,
                                int max_distance) const {
  const Features& f = *frame.features;
  const Features& fk = *kf.features;
  const CameraRig& rig = *f.rig;
  const ScalePyramid& pyramid = *f.pyramid;
  const Eigen::Isometry3d& Tcw = frame.pose();
  const Eigen::Vector3d center = frame.cameraCenter();
  RotationHistogram histogram;
  int matches = 0;
  for (size_t i = 0; i < kf.map_points.size(); ++i) {
    const auto& mp = kf.map_points[i];
    if (!mp || mp->bad || already_found.count(mp->id) != 0 || mp->descriptor.empty()) {
      continue;
    }
    const Eigen::Vector3d pc = Tcw * mp->position;
    if (!(pc.z() > 0.0)) {
      continue;
    }
    const double u = rig.fx * pc.x() / pc.z() + rig.cx;
    const double v = rig.fy * pc.y() / pc.z() + rig.cy;
    if (!rig.inBounds(u, v)) {
      continue;
    }
    const float distance = static_cast<float>((mp->position - center).norm());
    if (distance < 0.8f * mp->min_distance || distance > 1.2f * mp->max_distance) {
      continue;
    }
    const int level = mp->predictLevel(distance, pyramid);
    const float radius = th * pyramid.scale[level];
    const auto candidates =
        f.inArea(static_cast<float>(u), static_cast<float>(v), radius, std::max(0, level - 1), level + 1);
    const BestMatch best = nearestCandidate(mp->descriptor.ptr<uint8_t>(), f, candidates,
                                            [&](size_t idx) { return static_cast<bool>(frame.map_points[idx]); });
    if (best.distance <= max_distance) {
      frame.map_points[best.index] = mp;
      frame.outliers[best.index] = false;
      ++matches;
      if (check_orientation_) {
        histogram.add(fk.keypoints_un[i].angle, f.keypoints_un[best.index].angle, best.index);
      }
    }
  }
  if (check_orientation_) {
    undoRotationOutliers(histogram, frame, matches);
  }
  return matches;
}

int Matcher::searchByDescriptor(const KeyFrame& kf, const Frame& frame,
                                std::vector<std::shared_ptr<MapPoint>>& matches) const {
  const Features& fk = *kf.features;
  const Features& f = *frame.features;
  matches.assign(frame.size(), nullptr);
  std::vector<int> match_distance(frame.size(), 256);
  std::vector<size_t> match_kf_index(frame.size(), 0);
  for (size_t i = 0; i < kf.map_points.size(); ++i) {
    const auto& mp = kf.map_points[i];
    if (!mp || mp->bad) {
      continue;
    }
    const uint8_t* d = descriptorOf(fk, i);
    int best = 256, best2 = 256;
    size_t best_idx = 0;
    for (size_t j = 0; j < f.size(); ++j) {
      const int dist = hammingDistance(d, descriptorOf(f, j));
      if (dist < best) {
        best2 = best;
        best = dist;
        best_idx = j;
      } else if (dist < best2) {
        best2 = dist;
      }
    }
    if (best > kThLow || static_cast<float>(best) >= nn_ratio_ * static_cast<float>(best2)) {
      continue;
    }
    if (best < match_distance[best_idx]) {  // the closest of the points that chose this keypoint
      matches[best_idx] = mp;
      match_distance[best_idx] = best;
      match_kf_index[best_idx] = i;
    }
  }
  int n = 0;
  RotationHistogram histogram;
  for (size_t j = 0; j < matches.size(); ++j) {
    if (matches[j]) {
      ++n;
      if (check_orientation_) {
        histogram.add(fk.keypoints_un[match_kf_index[j]].angle, f.keypoints_un[j].angle, j);
      }
    }
  }
  if (check_orientation_) {
    for (const size_t j : histogram.rejected()) {
      matches[j] = nullptr;
      --n;
    }
  }
  return n;
}

int Matcher::searchForTriangulation(const KeyFrame& kf1, const KeyFrame& kf2, const Eigen::Matrix3d& F12,
                                    std::vector<std::pair<size_t, size_t>>& pairs) const {
  const Features& f1 = *kf1.features;
  const Features& f2 = *kf2.features;
  const CameraRig& rig = *f2.rig;
  const ScalePyramid& pyramid = *f2.pyramid;
  // the epipole: kf1's centre in kf2's image
  const Eigen::Vector3d c1_in_2 = kf2.pose() * kf1.cameraCenter();
  const bool epipole_valid = c1_in_2.z() > 1e-9;
  const double ex = epipole_valid ? rig.fx * c1_in_2.x() / c1_in_2.z() + rig.cx : 0.0;
  const double ey = epipole_valid ? rig.fy * c1_in_2.y() / c1_in_2.z() + rig.cy : 0.0;

  std::vector<size_t> free2;
  free2.reserve(f2.size());
  for (size_t j = 0; j < f2.size(); ++j) {
    if (!kf2.map_points[j]) {
      free2.push_back(j);
    }
  }
  std::vector<int> matched2(f2.size(), -1);
  std::vector<int> match12(f1.size(), -1);
  std::vector<int> distance2(f2.size(), 256);
  for (size_t i = 0; i < f1.size(); ++i) {
    if (kf1.map_points[i]) {
      continue;
    }
    const auto& kp1 = f1.keypoints_un[i];
    // epipolar line in image 2: l = x1^T F12
    const double a = kp1.pt.x * F12(0, 0) + kp1.pt.y * F12(1, 0) + F12(2, 0);
    const double b = kp1.pt.x * F12(0, 1) + kp1.pt.y * F12(1, 1) + F12(2, 1);
    const double c = kp1.pt.x * F12(0, 2) + kp1.pt.y * F12(1, 2) + F12(2, 2);
    const double den = a * a + b * b;
    if (den < 1e-20) {
      continue;
    }
    const bool depth1 = f1.hasDepth(i);
    const uint8_t* d1 = descriptorOf(f1, i);
    int best = kThLow + 1;
    int best_j = -1;
    for (const size_t j : free2) {
      const auto& kp2 = f2.keypoints_un[j];
      const double num = a * kp2.pt.x + b * kp2.pt.y + c;
      if (num * num >= 3.84 * pyramid.sigma2[kp2.octave] * den) {
        continue;
      }
      const int dist = hammingDistance(d1, descriptorOf(f2, j));
      if (dist >= best) {
        continue;
      }
      if (!depth1 && !f2.hasDepth(j) && epipole_valid) {
        const double dx = ex - kp2.pt.x;
        const double dy = ey - kp2.pt.y;
        if (dx * dx + dy * dy < 100.0 * pyramid.scale[kp2.octave]) {
          continue;
        }
      }
      best = dist;
      best_j = static_cast<int>(j);
    }
    if (best_j >= 0 && best < distance2[best_j]) {  // keep the closest of competing keypoints of kf1
      if (matched2[best_j] >= 0) {
        match12[matched2[best_j]] = -1;
      }
      matched2[best_j] = static_cast<int>(i);
      match12[i] = best_j;
      distance2[best_j] = best;
    }
  }
  RotationHistogram histogram;
  if (check_orientation_) {
    for (size_t i = 0; i < f1.size(); ++i) {
      if (match12[i] >= 0) {
        histogram.add(f1.keypoints_un[i].angle, f2.keypoints_un[match12[i]].angle, i);
      }
    }
    for (const size_t i : histogram.rejected()) {
      match12[i] = -1;
    }
  }
  pairs.clear();
  for (size_t i = 0; i < f1.size(); ++i) {
    if (match12[i] >= 0) {
      pairs.emplace_back(i, static_cast<size_t>(match12[i]));
    }
  }
  return static_cast<int>(pairs.size());
}

int Matcher::fuse(const std::shared_ptr<KeyFrame>& kf, const std::vector<std::shared_ptr<MapPoint>>& points, Map& map,
                  float th) const {
  const Features& f = *kf->features;
  const CameraRig& rig = *f.rig;
  const ScalePyramid& pyramid = *f.pyramid;
  const Eigen::Isometry3d Tcw = kf->pose();
  const Eigen::Vector3d center = kf->cameraCenter();
  int fused = 0;
  for (const auto& candidate : points) {
    auto mp = resolve(candidate);
    if (!mp || mp->isIn(kf->id) || mp->descriptor.empty()) {
      continue;
    }
    const Eigen::Vector3d pc = Tcw * mp->position;
    if (!(pc.z() > 0.0)) {
      continue;
    }
    const double inv_z = 1.0 / pc.z();
    const double u = rig.fx * pc.x() * inv_z + rig.cx;
    const double v = rig.fy * pc.y() * inv_z + rig.cy;
    if (!rig.inBounds(u, v)) {
      continue;
    }
    const double ur = u - rig.bf * inv_z;
    const Eigen::Vector3d ray = mp->position - center;
    const float distance = static_cast<float>(ray.norm());
    if (distance < 0.8f * mp->min_distance || distance > 1.2f * mp->max_distance) {
      continue;
    }
    if (ray.dot(mp->normal) < 0.5 * distance) {
      continue;
    }
    const int level = mp->predictLevel(distance, pyramid);
    const float radius = th * pyramid.scale[level];
    const auto candidates = f.inArea(static_cast<float>(u), static_cast<float>(v), radius);
    const uint8_t* d = mp->descriptor.ptr<uint8_t>();
    int best = 256;
    size_t best_idx = 0;
    for (const size_t idx : candidates) {
      const auto& kp = f.keypoints_un[idx];
      if (kp.octave < level - 1 || kp.octave > level) {
        continue;
      }
      const double du = u - kp.pt.x;
      const double dv = v - kp.pt.y;
      double e2 = du * du + dv * dv;
      double limit = 5.991;
      if (f.hasDepth(idx)) {
        const double dr = ur - f.u_right[idx];
        e2 += dr * dr;
        limit = 7.8;
      }
      if (e2 * pyramid.inv_sigma2[kp.octave] > limit) {
        continue;
      }
      const int dist = hammingDistance(d, descriptorOf(f, idx));
      if (dist < best) {
        best = dist;
        best_idx = idx;
      }
    }
    if (best > kThLow) {
      continue;
    }
    const auto existing = kf->map_points[best_idx];
    if (existing && !existing->bad) {
      if (existing->n_obs > mp->n_obs) {
        map.replace(mp, existing);
      } else {
        map.replace(existing, mp);
      }
    } else {
      map.addObservation(mp, kf, best_idx);
    }
    ++fused;
  }
  return fused;
}

Eigen::Matrix3d fundamental12(const KeyFrame& kf1, const KeyFrame& kf2) {
  const Eigen::Isometry3d T12 = kf1.pose() * kf2.inversePose();  // camera 2 -> camera 1
  const Eigen::Matrix3d R12 = T12.linear();
  const Eigen::Vector3d t12 = T12.translation();
  Eigen::Matrix3d tx;
  tx << 0.0, -t12.z(), t12.y(), t12.z(), 0.0, -t12.x(), -t12.y(), t12.x(), 0.0;
  const CameraRig& r1 = *kf1.features->rig;
  const CameraRig& r2 = *kf2.features->rig;
  Eigen::Matrix3d K1, K2;
  K1 << r1.fx, 0.0, r1.cx, 0.0, r1.fy, r1.cy, 0.0, 0.0, 1.0;
  K2 << r2.fx, 0.0, r2.cx, 0.0, r2.fy, r2.cy, 0.0, 0.0, 1.0;
  return K1.transpose().inverse() * tx * R12 * K2.inverse();
}

}  // namespace wti::slam
