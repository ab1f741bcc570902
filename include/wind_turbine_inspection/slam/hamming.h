// Hamming distance between two 256-bit ORB descriptors (rows of CV_8U x 32 matrices).
#pragma once

#include <opencv2/core.hpp>

#include <cstdint>
#include <cstring>

namespace wti::slam {

inline int hammingDistance(const uint8_t* a, const uint8_t* b) {
  int distance = 0;
  for (int k = 0; k < 4; ++k) {
    uint64_t x, y;
    std::memcpy(&x, a + 8 * k, 8);
    std::memcpy(&y, b + 8 * k, 8);
    distance += __builtin_popcountll(x ^ y);
  }
  return distance;
}

inline int hammingDistance(const cv::Mat& a, const cv::Mat& b) { return hammingDistance(a.ptr<uint8_t>(), b.ptr<uint8_t>()); }

}  // namespace wti::slam
