// The scale pyramid of the ORB features: per level its scale, and the variance of a keypoint's
// position at that level (sigma = scale, so a level-3 keypoint weighs 1/scale^2 in the optimisers).
#pragma once

#include <cmath>
#include <vector>

namespace wti::slam {

struct ScalePyramid {
  int n_levels = 1;
  float scale_factor = 1.2f;
  float log_scale_factor = std::log(1.2f);
  std::vector<float> scale;        // scale_factor^level
  std::vector<float> inv_scale;
  std::vector<float> sigma2;       // scale^2
  std::vector<float> inv_sigma2;

  ScalePyramid() = default;
  ScalePyramid(int levels, float factor) : n_levels(levels), scale_factor(factor), log_scale_factor(std::log(factor)) {
    scale.resize(levels);
    inv_scale.resize(levels);
    sigma2.resize(levels);
    inv_sigma2.resize(levels);
    float s = 1.0f;
    for (int i = 0; i < levels; ++i) {
      scale[i] = s;
      inv_scale[i] = 1.0f / s;
      sigma2[i] = s * s;
      inv_sigma2[i] = 1.0f / (s * s);
      s *= factor;
    }
  }

  // The level at which a point seen at `distance` would be detected, given the distance range in
  // which its descriptor is valid (max_distance is the farthest, seen at level 0).
  int predictLevel(float distance, float max_distance) const {
    const float ratio = max_distance / distance;
    int level = static_cast<int>(std::ceil(std::log(ratio) / log_scale_factor));
    if (level < 0) {
      level = 0;
    } else if (level >= n_levels) {
      level = n_levels - 1;
    }
    return level;
  }
};

}  // namespace wti::slam
