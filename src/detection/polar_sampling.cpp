// The mask's polar view round a hub guess (grouping.polar_view): cv::warpPolar's samples, every one
// of them or only those measureArms reads.
#include "wind_turbine_inspection/detection/arm_measurement.h"

#include <opencv2/imgproc.hpp>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <vector>

namespace wind_turbine_inspection {
namespace detection {
namespace {

constexpr int kChunkColumns = 8;  // the rays are sampled this many radii at a time until they leave the mask

// A ray's reach found while its samples come in, column by column from `start`: the first column of
// the first run of `gap` empty columns, or of an empty run that reaches the ray's end.
class ReachScan {
 public:
  ReachScan(int start, int gap, int columns) : next_(start), gap_(gap), columns_(columns) {}
  bool done() const { return done_; }
  int end() const { return end_; }
  // `binary` holds the ray's samples up to column `filled` (exclusive)
  void advance(const uint8_t* binary, int filled) {
    for (; next_ < filled && !done_; ++next_) {
      if (binary[next_]) {
        empty_from_ = -1;
      } else {
        if (empty_from_ < 0) empty_from_ = next_;
        if (next_ - empty_from_ + 1 >= gap_) finish(empty_from_);
      }
    }
    if (!done_ && next_ >= columns_) finish(empty_from_ >= 0 ? empty_from_ : columns_);
  }

 private:
  void finish(int end) {
    end_ = end;
    done_ = true;
  }
  int next_, gap_, columns_, empty_from_ = -1, end_ = 0;
  bool done_ = false;
};

// cv::remap's INTER_LINEAR sample of an 8-bit image at (x, y), with BORDER_CONSTANT 0, to the bit:
// the point rounded to 1/32 px (cvRound, half to even), the four neighbours weighted by the products
// of their 1/32 fractions. OpenCV's weights are those products x 32 (its 32768 for a whole pixel
// saturates to 32767, which gives the same 8-bit result) and it rounds the sum by adding 2^14 and
// shifting by 15: the same as adding 2^9 to the unscaled sum and shifting by 10. Written out so that
// only the samples wanted are taken, with no map in memory (cv::remap over the chunks' maps was more
// than half of the polar views' time; test_line_geometry.py holds its samples to warpPolar's).
inline uint8_t bilinearSample(const cv::Mat& image, float x, float y) {
  const int sx = cvRound(x * 32.0f), sy = cvRound(y * 32.0f);
  const int x0 = sx >> 5, y0 = sy >> 5, fx = sx & 31, fy = sy & 31;
  const int width = image.cols, height = image.rows;
  int p00, p01, p10, p11;
  if (static_cast<unsigned>(x0) < static_cast<unsigned>(width - 1) &&
      static_cast<unsigned>(y0) < static_cast<unsigned>(height - 1)) {
    const uint8_t* top = image.ptr<uint8_t>(y0) + x0;
    const uint8_t* bottom = top + image.step[0];
    p00 = top[0], p01 = top[1], p10 = bottom[0], p11 = bottom[1];
  } else {
    if (x0 >= width || x0 + 1 < 0 || y0 >= height || y0 + 1 < 0) return 0;
    auto at = [&](int u, int v) -> int {
      return u >= 0 && u < width && v >= 0 && v < height ? image.ptr<uint8_t>(v)[u] : 0;
    };
    p00 = at(x0, y0), p01 = at(x0 + 1, y0), p10 = at(x0, y0 + 1), p11 = at(x0 + 1, y0 + 1);
  }
  const int sum = (p00 * (32 - fx) + p01 * fx) * (32 - fy) + (p10 * (32 - fx) + p11 * fx) * fy;
  return static_cast<uint8_t>((sum + 512) >> 10);
}

// The rays' directions: the cosines and sines of warpPolar's row angles, our row k its row -k.
// Kept for the last ray count of the thread (every view of a detection has the same): made for each
// view, they were a fiftieth of an outdoor frame.
struct RayDirections {
  int rays = 0;
  std::vector<double> cos, sin;
};

const RayDirections& rayDirections(int rays) {
  thread_local RayDirections directions;
  if (directions.rays == rays) return directions;
  directions.cos.resize(rays);
  directions.sin.resize(rays);
  const double angle_step = CV_2PI / rays;
  for (int k = 0; k < rays; ++k) {
    const int phi = k == 0 ? 0 : rays - k;  // our row k is OpenCV's row -k
    directions.cos[k] = std::cos(angle_step * phi);
    directions.sin[k] = std::sin(angle_step * phi);
  }
  directions.rays = rays;
  return directions;
}

// cv::warpPolar's samples for a few of its rows and a range of its columns (its own map arithmetic:
// float radii, double products, float coordinates, then remap's bilinear sample).
class PolarMap {
 public:
  PolarMap(const cv::Point2d& hub, double radius, int columns, int rays)
      : centre_(static_cast<float>(hub.x), static_cast<float>(hub.y)), radii_(columns),
        directions_(rayDirections(rays)) {
    const double radius_step = radius / columns;
    for (int c = 0; c < columns; ++c) radii_[c] = static_cast<float>(c * radius_step);  // (kept as double)
  }

