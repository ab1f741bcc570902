#include "wind_turbine_inspection/slam/features.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "wind_turbine_inspection/slam/orb_extractor.h"

namespace wti::slam {

namespace {

constexpr int kThumbnailWidth = 64;

cv::Mat makeThumbnail(const cv::Mat& gray) {
  const int height = std::max(8, cvRound(kThumbnailWidth * static_cast<double>(gray.rows) / gray.cols));
  cv::Mat small;
  cv::resize(gray, small, cv::Size(kThumbnailWidth, height), 0, 0, cv::INTER_AREA);
  small.convertTo(small, CV_32F);
  cv::GaussianBlur(small, small, cv::Size(0, 0), 1.5);
  small -= cv::mean(small)[0];
  const double norm = cv::norm(small);
  if (norm < 1e-3 * small.total()) {  // a flat (black) image: nothing to compare
    return cv::Mat();
  }
  return small / norm;
}

}  // namespace

void FeatureGrid::build(const std::vector<cv::KeyPoint>& keypoints_un, const CameraRig& rig) {
  min_x_ = rig.min_x;
  min_y_ = rig.min_y;
  inv_cell_w_ = static_cast<float>(kCols) / std::max(rig.max_x - rig.min_x, 1.0f);
  inv_cell_h_ = static_cast<float>(kRows) / std::max(rig.max_y - rig.min_y, 1.0f);
  const size_t n_cells = static_cast<size_t>(kCols) * kRows;
  cell_start_.assign(n_cells + 1, 0);
  std::vector<int> cell_of(keypoints_un.size(), -1);
  for (size_t i = 0; i < keypoints_un.size(); ++i) {
    const int cx = static_cast<int>(std::floor((keypoints_un[i].pt.x - min_x_) * inv_cell_w_));
    const int cy = static_cast<int>(std::floor((keypoints_un[i].pt.y - min_y_) * inv_cell_h_));
    if (cx < 0 || cx >= kCols || cy < 0 || cy >= kRows) {
      continue;  // undistorted outside the bounds: never searched
    }
    cell_of[i] = cy * kCols + cx;
    ++cell_start_[cell_of[i] + 1];
  }
  for (size_t c = 0; c < n_cells; ++c) {
    cell_start_[c + 1] += cell_start_[c];
  }
  indices_.assign(cell_start_[n_cells], 0);
  std::vector<int> fill(cell_start_.begin(), cell_start_.end() - 1);
  for (size_t i = 0; i < keypoints_un.size(); ++i) {
    if (cell_of[i] >= 0) {
      indices_[fill[cell_of[i]]++] = static_cast<int>(i);
    }
  }
}

std::vector<size_t> FeatureGrid::inArea(const std::vector<cv::KeyPoint>& keypoints_un, float x, float y, float r,
                                        int min_level, int max_level) const {
  std::vector<size_t> found;
  if (cell_start_.empty() || !std::isfinite(x) || !std::isfinite(y)) {
    return found;
  }
  const int c0 = std::max(0, static_cast<int>(std::floor((x - min_x_ - r) * inv_cell_w_)));
  const int c1 = std::min(kCols - 1, static_cast<int>(std::floor((x - min_x_ + r) * inv_cell_w_)));
  const int r0 = std::max(0, static_cast<int>(std::floor((y - min_y_ - r) * inv_cell_h_)));
  const int r1 = std::min(kRows - 1, static_cast<int>(std::floor((y - min_y_ + r) * inv_cell_h_)));
  if (c0 > c1 || r0 > r1) {
    return found;
  }
  for (int row = r0; row <= r1; ++row) {
    for (int col = c0; col <= c1; ++col) {
      const int cell = row * kCols + col;
      for (int k = cell_start_[cell]; k < cell_start_[cell + 1]; ++k) {
        const auto& kp = keypoints_un[indices_[k]];
        if ((min_level >= 0 && kp.octave < min_level) || (max_level >= 0 && kp.octave > max_level)) {
          continue;
        }
        if (std::fabs(kp.pt.x - x) < r && std::fabs(kp.pt.y - y) < r) {
          found.push_back(static_cast<size_t>(indices_[k]));
        }
      }
    }
  }
  return found;
}

std::shared_ptr<const Features> extractFeatures(const cv::Mat& gray, const cv::Mat& depth, OrbExtractor& extractor,
                                                const std::shared_ptr<const CameraRig>& rig) {
  if (gray.empty() || gray.type() != CV_8UC1) {
    throw std::invalid_argument("the SLAM needs a CV_8UC1 grey image");
  }
  if (gray.cols != rig->camera.width() || gray.rows != rig->camera.height()) {
    throw std::invalid_argument("image of " + std::to_string(gray.cols) + "x" + std::to_string(gray.rows) +
                                " for a camera of " + std::to_string(rig->camera.width()) + "x" +
                                std::to_string(rig->camera.height()));
  }
  if (!depth.empty() && (depth.type() != CV_32FC1 || depth.size() != gray.size())) {
    throw std::invalid_argument("depth must be empty or CV_32FC1 of the image's size (" + std::to_string(gray.cols) +
                                "x" + std::to_string(gray.rows) + "), got " + std::to_string(depth.cols) + "x" +
                                std::to_string(depth.rows) + " of type " + std::to_string(depth.type()));
  }
  auto features = std::make_shared<Features>();
  features->rig = rig;
  features->pyramid = std::make_shared<const ScalePyramid>(extractor.pyramid());
  extractor.extract(gray, features->keypoints, features->descriptors);
  const size_t n = features->keypoints.size();

  std::vector<cv::Point2f> measured(n);
  for (size_t i = 0; i < n; ++i) {
    measured[i] = features->keypoints[i].pt;
  }
  const auto ideal = rig->camera.undistort(measured);
  features->keypoints_un = features->keypoints;
  for (size_t i = 0; i < n; ++i) {
    features->keypoints_un[i].pt = ideal[i];
  }

  features->depth.assign(n, -1.0f);
  features->u_right.assign(n, -1.0f);
  if (!depth.empty()) {
    for (size_t i = 0; i < n; ++i) {
      const int u = std::clamp(cvRound(features->keypoints[i].pt.x), 0, depth.cols - 1);
      const int v = std::clamp(cvRound(features->keypoints[i].pt.y), 0, depth.rows - 1);
      float d = rig->validDepth(depth.at<float>(v, u));
      if (d > 0.0f && rig->max_depth_variation > 0.0) {
        // a reading on a depth edge is not trusted: the 3x3 neighbourhood must agree
        for (int dv = -1; dv <= 1 && d > 0.0f; ++dv) {
          for (int du = -1; du <= 1; ++du) {
            const int uu = std::clamp(u + du, 0, depth.cols - 1);
            const int vv = std::clamp(v + dv, 0, depth.rows - 1);
            const float n = depth.at<float>(vv, uu);
            if (!(std::fabs(n - d) <= rig->max_depth_variation * d)) {
              d = -1.0f;
              break;
            }
          }
        }
      }
      if (d > 0.0f) {
        features->depth[i] = d;
        features->u_right[i] = features->keypoints_un[i].pt.x - static_cast<float>(rig->bf / d);
        ++features->depth_count;
      }
    }
  }
  features->grid.build(features->keypoints_un, *rig);
  features->thumbnail = makeThumbnail(gray);
  return features;
}

double thumbnailSimilarity(const cv::Mat& a, const cv::Mat& b) {
  if (a.empty() || b.empty() || a.size() != b.size()) {
    return -1.0;
  }
  return a.dot(b);
}

}  // namespace wti::slam
