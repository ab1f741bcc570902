#include "wind_turbine_inspection/slam/relocaliser.h"

#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>

#include <algorithm>
#include <set>
#include <utility>

#include "wind_turbine_inspection/slam/matcher.h"
#include "wind_turbine_inspection/slam/pose_optimizer.h"

namespace wti::slam {

namespace {

int discardOutliers(Frame& frame) {
  int good = 0;
  for (size_t i = 0; i < frame.size(); ++i) {
    if (frame.outliers[i]) {
      frame.map_points[i] = nullptr;
      frame.outliers[i] = false;
    } else if (frame.map_points[i]) {
      ++good;
    }
  }
  return good;
}

std::set<uint64_t> foundIds(const Frame& frame) {
  std::set<uint64_t> found;
  for (const auto& mp : frame.map_points) {
    if (mp) {
      found.insert(mp->id);
    }
  }
  return found;
}

}  // namespace

std::vector<std::shared_ptr<KeyFrame>> Relocaliser::candidates(const Frame& frame, const Map& map, size_t n) {
  std::vector<std::pair<double, std::shared_ptr<KeyFrame>>> scored;
  for (const auto& kf : map.keyFrames()) {
    if (kf->bad) {
      continue;
    }
    scored.emplace_back(thumbnailSimilarity(frame.features->thumbnail, kf->features->thumbnail), kf);
  }
  std::stable_sort(scored.begin(), scored.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  std::vector<std::shared_ptr<KeyFrame>> out;
  for (size_t i = 0; i < scored.size() && i < n; ++i) {
    out.push_back(scored[i].second);
  }
  return out;
}

std::shared_ptr<KeyFrame> Relocaliser::relocalise(Frame& frame, const Map& map) const {
  if (frame.size() < static_cast<size_t>(config_.min_matches) || frame.features->thumbnail.empty()) {
    return nullptr;  // a black or blank frame: nothing to match
  }
  const CameraRig& rig = *frame.features->rig;
  const cv::Mat K = (cv::Mat_<double>(3, 3) << rig.fx, 0.0, rig.cx, 0.0, rig.fy, rig.cy, 0.0, 0.0, 1.0);
  const Matcher descriptor_matcher(0.75f, true);
  const Matcher projection_matcher(0.9f, true);
  for (const auto& kf : candidates(frame, map, static_cast<size_t>(config_.candidates))) {
    std::vector<std::shared_ptr<MapPoint>> matches;
    if (descriptor_matcher.searchByDescriptor(*kf, frame, matches) < config_.min_matches) {
      continue;
    }
    std::vector<cv::Point3f> object;
    std::vector<cv::Point2f> image;
    std::vector<size_t> index;
    for (size_t i = 0; i < matches.size(); ++i) {
      if (matches[i]) {
        const auto& p = matches[i]->position;
        object.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z()));
        image.push_back(frame.features->keypoints_un[i].pt);
        index.push_back(i);
      }
    }
    cv::Mat rvec, tvec;
    std::vector<int> inliers;
    bool solved = false;
    try {
      solved = cv::solvePnPRansac(object, image, K, cv::noArray(), rvec, tvec, false, config_.ransac_iterations,
                                  static_cast<float>(config_.ransac_reprojection_px), 0.99, inliers,
                                  cv::SOLVEPNP_EPNP);
    } catch (const cv::Exception&) {
      solved = false;
    }
    if (!solved || static_cast<int>(inliers.size()) < config_.min_ransac_inliers) {
      continue;
    }
    cv::Mat R;
    cv::Rodrigues(rvec, R);
    Eigen::Matrix3d Re;
    Eigen::Vector3d te;
    cv::cv2eigen(R, Re);
    cv::cv2eigen(tvec, te);
    Eigen::Isometry3d Tcw = Eigen::Isometry3d::Identity();
    Tcw.linear() = Re;
    Tcw.translation() = te;
    frame.clearMatches();
    frame.setPose(Tcw);
    for (const int j : inliers) {
      frame.map_points[index[static_cast<size_t>(j)]] = matches[index[static_cast<size_t>(j)]];
    }
    int good = optimizeFramePose(frame, optimizer_);
    if (good < config_.min_ransac_inliers) {
      continue;
    }
    good = discardOutliers(frame);
    if (good < min_inliers_) {
      // more matches by projection, coarse then fine
      const int more = projection_matcher.searchByProjection(frame, *kf, foundIds(frame), 10.0f, 100);
      if (good + more >= min_inliers_) {
        good = optimizeFramePose(frame, optimizer_);
        if (good > 30 && good < min_inliers_) {
          const auto found = foundIds(frame);
          const int extra = projection_matcher.searchByProjection(frame, *kf, found, 3.0f, 64);
          if (good + extra >= min_inliers_) {
            good = optimizeFramePose(frame, optimizer_);
          }
        }
        good = discardOutliers(frame);
      }
    }
    if (good >= min_inliers_) {
      return kf;
    }
  }
  frame.clearMatches();
  return nullptr;
}

}  // namespace wti::slam