  // samples of our row `row` (counter-clockwise; OpenCV's row -row) over columns [from, to), into
  // view.samples / view.binary: with SSE2 four at a time where all four have their neighbours in the
  // image, bilinearSample's arithmetic lane by lane; one at a time elsewhere
  void sample(const cv::Mat& mask, int row, int from, int to, PolarImage& view) const {
    const double cx = centre_.x, cy = centre_.y, cp = directions_.cos[row], sp = directions_.sin[row];
    const double* radii = radii_.data();
    uint8_t* __restrict samples = view.samples.ptr<uint8_t>(row);
    uint8_t* __restrict binary = view.binary.ptr<uint8_t>(row);
    auto one = [&](int c) {
      const uint8_t value =
          bilinearSample(mask, static_cast<float>(radii[c] * cp + cx), static_cast<float>(radii[c] * sp + cy));
      samples[c] = value;
      binary[c] = value >= 128 ? 1 : 0;
    };
    int c = from;
#if defined(__SSE2__)
    const __m128d vcp = _mm_set1_pd(cp), vsp = _mm_set1_pd(sp), vcx = _mm_set1_pd(cx), vcy = _mm_set1_pd(cy);
    const __m128 v32 = _mm_set1_ps(32.0f);
    const __m128i last_x = _mm_set1_epi32(mask.cols - 1), last_y = _mm_set1_epi32(mask.rows - 1);
    const __m128i minus_one = _mm_set1_epi32(-1), fraction = _mm_set1_epi32(31), zero = _mm_setzero_si128();
    const __m128i whole = _mm_set1_epi16(32), half = _mm_set1_epi32(512);
    const uint8_t* data = mask.data;
    const size_t step = mask.step[0];
    // a sample's top-left neighbour's offset y0 * step + x0 by one _mm_madd_epi16 of (x0, y0) with
    // (1, step): both within 16 bits inside the image, when a row is shorter than 2^15 bytes
    const bool offsets_in_16_bits = step < 32768 && mask.rows < 32768;
    const __m128i offset_weights = _mm_set1_epi32(static_cast<int>(1u | static_cast<uint32_t>(step) << 16));
    for (; offsets_in_16_bits && c + 4 <= to; c += 4) {
      const __m128d low = _mm_loadu_pd(radii + c), high = _mm_loadu_pd(radii + c + 2);
      const __m128 x = _mm_movelh_ps(_mm_cvtpd_ps(_mm_add_pd(_mm_mul_pd(low, vcp), vcx)),
                                     _mm_cvtpd_ps(_mm_add_pd(_mm_mul_pd(high, vcp), vcx)));
      const __m128 y = _mm_movelh_ps(_mm_cvtpd_ps(_mm_add_pd(_mm_mul_pd(low, vsp), vcy)),
                                     _mm_cvtpd_ps(_mm_add_pd(_mm_mul_pd(high, vsp), vcy)));
      const __m128i sx = _mm_cvtps_epi32(_mm_mul_ps(x, v32)), sy = _mm_cvtps_epi32(_mm_mul_ps(y, v32));
      const __m128i x0 = _mm_srai_epi32(sx, 5), y0 = _mm_srai_epi32(sy, 5);
      const __m128i inside = _mm_and_si128(_mm_and_si128(_mm_cmpgt_epi32(x0, minus_one), _mm_cmpgt_epi32(last_x, x0)),
                                           _mm_and_si128(_mm_cmpgt_epi32(y0, minus_one), _mm_cmpgt_epi32(last_y, y0)));
      if (_mm_movemask_epi8(inside) != 0xFFFF) {
        for (int k = 0; k < 4; ++k) one(c + k);
        continue;
      }
      alignas(16) int offsets[4];
      _mm_store_si128(reinterpret_cast<__m128i*>(offsets),
                      _mm_madd_epi16(_mm_or_si128(x0, _mm_slli_epi32(y0, 16)), offset_weights));
      uint64_t top = 0, bottom = 0;  // each sample's two upper and two lower neighbours, 16 bits a pair
      for (int k = 0; k < 4; ++k) {
        const uint8_t* pixel = data + offsets[k];
        uint16_t upper, lower;
        std::memcpy(&upper, pixel, 2);
        std::memcpy(&lower, pixel + step, 2);
        top |= static_cast<uint64_t>(upper) << (16 * k);
        bottom |= static_cast<uint64_t>(lower) << (16 * k);
      }
      // all 16 neighbours set, or none: every weighting gives 255 (0); most blocks of a ray lie inside
      // an arm or beyond it, and the weights were a third of a block's instructions
      if ((top & bottom) == ~uint64_t{0} || (top | bottom) == 0) {
        const uint32_t bytes = top == 0 ? 0u : 0xFFFFFFFFu, bits = bytes & 0x01010101u;
        std::memcpy(samples + c, &bytes, 4);
        std::memcpy(binary + c, &bits, 4);
        continue;
      }
      // across: p0 (32 - fx) + p1 fx, both rows; then down: upper (32 - fy) + lower fy (<= 261120)
      const __m128i fx = _mm_packs_epi32(_mm_and_si128(sx, fraction), zero);
      const __m128i fy = _mm_packs_epi32(_mm_and_si128(sy, fraction), zero);
      const __m128i across_weights = _mm_unpacklo_epi16(_mm_sub_epi16(whole, fx), fx);
      const __m128i upper = _mm_madd_epi16(_mm_unpacklo_epi8(_mm_cvtsi64_si128(static_cast<long long>(top)), zero),
                                           across_weights);
      const __m128i lower = _mm_madd_epi16(_mm_unpacklo_epi8(_mm_cvtsi64_si128(static_cast<long long>(bottom)), zero),
                                           across_weights);
      const __m128i rows_interleaved = _mm_unpacklo_epi16(_mm_packs_epi32(upper, zero), _mm_packs_epi32(lower, zero));
      const __m128i sum = _mm_madd_epi16(rows_interleaved, _mm_unpacklo_epi16(_mm_sub_epi16(whole, fy), fy));
      const __m128i value = _mm_packs_epi32(_mm_srai_epi32(_mm_add_epi32(sum, half), 10), zero);  // 16-bit, 0..255
      const int bytes = _mm_cvtsi128_si32(_mm_packus_epi16(value, zero));
      const int bits = _mm_cvtsi128_si32(_mm_packus_epi16(_mm_srli_epi16(value, 7), zero));  // value >= 128
      std::memcpy(samples + c, &bytes, 4);
      std::memcpy(binary + c, &bits, 4);
    }
#endif
    for (; c < to; ++c) one(c);
  }

