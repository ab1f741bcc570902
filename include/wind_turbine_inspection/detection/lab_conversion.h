// OpenCV's 8-bit RGB -> CIE L*a*b* (cv::COLOR_RGB2Lab of a CV_8UC3 image) in its own fixed point:
// linear light by a table, the XYZ matrix in integers, Lab's cube root by a table, L, a* and b* rounded
// from them, eight pixels at a time. cv::cvtColor does it pixel by pixel in this build (17 ns a pixel).
// The tables are made as OpenCV makes them, with its own software floating point (cv::softfloat:
// single precision, its own cube root), so the bits are OpenCV's; test_lab_conversion.py holds the
// conversion to cv2 over every 8-bit colour. labChannel (segmentation_filters.h) makes its table of
// every colour with it (0.06 s; by cv::cvtColor 0.36 s).
#pragma once

#include <opencv2/core.hpp>

#include <array>
#include <cstdint>

namespace wind_turbine_inspection {
namespace detection {

struct LabFixedPoint {
  static constexpr int kLinearShift = 3;      // linear light in eighths of a level: 0 .. 2040
  static constexpr int kXyzShift = 12;        // the XYZ matrix's fixed point
  static constexpr int kCubeRootShift = kXyzShift + kLinearShift;
  static constexpr int kCubeRootSize = 3072;  // indices 0 .. 1.5 x white (white is 2040)

  std::array<uint16_t, 256> linear{};                   // an sRGB level's linear light << 3, rounded
  std::array<uint16_t, kCubeRootSize> cube_root{};      // Lab's f(i / 2040) << 15, rounded
  std::array<int, 9> xyz{};  // rows X / Xn, Y, Z / Zn (D65 white), columns linear R, G, B; << 12, rounded
};

// The tables, made once per process
const LabFixedPoint& labFixedPoint();

// L* of `count` pixels, and a* (chroma 1) or b* (chroma 2) into `chroma_out` (chroma 0: L* only, and
// chroma_out unused), from their linear light (LabFixedPoint::linear of each level): cv::COLOR_RGB2Lab's
// bytes. vectorised false: pixel by pixel, the reference the SSE2 blocks are tested against.
void labFromLinear(const uint16_t* red, const uint16_t* green, const uint16_t* blue, int count, int chroma,
                   uint8_t* lightness, uint8_t* chroma_out, bool vectorised = true);

// The whole conversion of an RGB uint8 image, L*, a*, b* (as cv::cvtColor(rgb, lab, cv::COLOR_RGB2Lab))
cv::Mat rgbToLab(const cv::Mat& rgb, bool vectorised = true);

}  // namespace detection
}  // namespace wind_turbine_inspection
