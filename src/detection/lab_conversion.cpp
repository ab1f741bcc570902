#include "wind_turbine_inspection/detection/lab_conversion.h"

#include <opencv2/core/softfloat.hpp>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif
#include <algorithm>
#include <stdexcept>
#include <vector>

namespace wind_turbine_inspection {
namespace detection {
namespace {

using Fixed = LabFixedPoint;

// L* = 116 f(Y) - 16 on 0 .. 255 (x 255 / 100), in the cube root's fixed point, as OpenCV rounds them
constexpr int kLightnessScale = (116 * 255 + 50) / 100;
constexpr int kLightnessShift = -((16 * 255 * (1 << Fixed::kCubeRootShift) + 50) / 100);
constexpr int kChromaOffset = 128 << Fixed::kCubeRootShift;  // a* and b* are stored + 128
constexpr int kAScale = 500, kBScale = 200;

// OpenCV's CV_DESCALE: v / 2^shift rounded half up (an arithmetic shift for negative v)
inline int descale(int v, int shift) { return (v + (1 << (shift - 1))) >> shift; }
inline uint8_t saturated(int v) { return static_cast<uint8_t>(std::clamp(v, 0, 255)); }

Fixed makeTables() {
  using cv::softdouble;
  using cv::softfloat;
  Fixed t;
  // sRGB's decoding: x / 12.92 up to 0.04045, then ((x + 0.055) / 1.055)^2.4; its constants as ratios
  // of integers, as OpenCV writes them
  const softfloat level_scale(255);
  const softdouble knee = softdouble(809) / softdouble(20000), slope = softdouble(323) / softdouble(25);
  const softdouble power = softdouble(12) / softdouble(5), offset = softdouble(11) / softdouble(200);
  const softfloat linear_scale(255 * (1 << Fixed::kLinearShift));
  for (int level = 0; level < 256; ++level) {
    const softdouble x = softfloat(level) / level_scale;
    const softfloat linear =
        x <= knee ? x / slope : cv::pow((x + offset) / (softdouble::one() + offset), power);
    t.linear[level] = static_cast<uint16_t>(cvRound(linear_scale * linear));
  }
  // f(t) = t^(1/3) above (6/29)^3, 841/108 t + 16/116 below; t = i / 2040 in single precision
  const softfloat threshold = softfloat(216) / softfloat(24389), linear_slope = softfloat(841) / softfloat(108);
  const softfloat linear_offset = softfloat(16) / softfloat(116);
  const softfloat step = softfloat::one() / (level_scale * softfloat(1 << Fixed::kLinearShift));
  const softfloat root_scale(1 << Fixed::kCubeRootShift);
  for (int i = 0; i < Fixed::kCubeRootSize; ++i) {
    const softfloat x = step * softfloat(i);
    const softfloat f = x < threshold ? cv::mulAdd(x, linear_slope, linear_offset) : cv::cbrt(x);
    t.cube_root[i] = static_cast<uint16_t>(cvRound(root_scale * f));
  }
  // sRGB's linear RGB -> XYZ, each row over the D65 white's component
  const double to_xyz[9] = {0.412453, 0.357580, 0.180423, 0.212671, 0.715160,
                            0.072169, 0.019334, 0.119193, 0.950227};
  const double white[3] = {0.950456, 1.0, 1.088754};
  const softdouble xyz_scale(1 << Fixed::kXyzShift);
  for (int i = 0; i < 9; ++i) t.xyz[i] = cvRound(xyz_scale * softdouble(to_xyz[i]) / softdouble(white[i / 3]));
  return t;
}

// One pixel (the SSE2 blocks' reference and the row's tail)
inline void labPixel(const Fixed& t, int r, int g, int b, int chroma, uint8_t& lightness, uint8_t& chroma_out) {
  auto f = [&](int row) {
    const int* c = t.xyz.data() + 3 * row;
    return static_cast<int>(t.cube_root[descale(r * c[0] + g * c[1] + b * c[2], Fixed::kXyzShift)]);
  };
  const int fy = f(1);
  lightness = saturated(descale(kLightnessScale * fy + kLightnessShift, Fixed::kCubeRootShift));
  if (chroma == 1) chroma_out = saturated(descale(kAScale * (f(0) - fy) + kChromaOffset, Fixed::kCubeRootShift));
  if (chroma == 2) chroma_out = saturated(descale(kBScale * (fy - f(2)) + kChromaOffset, Fixed::kCubeRootShift));
}

#if defined(__SSE2__)
// Eight pixels' linear R, G, B as 16-bit pairs (R, G) and (B, 1), so that one _mm_madd_epi16 each gives
// R cr + G cg and B cb + the rounding half
struct LinearPairs {
  __m128i rg[2], b1[2];
  LinearPairs(__m128i r, __m128i g, __m128i b) {
    const __m128i one = _mm_set1_epi16(1);
    rg[0] = _mm_unpacklo_epi16(r, g);
    rg[1] = _mm_unpackhi_epi16(r, g);
    b1[0] = _mm_unpacklo_epi16(b, one);
    b1[1] = _mm_unpackhi_epi16(b, one);
  }
};

// f of the eight pixels' XYZ row `row`: the matrix in 32 bits (at most 2040 x 4096 a term), the
// cube-root indices packed, then looked up one by one (SSE2 has no gather)
inline __m128i cubeRoots(const Fixed& t, const LinearPairs& p, int row) {
  const int* c = t.xyz.data() + 3 * row;
  auto pair = [](int low, int high) {  // two 16-bit lanes of one 32-bit lane
    return _mm_set1_epi32(static_cast<int>(static_cast<uint32_t>(low) | static_cast<uint32_t>(high) << 16));
  };
  const __m128i rg = pair(c[0], c[1]), b1 = pair(c[2], 1 << (Fixed::kXyzShift - 1));
  __m128i half[2];
  for (int k = 0; k < 2; ++k)
    half[k] = _mm_srai_epi32(_mm_add_epi32(_mm_madd_epi16(p.rg[k], rg), _mm_madd_epi16(p.b1[k], b1)),
                             Fixed::kXyzShift);
  const __m128i index = _mm_packs_epi32(half[0], half[1]);
  const uint16_t* root = t.cube_root.data();
  auto at = [&](int i) { return static_cast<int16_t>(root[i]); };
  return _mm_setr_epi16(at(_mm_extract_epi16(index, 0)), at(_mm_extract_epi16(index, 1)),
                        at(_mm_extract_epi16(index, 2)), at(_mm_extract_epi16(index, 3)),
                        at(_mm_extract_epi16(index, 4)), at(_mm_extract_epi16(index, 5)),
                        at(_mm_extract_epi16(index, 6)), at(_mm_extract_epi16(index, 7)));
}

// (v lo16, v hi16) pairs as 32-bit values, plus `add`, descaled by the cube root's shift, saturated to
// bytes (the low eight of the result)
inline __m128i descaledBytes(__m128i low16, __m128i high16, int add) {
  const __m128i offset = _mm_set1_epi32(add + (1 << (Fixed::kCubeRootShift - 1)));
  const int shift = Fixed::kCubeRootShift;
  const __m128i a = _mm_srai_epi32(_mm_add_epi32(_mm_unpacklo_epi16(low16, high16), offset), shift);
  const __m128i b = _mm_srai_epi32(_mm_add_epi32(_mm_unpackhi_epi16(low16, high16), offset), shift);
  return _mm_packus_epi16(_mm_packs_epi32(a, b), _mm_setzero_si128());
}

// scale x (fa - fb) + kChromaOffset, descaled: fa - fb fits 16 bits (both f in 4520 .. 32768), so its
// wrapped 16-bit difference is exact, and the product is taken whole from its two 16-bit halves
inline __m128i chromaBytes(__m128i fa, __m128i fb, int scale) {
  const __m128i diff = _mm_sub_epi16(fa, fb), k = _mm_set1_epi16(static_cast<int16_t>(scale));
  return descaledBytes(_mm_mullo_epi16(diff, k), _mm_mulhi_epi16(diff, k), kChromaOffset);
}
#endif

}  // namespace

const LabFixedPoint& labFixedPoint() {
  static const LabFixedPoint tables = makeTables();
  return tables;
}

void labFromLinear(const uint16_t* red, const uint16_t* green, const uint16_t* blue, int count, int chroma,
                   uint8_t* lightness, uint8_t* chroma_out, bool vectorised) {
  if (chroma < 0 || chroma > 2) throw std::invalid_argument("labFromLinear: the chroma channel is 0, 1 or 2");
  const Fixed& t = labFixedPoint();
  int x = 0;
#if defined(__SSE2__)
  for (; vectorised && x + 8 <= count; x += 8) {
    const LinearPairs p(_mm_loadu_si128(reinterpret_cast<const __m128i*>(red + x)),
                        _mm_loadu_si128(reinterpret_cast<const __m128i*>(green + x)),
                        _mm_loadu_si128(reinterpret_cast<const __m128i*>(blue + x)));
    const __m128i fy = cubeRoots(t, p, 1);
    // fy up to 32768: the unsigned high half of its product
    const __m128i scale = _mm_set1_epi16(kLightnessScale);
    const __m128i l = descaledBytes(_mm_mullo_epi16(fy, scale), _mm_mulhi_epu16(fy, scale), kLightnessShift);
    _mm_storel_epi64(reinterpret_cast<__m128i*>(lightness + x), l);
    if (chroma == 0) continue;
    const __m128i c =
        chroma == 1 ? chromaBytes(cubeRoots(t, p, 0), fy, kAScale) : chromaBytes(fy, cubeRoots(t, p, 2), kBScale);
    _mm_storel_epi64(reinterpret_cast<__m128i*>(chroma_out + x), c);
  }
#endif
  uint8_t unused = 0;
  for (; x < count; ++x)
    labPixel(t, red[x], green[x], blue[x], chroma, lightness[x], chroma == 0 ? unused : chroma_out[x]);
}

cv::Mat rgbToLab(const cv::Mat& rgb, bool vectorised) {
  if (rgb.type() != CV_8UC3 || rgb.empty())
    throw std::invalid_argument("rgbToLab: expected an RGB uint8 image");
  const Fixed& t = labFixedPoint();
  cv::Mat lab(rgb.size(), CV_8UC3);
  const int cols = rgb.cols;
  std::vector<uint16_t> linear(3 * static_cast<size_t>(cols));
  std::vector<uint8_t> channels(3 * static_cast<size_t>(cols));
  uint16_t *r = linear.data(), *g = r + cols, *b = g + cols;
  uint8_t *l = channels.data(), *a = l + cols, *bb = a + cols;
  for (int y = 0; y < rgb.rows; ++y) {
    const uint8_t* in = rgb.ptr<uint8_t>(y);
    for (int x = 0; x < cols; ++x) {
      r[x] = t.linear[in[3 * x]];
      g[x] = t.linear[in[3 * x + 1]];
      b[x] = t.linear[in[3 * x + 2]];
    }
    labFromLinear(r, g, b, cols, 1, l, a, vectorised);
    labFromLinear(r, g, b, cols, 2, l, bb, vectorised);
    uint8_t* out = lab.ptr<uint8_t>(y);
    for (int x = 0; x < cols; ++x) {
      out[3 * x] = l[x];
      out[3 * x + 1] = a[x];
      out[3 * x + 2] = bb[x];
    }
  }
  return lab;
}

}  // namespace detection
}  // namespace wind_turbine_inspection