 private:
  cv::Point2f centre_;
  std::vector<double> radii_;  // warpPolar's float radii, held as doubles: its products are double
  const RayDirections& directions_;  // the thread's (rayDirections), unchanged while this map samples
};

void checkGeometry(const cv::Mat& mask, double radius, int columns, int rays, int start, int gap) {
  if (mask.type() != CV_8U || mask.empty()) throw std::invalid_argument("samplePolar: expected a uint8 mask");
  if (columns < 1 || rays < 1 || !(radius > 0.0) || start < 0 || start >= columns || gap < 1)
    throw std::invalid_argument("samplePolar: bad view geometry");
}

}  // namespace

void samplePolar(const cv::Mat& mask, const cv::Point2d& hub, double radius, int columns, int rays, int start, int gap,
                 PolarImage& view) {
  checkGeometry(mask, radius, columns, rays, start, gap);
  // WARP_FILL_OUTLIERS: without it warpPolar remaps with BORDER_TRANSPARENT and leaves the samples
  // beyond the image as whatever the new buffer held
  cv::Mat polar;
  cv::warpPolar(mask, polar, cv::Size(columns, rays), cv::Point2f(static_cast<float>(hub.x), static_cast<float>(hub.y)),
                radius, cv::INTER_LINEAR + cv::WARP_POLAR_LINEAR + cv::WARP_FILL_OUTLIERS);
  // OpenCV's rows turn clockwise on the screen from +u; ours turn counter-clockwise: row k is its -k
  view.samples.create(rays, columns, CV_8U);
  view.binary.create(rays, columns, CV_8U);
  view.reach.assign(rays, 0.0);
  view.radius_step = radius / columns;
  for (int k = 0; k < rays; ++k) {
    const uint8_t* in = polar.ptr<uint8_t>(k == 0 ? 0 : rays - k);
    uint8_t* samples = view.samples.ptr<uint8_t>(k);
    uint8_t* binary = view.binary.ptr<uint8_t>(k);
    std::copy(in, in + columns, samples);
    for (int c = 0; c < columns; ++c) binary[c] = samples[c] >= 128 ? 1 : 0;
    ReachScan scan(start, gap, columns);
    scan.advance(binary, columns);
    view.reach[k] = static_cast<double>(scan.end()) * view.radius_step;
  }
}

void samplePolarForArms(const cv::Mat& mask, const cv::Point2d& hub, double radius, int columns, int rays, int start,
                        int gap, double disk_radius, const ArmParameters& p, PolarImage& view) {
  checkGeometry(mask, radius, columns, rays, start, gap);
  view.disk_radius = disk_radius;
  // not zeroed here: a ray's samples are written out from `start`, and what lies before that and
  // past its last sample is zeroed at the end, within the columns kept (zeroing two whole views was
  // more than their sampling)
  view.samples.create(rays, columns, CV_8U);
  view.binary.create(rays, columns, CV_8U);
  view.reach.assign(rays, 0.0);
  view.radius_step = radius / columns;
  view.step = CV_2PI / rays;
  PolarMap map(hub, radius, columns, rays);
  std::vector<int> filled(rays, start);
  // 1. every ray out to its reach, a chunk of columns at a time
  for (int k = 0; k < rays; ++k) {
    ReachScan scan(start, gap, columns);
    while (!scan.done()) {
      const int to = std::min(columns, filled[k] + kChunkColumns);
      map.sample(mask, k, filled[k], to, view);
      filled[k] = to;
      scan.advance(view.binary.ptr<uint8_t>(k), to);
    }
    view.reach[k] = static_cast<double>(scan.end()) * view.radius_step;
  }
  // 2. what measureArms reads beyond that: each run's rays and margins out to the run's longest reach
  // (+ 2 columns), the same runs and margins it takes
  std::vector<int> needed(rays, 0);
  const int margin = static_cast<int>(std::ceil(p.arm_margin_rad / view.step));
  for (const auto& run : rayRuns(view, p.min_ray_px)) {
    double longest = -HUGE_VAL;
    for (int row : run) longest = std::max(longest, view.reach[row]);
    const int last = std::min(columns, static_cast<int>(std::ceil(longest / view.radius_step)) + 2);
    auto need = [&](int row) {
      const int k = ((row % rays) + rays) % rays;
      needed[k] = std::max(needed[k], last);
    };
    // a run may wrap round from the last ray to the first: its rows, then the margins beyond its ends
    for (int row : run) need(row);
    for (int i = 1; i <= margin; ++i) {
      need(run.front() - i);
      need(run.back() + i);
    }
  }
  for (int k = 0; k < rays; ++k) {
    if (needed[k] > filled[k]) map.sample(mask, k, filled[k], needed[k], view);
  }
  // the columns beyond every ray's last sample are dropped (a narrower view, the same radius_step)
  int used = start + 1;
  for (int k = 0; k < rays; ++k) used = std::max(used, std::max(filled[k], needed[k]));
  for (int k = 0; k < rays; ++k) {
    const int end = std::min(used, std::max(filled[k], needed[k]));
    for (cv::Mat* image : {&view.samples, &view.binary}) {
      uint8_t* row = image->ptr<uint8_t>(k);
      std::fill(row, row + start, 0);
      std::fill(row + end, row + used, 0);
    }
  }
  view.samples = view.samples.colRange(0, used);
  view.binary = view.binary.colRange(0, used);
}

}  // namespace detection
}  // namespace wind_turbine_inspection
