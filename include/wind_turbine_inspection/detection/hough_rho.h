// The rho index of an edge pixel's vote in each theta row, rounded as OpenCV's Hough transforms round
// it: cvRound(x * cos + y * sin), both products and their sum rounded to float, half to even. Shared by
// the probabilistic and the standard Hough (probabilistic_hough.h, standard_hough.h), which must give
// cv2's lines to the bit.
#pragma once

#include <opencv2/core.hpp>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace wind_turbine_inspection {
namespace detection {

// cells[n] = (cvRound(x cos[n] + y sin[n]) << shift) + base[n] for n < count. With SSE2, four rows at a
// time (_mm_cvtps_epi32 rounds as cvRound does): cos, sin, base and cells padded to a multiple of four.
inline void houghRhoCells(int x, int y, const float* cos, const float* sin, const int* base, int shift, int count,
                          int* cells) {
#if defined(__SSE2__)
  const __m128 fx = _mm_set1_ps(static_cast<float>(x)), fy = _mm_set1_ps(static_cast<float>(y));
  for (int n = 0; n < count; n += 4) {
    const __m128 r = _mm_add_ps(_mm_mul_ps(fx, _mm_loadu_ps(cos + n)), _mm_mul_ps(fy, _mm_loadu_ps(sin + n)));
    const __m128i row = _mm_loadu_si128(reinterpret_cast<const __m128i*>(base + n));
    const __m128i cell = _mm_add_epi32(_mm_slli_epi32(_mm_cvtps_epi32(r), shift), row);
    _mm_storeu_si128(reinterpret_cast<__m128i*>(cells + n), cell);
  }
#else
  const float fx = static_cast<float>(x), fy = static_cast<float>(y);
  for (int n = 0; n < count; ++n) {
    // two roundings, then the sum's: named, the products cannot be fused into one multiply-add
    const float product_x = fx * cos[n], product_y = fy * sin[n];
    cells[n] = cvRound(product_x + product_y) * (1 << shift) + base[n];
  }
#endif
}

}  // namespace detection
}  // namespace wind_turbine_inspection
