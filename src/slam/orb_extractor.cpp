#include "wind_turbine_inspection/slam/orb_extractor.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <memory>
#include <queue>
#include <stdexcept>

namespace wti::slam {

namespace {

constexpr int kPatchSize = 31;
constexpr int kHalfPatch = 15;
constexpr int kEdgeThreshold = 19;  // the descriptor's border; corners lie at least this far in
constexpr int kBorder = kEdgeThreshold - 3;  // FAST's ring needs 3 more pixels
constexpr int kCellSize = 30;  // px: the grid in which FAST falls back to its lower threshold

float icAngle(const cv::Mat& image, const cv::Point2f& pt, const std::vector<int>& umax) {
  int m01 = 0;
  int m10 = 0;
  const uchar* center = &image.at<uchar>(cvRound(pt.y), cvRound(pt.x));
  for (int u = -kHalfPatch; u <= kHalfPatch; ++u) {
    m10 += u * center[u];
  }
  const int step = static_cast<int>(image.step1());
  for (int v = 1; v <= kHalfPatch; ++v) {
    int v_sum = 0;
    const int d = umax[v];
    for (int u = -d; u <= d; ++u) {
      const int plus = center[u + v * step];
      const int minus = center[u - v * step];
      v_sum += plus - minus;
      m10 += u * (plus + minus);
    }
    m01 += v * v_sum;
  }
  return cv::fastAtan2(static_cast<float>(m01), static_cast<float>(m10));
}

struct QuadNode {
  float x0, x1, y0, y1;
  std::vector<int> members;
  size_t order;  // creation order: ties broken deterministically
};

struct LargerFirst {
  bool operator()(const QuadNode* a, const QuadNode* b) const {
    if (a->members.size() != b->members.size()) {
      return a->members.size() < b->members.size();
    }
    return a->order > b->order;
  }
};

}  // namespace

std::vector<cv::KeyPoint> distributeQuadtree(const std::vector<cv::KeyPoint>& keypoints, float x0, float x1,
                                             float y0, float y1, int n) {
  if (n <= 0 || keypoints.empty()) {
    return {};
  }
  if (static_cast<int>(keypoints.size()) <= n) {
    return keypoints;
  }
  std::vector<std::unique_ptr<QuadNode>> storage;
  std::priority_queue<QuadNode*, std::vector<QuadNode*>, LargerFirst> open;
  std::vector<QuadNode*> leaves;  // one member, or too small to split
  size_t order = 0;
  auto add = [&](float ax0, float ax1, float ay0, float ay1, std::vector<int>&& members) {
    if (members.empty()) {
      return;
    }
    storage.push_back(std::make_unique<QuadNode>(QuadNode{ax0, ax1, ay0, ay1, std::move(members), order++}));
    QuadNode* node = storage.back().get();
    if (node->members.size() == 1 || (ax1 - ax0) < 1.0f || (ay1 - ay0) < 1.0f) {
      leaves.push_back(node);
    } else {
      open.push(node);
    }
  };
  // square root cells side by side, as ORB-SLAM2 starts
  const int n_initial = std::max(1, static_cast<int>(std::lround((x1 - x0) / std::max(1.0f, y1 - y0))));
  const float width = (x1 - x0) / static_cast<float>(n_initial);
  {
    std::vector<std::vector<int>> initial(n_initial);
    for (size_t i = 0; i < keypoints.size(); ++i) {
      const int c = std::clamp(static_cast<int>((keypoints[i].pt.x - x0) / width), 0, n_initial - 1);
      initial[c].push_back(static_cast<int>(i));
    }
    for (int c = 0; c < n_initial; ++c) {
      add(x0 + c * width, x0 + (c + 1) * width, y0, y1, std::move(initial[c]));
    }
  }
  while (!open.empty() && static_cast<int>(open.size() + leaves.size()) < n) {
    QuadNode* node = open.top();
    open.pop();
    const float mx = 0.5f * (node->x0 + node->x1);
    const float my = 0.5f * (node->y0 + node->y1);
    std::vector<int> quads[4];
    for (const int i : node->members) {
      const auto& p = keypoints[i].pt;
      quads[(p.x < mx ? 0 : 1) + (p.y < my ? 0 : 2)].push_back(i);
    }
    node->members.clear();
    add(node->x0, mx, node->y0, my, std::move(quads[0]));
    add(mx, node->x1, node->y0, my, std::move(quads[1]));
    add(node->x0, mx, my, node->y1, std::move(quads[2]));
    add(mx, node->x1, my, node->y1, std::move(quads[3]));
  }
  std::vector<cv::KeyPoint> result;
  result.reserve(open.size() + leaves.size());
  auto keep_best = [&](const QuadNode* node) {
    int best = node->members.front();
    for (const int i : node->members) {
      if (keypoints[i].response > keypoints[best].response) {
        best = i;
      }
    }
    result.push_back(keypoints[best]);
  };
  for (const auto* leaf : leaves) {
    keep_best(leaf);
  }
  while (!open.empty()) {
    keep_best(open.top());
    open.pop();
  }
  if (static_cast<int>(result.size()) > n) {  // the last split may overshoot by up to three
    std::stable_sort(result.begin(), result.end(),
                     [](const cv::KeyPoint& a, const cv::KeyPoint& b) { return a.response > b.response; });
    result.resize(n);
  }
  return result;
}

std::vector<cv::KeyPoint> distributeGrid(const std::vector<cv::KeyPoint>& keypoints, float width, float height, int n,
                                         double per_cell) {
  if (n <= 0 || keypoints.empty()) {
    return {};
  }
  // square cells, about n / per_cell of them
  const double cell = std::max(4.0, std::sqrt(static_cast<double>(width) * height * per_cell / n));
  const int cols = std::max(1, static_cast<int>(std::ceil(width / cell)));
  const int rows = std::max(1, static_cast<int>(std::ceil(height / cell)));
  std::vector<std::vector<int>> cells(static_cast<size_t>(cols * rows));
  for (size_t i = 0; i < keypoints.size(); ++i) {
    const int c = std::clamp(static_cast<int>(keypoints[i].pt.x / cell), 0, cols - 1);
    const int r = std::clamp(static_cast<int>(keypoints[i].pt.y / cell), 0, rows - 1);
    cells[static_cast<size_t>(r * cols + c)].push_back(static_cast<int>(i));
  }
  auto stronger = [&](int a, int b) {
    return keypoints[a].response != keypoints[b].response ? keypoints[a].response > keypoints[b].response : a < b;
  };
  for (auto& members : cells) {
    std::sort(members.begin(), members.end(), stronger);
  }
  // round robin over the ranks: every cell's best, then every cell's second best, ...; within a
  // round the strongest first, so the budget ends on the weakest of that round
  std::vector<cv::KeyPoint> result;
  std::vector<int> round;
  for (size_t rank = 0; static_cast<int>(result.size()) < n; ++rank) {
    round.clear();
    for (const auto& members : cells) {
      if (rank < members.size()) {
        round.push_back(members[rank]);
      }
    }
    if (round.empty()) {
      break;
    }
    std::sort(round.begin(), round.end(), stronger);
    for (const int i : round) {
      if (static_cast<int>(result.size()) >= n) {
        break;
      }
      result.push_back(keypoints[i]);
    }
  }
  return result;
}

OrbExtractor::OrbExtractor(const OrbConfig& config)
    : config_(config), pyramid_(config.n_levels, static_cast<float>(config.scale_factor)) {
  // the per-level budget falls as the level's area: n0 (1 + 1/f + 1/f^2 ...) = N
  const double inv = 1.0 / config.scale_factor;
  double per_level = config.n_features * (1.0 - inv) / (1.0 - std::pow(inv, config.n_levels));
  int total = 0;
  features_per_level_.resize(config.n_levels);
  for (int level = 0; level < config.n_levels - 1; ++level) {
    features_per_level_[level] = static_cast<int>(std::lround(per_level));
    total += features_per_level_[level];
    per_level *= inv;
  }
  features_per_level_[config.n_levels - 1] = std::max(config.n_features - total, 0);

  umax_.resize(kHalfPatch + 1);
  const int vmax = cvFloor(kHalfPatch * std::sqrt(2.0) / 2 + 1);
  const int vmin = cvCeil(kHalfPatch * std::sqrt(2.0) / 2);
  const double hp2 = kHalfPatch * kHalfPatch;
  for (int v = 0; v <= vmax; ++v) {
    umax_[v] = cvRound(std::sqrt(hp2 - v * v));
  }
  for (int v = kHalfPatch, v0 = 0; v >= vmin; --v) {  // make the circle symmetric
    while (umax_[v0] == umax_[v0 + 1]) {
      ++v0;
    }
    umax_[v] = v0;
    ++v0;
  }
  descriptor_ = cv::ORB::create(config.n_features, static_cast<float>(config.scale_factor), config.n_levels,
                                kEdgeThreshold, 0, 2, cv::ORB::HARRIS_SCORE, kPatchSize, config.ini_th_fast);
}

void OrbExtractor::buildPyramid(const cv::Mat& gray) {
  levels_.resize(config_.n_levels);
  levels_[0] = gray;
  for (int level = 1; level < config_.n_levels; ++level) {
    const float s = pyramid_.inv_scale[level];
    const cv::Size size(cvRound(gray.cols * s), cvRound(gray.rows * s));
    cv::resize(levels_[level - 1], levels_[level], size, 0, 0, cv::INTER_LINEAR);
  }
}

void OrbExtractor::detectLevel(int level, std::vector<cv::KeyPoint>& out) const {
  const cv::Mat& image = levels_[level];
  const int width = image.cols - 2 * kBorder;
  const int height = image.rows - 2 * kBorder;
  if (width < 2 * kCellSize / 3 || height < 2 * kCellSize / 3 || features_per_level_[level] == 0) {
    return;
  }
  const cv::Mat roi = image(cv::Rect(kBorder, kBorder, width, height));
  std::vector<cv::KeyPoint> corners;
  cv::FAST(roi, corners, config_.ini_th_fast, true);

  // cells where the first threshold found nothing try the lower one
  const int n_cols = std::max(1, width / kCellSize);
  const int n_rows = std::max(1, height / kCellSize);
  const int cell_w = (width + n_cols - 1) / n_cols;
  const int cell_h = (height + n_rows - 1) / n_rows;
  std::vector<char> occupied(static_cast<size_t>(n_cols * n_rows), 0);
  for (const auto& kp : corners) {
    const int c = std::min(static_cast<int>(kp.pt.x) / cell_w, n_cols - 1);
    const int r = std::min(static_cast<int>(kp.pt.y) / cell_h, n_rows - 1);
    occupied[r * n_cols + c] = 1;
  }
  if (config_.min_th_fast < config_.ini_th_fast) {
    std::vector<cv::KeyPoint> cell_corners;
    for (int r = 0; r < n_rows; ++r) {
      for (int c = 0; c < n_cols; ++c) {
        if (occupied[r * n_cols + c]) {
          continue;
        }
        const int x0 = c * cell_w;
        const int y0 = r * cell_h;
        const int x1 = std::min(x0 + cell_w, width);
        const int y1 = std::min(y0 + cell_h, height);
        if (x1 <= x0 || y1 <= y0) {
          continue;
        }
        // 3 px more on each side so that FAST's ring can test the cell's own border pixels
        const int ex0 = std::max(x0 - 3, 0);
        const int ey0 = std::max(y0 - 3, 0);
        const int ex1 = std::min(x1 + 3, width);
        const int ey1 = std::min(y1 + 3, height);
        if (ex1 - ex0 < 7 || ey1 - ey0 < 7) {
          continue;
        }
        cell_corners.clear();
        cv::FAST(roi(cv::Rect(ex0, ey0, ex1 - ex0, ey1 - ey0)), cell_corners, config_.min_th_fast, true);
        for (auto kp : cell_corners) {
          kp.pt.x += static_cast<float>(ex0);
          kp.pt.y += static_cast<float>(ey0);
          if (kp.pt.x >= x0 && kp.pt.x < x1 && kp.pt.y >= y0 && kp.pt.y < y1) {
            corners.push_back(kp);
          }
        }
      }
    }
  }
  auto kept = config_.use_quadtree
                  ? distributeQuadtree(corners, 0.0f, static_cast<float>(width), 0.0f, static_cast<float>(height),
                                       features_per_level_[level])
                  : distributeGrid(corners, static_cast<float>(width), static_cast<float>(height),
                                   features_per_level_[level], config_.grid_features_per_cell);
  const float scale = pyramid_.scale[level];
  for (auto& kp : kept) {
    kp.pt.x += kBorder;
    kp.pt.y += kBorder;
    kp.angle = icAngle(image, kp.pt, umax_);
    kp.octave = level;
    kp.size = kPatchSize * scale;
    kp.pt *= scale;  // as OpenCV's descriptor expects; made exact level-0 pixels after it
    out.push_back(kp);
  }
}

void OrbExtractor::extract(const cv::Mat& gray, std::vector<cv::KeyPoint>& keypoints, cv::Mat& descriptors) {
  if (gray.empty() || gray.type() != CV_8UC1) {
    throw std::invalid_argument("OrbExtractor::extract needs a non-empty CV_8UC1 image");
  }
  keypoints.clear();
  buildPyramid(gray);
  for (int level = 0; level < config_.n_levels; ++level) {
    detectLevel(level, keypoints);
  }
  if (keypoints.empty()) {
    descriptors = cv::Mat(0, 32, CV_8U);
    return;
  }
  // OpenCV's ORB keeps the given orientations and octaves (it drops keypoints near the border,
  // which ours never are, and groups them by level)
  descriptor_->compute(gray, keypoints, descriptors);
  if (descriptors.empty()) {
    keypoints.clear();
    descriptors = cv::Mat(0, 32, CV_8U);
  }
  // OpenCV looks a keypoint up at pt / scale in its level image, so it got level pixel x scale.
  // In the full image that pixel's centre is at (x + 0.5) W / W_level - 0.5 (what resize maps;
  // the level's size is rounded, so its true scale differs from the nominal one by up to 0.5 %,
  // which would be a pixel at the border of the coarse levels).
  for (auto& kp : keypoints) {
    const int level = kp.octave;
    const float nominal = pyramid_.scale[level];
    const float sx = static_cast<float>(gray.cols) / static_cast<float>(levels_[level].cols);
    const float sy = static_cast<float>(gray.rows) / static_cast<float>(levels_[level].rows);
    kp.pt.x = (kp.pt.x / nominal + 0.5f) * sx - 0.5f;
    kp.pt.y = (kp.pt.y / nominal + 0.5f) * sy - 0.5f;
  }
}

}  // namespace wti::slam
