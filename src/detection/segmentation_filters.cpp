#include "wind_turbine_inspection/detection/segmentation_filters.h"

#include "wind_turbine_inspection/detection/lab_conversion.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cstdint>
#include <cstring>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif
#include <memory>
#include <mutex>
#include <string>
#include <stdexcept>
#include <vector>

namespace wind_turbine_inspection {
namespace detection {
namespace {

constexpr int kHsvShift = 12;   // OpenCV's fixed point for 8-bit HSV

// OpenCV's division tables for 8-bit RGB -> HSV (S = diff * 255 / V, H = diff' * 180 / (6 diff))
struct HsvTables {
  std::array<int, 256> saturation{}, hue{};
  HsvTables() {
    for (int i = 1; i < 256; ++i) {
      saturation[i] = cvRound((255 << kHsvShift) / static_cast<double>(i));
      hue[i] = cvRound((180 << kHsvShift) / (6.0 * i));
    }
  }
};

const HsvTables& hsvTables() {
  static const HsvTables tables;
  return tables;
}

// Sums over k x k windows of an 8-bit image (any channel count), one output row at a time: the
// sums along k padded rows kept in a ring and a running sum down the columns. The box filter's
// anchor is its centre (k / 2, OpenCV's default); the image is padded by BORDER_REFLECT_101, so that
// every window lies in the padded image. Streaming keeps the buffers in cache; whole images of int
// sums cost more in memory traffic than the filter itself.
template <typename Sum>
class RunningBoxSum {
 public:
  RunningBoxSum(const cv::Mat& src, int k)
      : src_(src), k_(k), before_(k / 2), channels_(src.channels()), width_(src.cols * src.channels()),
        ring_(static_cast<size_t>(k) * width_), column_(width_, 0),
        padded_row_(static_cast<size_t>(src.cols + k - 1) * src.channels()), border_columns_(k - 1) {
    // the source columns the reflected borders take (BORDER_REFLECT_101, as cv::copyMakeBorder pads)
    for (int i = 0; i < k - 1; ++i)
      border_columns_[i] = cv::borderInterpolate(borderColumn(i) - before_, src.cols, cv::BORDER_REFLECT_101);
    for (int r = 0; r < k; ++r) enter(r);
  }

  // the sums of output row y, for y = 0, 1, 2, ... in turn
  const Sum* next() {
    if (next_row_ > 0) enter(next_row_ + k_ - 1);  // into the ring slot of the row that leaves (next_row_ - 1)
    ++next_row_;
    return column_.data();
  }

 private:
  Sum* slot_for(int padded_row) { return ring_.data() + static_cast<size_t>(padded_row % k_) * width_; }

  // the row's sums along it into its ring slot, and down the columns the change from the slot's last
  // row to it (one pass over the columns; restrict: byte loads may alias the sums). The ring starts
  // zeroed, so while the first k rows come in no row leaves: the change is the row's sums.
  void enter(int padded_row) {
    Sum* __restrict slot = slot_for(padded_row);
    Sum* __restrict column = column_.data();
    const uint8_t* __restrict in = paddedRow(padded_row);
    // the usual windows with their row's sums in registers: one pass, no sums stored along the way
    // (the passes below, one per window column, were half the HSV test's instructions)
    if (k_ == 3) return enterFixed<3>(in, slot, column);
    if (k_ == 5) return enterFixed<5>(in, slot, column);
    for (int x0 = 0; x0 < width_; x0 += kStripe) {
      const int n = std::min(kStripe, width_ - x0);
      Sum along[kStripe];
      for (int x = 0; x < n; ++x) along[x] = in[x0 + x];
      for (int i = 1; i < k_; ++i) {
        const uint8_t* __restrict shifted = in + x0 + i * channels_;
        for (int x = 0; x < n; ++x) along[x] = static_cast<Sum>(along[x] + shifted[x]);
      }
      Sum* __restrict old = slot + x0;
      Sum* __restrict down = column + x0;
      for (int x = 0; x < n; ++x) down[x] = static_cast<Sum>(down[x] + along[x] - old[x]);
      for (int x = 0; x < n; ++x) old[x] = along[x];
    }
  }

  template <int K>
  void enterFixed(const uint8_t* __restrict in, Sum* __restrict old, Sum* __restrict down) {
    const int step = channels_;
    for (int x = 0; x < width_; ++x) {
      Sum along = in[x];
      for (int i = 1; i < K; ++i) along = static_cast<Sum>(along + in[x + i * step]);
      down[x] = static_cast<Sum>(down[x] + along - old[x]);
      old[x] = along;
    }
  }

  // row `padded_row` of the image padded by BORDER_REFLECT_101 (k / 2 before, the rest after), made
  // a row at a time in one buffer that stays in cache: the whole padded image, written and read
  // again, was more memory traffic than the sums
  const uint8_t* paddedRow(int padded_row) {
    const int y = cv::borderInterpolate(padded_row - before_, src_.rows, cv::BORDER_REFLECT_101);
    const uint8_t* row = src_.ptr<uint8_t>(y);
    uint8_t* out = padded_row_.data();
    std::copy(row, row + width_, out + before_ * channels_);
    for (int i = 0; i < k_ - 1; ++i)
      std::copy(row + border_columns_[i] * channels_, row + (border_columns_[i] + 1) * channels_,
                out + borderColumn(i) * channels_);
    return out;
  }

  // the padded column of border pixel i: the k / 2 before the image, then the rest after it
  int borderColumn(int i) const { return i < before_ ? i : src_.cols + i; }

  static constexpr int kStripe = 256;  // columns of a row summed at a time, on the stack

  const cv::Mat src_;
  int k_, before_, channels_, width_;
  std::vector<Sum> ring_, column_;
  std::vector<uint8_t> padded_row_;
  std::vector<int> border_columns_;  // the source column of each padded border column, left then right
  int next_row_ = 0;
};

// 16-bit sums (twice the SIMD lanes of 32) hold any window up to 257 levels
using SmallBoxSum = RunningBoxSum<uint16_t>;
constexpr int kSmallBoxMax = 65535 / 255;

// A sum of n levels as their mean rounded to the nearest level (halves up; n odd has none)
inline int roundedMean(int sum, int n) { return (2 * sum + n) / (2 * n); }

// roundedMean for every sum of n levels, looked up: a division a pixel was most of a filter's time
std::vector<uint8_t> meanTable(int n) {
  std::vector<uint8_t> table(255 * static_cast<size_t>(n) + 1);
  for (size_t sum = 0; sum < table.size(); ++sum) table[sum] = static_cast<uint8_t>(roundedMean(static_cast<int>(sum), n));
  return table;
}

// The smallest of the four means is the mean of the smallest sum (rounding keeps the order): a
// pixel is smooth when a sum is at most the largest whose mean is within max_step (-1: none is)
int largestSmoothSum(int size, double max_step) {
  const std::vector<uint8_t> mean = meanTable(size);
  int largest = -1;
  while (largest + 1 < static_cast<int>(mean.size()) && mean[largest + 1] <= max_step) ++largest;
  return largest;
}

// The first x in [from, to) where row[x] is set (kSet) or 0 (!kSet), or `to`: eight bytes at a time
// past the others (a word has a zero byte when (w - 0x01..01) & ~w & 0x80..80 is not 0)
template <bool kSet>
inline int nextWhere(const uint8_t* row, int from, int to) {
  constexpr uint64_t kOnes = 0x0101010101010101ull, kHighs = 0x8080808080808080ull;
  auto wanted = [](uint8_t v) { return kSet ? v != 0 : v == 0; };
  int x = from;
  while (x < to && (x & 7) != 0 && !wanted(row[x])) ++x;
  if (x < to && wanted(row[x])) return x;
  for (; x + 8 <= to; x += 8) {
    uint64_t word;
    std::memcpy(&word, row + x, 8);
    if (kSet ? word != 0 : ((word - kOnes) & ~word & kHighs) != 0) break;
  }
  while (x < to && !wanted(row[x])) ++x;
  return x;
}

inline int nextSet(const uint8_t* row, int from, int to) { return nextWhere<true>(row, from, to); }
inline int nextUnset(const uint8_t* row, int from, int to) { return nextWhere<false>(row, from, to); }

// visit(y, x) for every set pixel of a uint8 mask, row by row (eight unset ones at a time past)
template <typename Visit>
void forEachSet(const cv::Mat& mask, Visit&& visit) {
  for (int y = 0; y < mask.rows; ++y) {
    const uint8_t* row = mask.ptr<uint8_t>(y);
    for (int x = nextSet(row, 0, mask.cols); x < mask.cols; x = nextSet(row, x + 1, mask.cols)) visit(y, x);
  }
}

void requireRgb(const cv::Mat& rgb, const char* what) {
  if (rgb.type() != CV_8UC3 || rgb.empty()) throw std::invalid_argument(std::string(what) + ": expected an RGB uint8 image");
}

void requireSize(int size, const char* what) {
  if (size < 1) throw std::invalid_argument(std::string(what) + ": the window must be at least 1 px");
}

// roundedMean of every sum of n levels as a 16-bit product: (2 sum + n) * multiplier >> shift, the
// multiplier the largest that fits 16 bits, checked exact for every sum when made (the table
// lookups it replaces do not vectorise). None (exact false) when 2 sum + n overflows 16 bits
// (n > 128) or no multiplier is exact.
struct MeanDivisor {
  int n = 1;
  uint16_t multiplier = 0;
  int shift = 0;
  bool exact = false;

  explicit MeanDivisor(int count) : n(count) {
    if (511 * n > 65535) return;
    for (int s = 31; s >= 16 && !exact; --s) {
      const uint64_t m = ((uint64_t{1} << s) + 2 * n - 1) / (2 * n);
      if (m > 65535) continue;
      multiplier = static_cast<uint16_t>(m);
      shift = s;
      exact = true;
      for (int sum = 0; sum <= 255 * n && exact; ++sum)
        exact = static_cast<int>(((2 * sum + n) * m) >> s) == roundedMean(sum, n);
    }
  }
};

// The rounded means of `count` box sums into `out` (SSE2 eight at a time where there is SSE2)
void meansOf(const uint16_t* __restrict sums, int count, const MeanDivisor& divisor, uint8_t* __restrict out) {
  int x = 0;
#if defined(__SSE2__)
  const __m128i n = _mm_set1_epi16(static_cast<int16_t>(divisor.n));
  const __m128i multiplier = _mm_set1_epi16(static_cast<int16_t>(divisor.multiplier));
  const __m128i shift = _mm_cvtsi32_si128(divisor.shift - 16);
  for (; x + 16 <= count; x += 16) {
    __m128i low = _mm_loadu_si128(reinterpret_cast<const __m128i*>(sums + x));
    __m128i high = _mm_loadu_si128(reinterpret_cast<const __m128i*>(sums + x + 8));
    low = _mm_srl_epi16(_mm_mulhi_epu16(_mm_add_epi16(_mm_add_epi16(low, low), n), multiplier), shift);
    high = _mm_srl_epi16(_mm_mulhi_epu16(_mm_add_epi16(_mm_add_epi16(high, high), n), multiplier), shift);
    _mm_storeu_si128(reinterpret_cast<__m128i*>(out + x), _mm_packus_epi16(low, high));
  }
#endif
  for (; x < count; ++x) out[x] = static_cast<uint8_t>(((2u * sums[x] + divisor.n) * divisor.multiplier) >> divisor.shift);
}

// The (smoothed) channels of an RGB image as three planes, a row at a time: the channels split
// (cv::split, SIMD), each plane's box sums and their rounded means. A pixel's three channels side by
// side (as the RGB image holds them) kept every later step scalar; planes let the compiler and
// meansOf take 16 pixels at a time. (labChannel keeps them side by side: its table lookup sets the
// pace, and the planes' memory, beside a 32 MB table, cost it a third more.)
class ChannelRows {
 public:
  ChannelRows(const cv::Mat& rgb, int presmooth)
      : divisor_(presmooth > 1 ? presmooth * presmooth : 1), cols_(rgb.cols) {
    cv::split(rgb, planes_);
    if (presmooth <= 1) return;
    if (!divisor_.exact) mean_ = meanTable(divisor_.n);
    for (int c = 0; c < 3; ++c) {
      sums_.emplace_back(planes_[c], presmooth);
      rows_[c].resize(cols_);
    }
  }

  // channel c (0 R, 1 G, 2 B) of row y, after next(y) and for y = 0, 1, 2, ... in turn
  void next(int y) {
    for (int c = 0; c < 3; ++c) {
      if (sums_.empty()) {
        current_[c] = planes_[c].ptr<uint8_t>(y);
        continue;
      }
      const uint16_t* summed = sums_[c].next();
      if (divisor_.exact) {
        meansOf(summed, cols_, divisor_, rows_[c].data());
      } else {
        for (int x = 0; x < cols_; ++x) rows_[c][x] = mean_[summed[x]];
      }
      current_[c] = rows_[c].data();
    }
  }
  const uint8_t* channel(int c) const { return current_[c]; }

 private:
  MeanDivisor divisor_;
  int cols_;
  std::vector<cv::Mat> planes_;
  std::vector<SmallBoxSum> sums_;
  std::vector<uint8_t> mean_;
  std::array<std::vector<uint8_t>, 3> rows_;
  std::array<const uint8_t*, 3> current_{};
};

// 255 where blue minus red (saturated at 0) is at most max_blue_excess (any int), a row of them
void blueTest(const uint8_t* __restrict r, const uint8_t* __restrict b, int cols, int max_blue_excess,
              uint8_t* __restrict out) {
  if (max_blue_excess < 0) {
    std::fill(out, out + cols, 0);
    return;
  }
  const uint8_t limit = static_cast<uint8_t>(std::min(max_blue_excess, 255));
  for (int x = 0; x < cols; ++x) {
    const uint8_t excess = b[x] > r[x] ? static_cast<uint8_t>(b[x] - r[x]) : 0;
    out[x] = excess <= limit ? 255 : 0;
  }
}

// 255 where max - min passes at V (hsvInRange's `passing` table), a row of pixels. The lookups stay
// scalar (GCC's vectorised form of them, built through the stack, stalled on every 16 pixels: twice
// the time); where there is SSE2, 16 pixels at a time are first tested against the bounds over every
// V (max - min at most `most_spread`, V at least `least_value`), and a block with none inside is 0 at
// once: the sky, too saturated, is most of a frame.
__attribute__((optimize("no-tree-vectorize"))) void testByValue(const uint8_t* __restrict value,
                                                                const uint8_t* __restrict spread, int cols,
                                                                const std::array<uint32_t, 256>& passing,
                                                                uint8_t most_spread, uint8_t least_value,
                                                                uint8_t* __restrict out) {
  auto test = [&](int x) {
    const uint32_t span = passing[value[x]];
    out[x] = static_cast<uint8_t>(-static_cast<int>(spread[x] - (span & 0xffffu) <= (span >> 16)));
  };
  int x = 0;
#if defined(__SSE2__)
  const __m128i most = _mm_set1_epi8(static_cast<char>(most_spread)), least = _mm_set1_epi8(static_cast<char>(least_value));
  for (; x + 16 <= cols; x += 16) {
    const __m128i s = _mm_loadu_si128(reinterpret_cast<const __m128i*>(spread + x));
    const __m128i v = _mm_loadu_si128(reinterpret_cast<const __m128i*>(value + x));
    // unsigned s <= most and v >= least: min(s, most) == s and max(v, least) == v
    const __m128i maybe = _mm_and_si128(_mm_cmpeq_epi8(_mm_min_epu8(s, most), s), _mm_cmpeq_epi8(_mm_max_epu8(v, least), v));
    if (_mm_movemask_epi8(maybe) == 0) {
      _mm_storeu_si128(reinterpret_cast<__m128i*>(out + x), _mm_setzero_si128());
      continue;
    }
    for (int i = x; i < x + 16; ++i) test(i);
  }
#endif
  for (; x < cols; ++x) test(x);
}

// L and one other channel of cv::COLOR_RGB2Lab for every 8-bit colour (L in the low byte), indexed by
// (R << 16 | G << 8 | B), made once per process (lab_conversion.h: OpenCV's bits, 0.06 s). One lookup
// a pixel, though the 32 MB table misses the cache for the rarer colours, costs less than converting
// the rows (three linear-light lookups, two cube roots and the arithmetic: labChannel took 1.2-1.3 ms
// a 640 x 360 crop, the lookup then 0.8; two tables, one a channel, cost a quarter more).
const std::vector<uint16_t>& labTable(int channel) {
  static std::once_flag made[3];
  static std::vector<uint16_t> tables[3];
  std::call_once(made[channel], [channel] {
    std::vector<uint16_t>& table = tables[channel];
    table.resize(size_t{1} << 24);
    const std::array<uint16_t, 256>& linear = labFixedPoint().linear;
    std::array<uint16_t, 256> red, green, blue;
    std::array<uint8_t, 256> lightness, chroma;
    for (int b = 0; b < 256; ++b) blue[b] = linear[b];
    for (int r = 0; r < 256; ++r) {
      red.fill(linear[r]);
      for (int g = 0; g < 256; ++g) {
        green.fill(linear[g]);
        labFromLinear(red.data(), green.data(), blue.data(), 256, channel, lightness.data(), chroma.data());
        const uint8_t* other = channel == 0 ? lightness.data() : chroma.data();
        uint16_t* out = table.data() + (static_cast<size_t>(r) << 16 | static_cast<size_t>(g) << 8);
        for (int b = 0; b < 256; ++b) out[b] = static_cast<uint16_t>(lightness[b] | other[b] << 8);
      }
    }
  });
  return tables[channel];
}

// labChannel's lookup of a row: each pixel's channel and L from `table` by its (mean) levels (side by
// side, with a byte after the last), the channel into `out` and both into four partial histograms
// each (level + 256 k), the pixels set in `ignored` counted in neither. Four pixels a step, each with
// its own partial: the pixel's partial was most of a pixel's arithmetic. Raw restrict pointers: through
// the vectors every store might move their data (aliasing), and the table's address and the row's
// length were loaded again for each pixel.
template <bool kIgnore>
void lookUpRow(const uint8_t* __restrict level, int cols, const uint16_t* __restrict table,
               const uint8_t* __restrict ignored, uint8_t* __restrict out, int* __restrict counts,
               int* __restrict lightness_counts) {
  auto one = [&](int x, int partial) {
    // R, G, B and the next byte, read as one word: R << 16 | G << 8 | B is its big-endian value >> 8
    uint32_t word;
    std::memcpy(&word, level + 3 * x, 4);
#if __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__
    word = __builtin_bswap32(word);
#endif
    const uint16_t both = table[word >> 8];
    const uint8_t value = static_cast<uint8_t>(both >> 8);
    out[x] = value;
    const int counted = kIgnore ? ignored[x] == 0 : 1;  // (0: counted nowhere)
    counts[partial << 8 | value] += counted;
    lightness_counts[partial << 8 | (both & 0xff)] += counted;
  };
  int x = 0;
  for (; x + 4 <= cols; x += 4) {
    one(x, 0);
    one(x + 1, 1);
    one(x + 2, 2);
    one(x + 3, 3);
  }
  for (; x < cols; ++x) one(x, x & 3);
}

// The histogram of four partial ones (level + 256 k: counting consecutive pixels into four sets of
// counters keeps a run of one level from waiting on each increment of the same counter)
std::vector<int> foldPartials(const std::vector<int>& partial) {
  std::vector<int> counts(256);
  for (int level = 0; level < 256; ++level)
    counts[level] = partial[level] + partial[256 + level] + partial[512 + level] + partial[768 + level];
  return counts;
}

constexpr int kClipped = 250;  // a channel this bright has lost its level (the glow rule's "clipped")

// removeClippedGlow's split of the mask's blue-clipped pixels by green minus red (the sky's hue where
// its blue is lost): the side above Otsu's threshold cleared from `mask`. False, the mask untouched,
// when there are none or more than `max_green_share` of them have green clipped as well (then green
// minus red is the turbine's grey and the glow's alike: exposure 1.5 x, three blades 64 -> 26 %).
bool splitClippedByHue(const cv::Mat& rgb, cv::Mat& mask, double max_green_share) {
  std::vector<uint8_t> hue;
  long green_clipped = 0;
  forEachSet(mask, [&](int y, int x) {
    const uint8_t* pixel = rgb.ptr<uint8_t>(y) + 3 * x;
    if (pixel[2] < kClipped) return;
    hue.push_back(static_cast<uint8_t>(std::max(pixel[1] - pixel[0], 0)));
    green_clipped += pixel[1] >= kClipped;
  });
  if (hue.empty() || green_clipped > max_green_share * static_cast<double>(hue.size())) return false;
  cv::Mat values(1, static_cast<int>(hue.size()), CV_8U, hue.data()), unused;
  const int threshold = static_cast<int>(cv::threshold(values, unused, 0, 255, cv::THRESH_BINARY | cv::THRESH_OTSU));
  forEachSet(mask, [&](int y, int x) {  // (a pixel cleared as the row is walked: nextSet reads ahead of it)
    const uint8_t* pixel = rgb.ptr<uint8_t>(y) + 3 * x;
    if (pixel[2] >= kClipped && std::max(pixel[1] - pixel[0], 0) > threshold) mask.ptr<uint8_t>(y)[x] = 0;
  });
  return true;
}

}  // namespace

void hsvInRange(const cv::Mat& rgb, int presmooth, const std::array<int, 3>& low, const std::array<int, 3>& high,
                int max_blue_excess, cv::Mat& mask, cv::Mat& neutral) {
  requireRgb(rgb, "hsvInRange");
  const bool smooth = presmooth > 1;
  if (smooth && presmooth * presmooth > kSmallBoxMax) throw std::invalid_argument("hsvInRange: presmooth is at most 16 px");
  ChannelRows channels(rgb, presmooth);
  const bool test_blue = max_blue_excess < 255;
  const HsvTables& tables = hsvTables();
  // where every hue passes (the usual case) S and V decide alone: S grows with max - min at a given
  // V, so the pixels passing at V are those with max - min in [lowest[V], highest[V]] (two 256-entry
  // tables that stay in the L1 cache; one 64 K table by (V, max - min) did not, and cost twice as much)
  const bool any_hue = low[0] <= 0 && high[0] >= 179;
  std::array<uint8_t, 256> lowest, highest;
  lowest.fill(255);
  highest.fill(0);
  for (int v = std::max(low[2], 0); any_hue && v <= std::min(high[2], 255); ++v) {
    bool found = false;
    for (int diff = 0; diff <= v; ++diff) {  // S does not fall as diff grows: past high[1] none pass
      const int s = (diff * tables.saturation[v] + (1 << (kHsvShift - 1))) >> kHsvShift;
      if (s > high[1]) break;
      if (s < low[1]) continue;
      if (!found) lowest[v] = static_cast<uint8_t>(diff);
      highest[v] = static_cast<uint8_t>(diff);
      found = true;
    }
  }
  // per V one entry: the lowest passing max - min (low half), and how many above it pass; and the
  // bounds over every V (when none pass, they let only white through to the table, which refuses it)
  std::array<uint32_t, 256> passing;
  uint8_t most_spread = 0, least_value = 255;
  for (int v = 0; v < 256; ++v) {
    const bool some = lowest[v] <= highest[v];
    passing[v] = some ? lowest[v] | static_cast<uint32_t>(highest[v] - lowest[v]) << 16
                      : 0xffffu;  // none: max - min never reaches 65535
    if (!some) continue;
    most_spread = std::max(most_spread, highest[v]);
    least_value = std::min(least_value, static_cast<uint8_t>(v));
  }
  mask.create(rgb.size(), CV_8U);
  if (test_blue) {
    neutral.create(rgb.size(), CV_8U);
  } else {
    neutral.release();
  }
  const int cols = rgb.cols;
  std::vector<uint8_t> value_row(cols), spread_row(cols);
  for (int y = 0; y < rgb.rows; ++y) {
    channels.next(y);
    const uint8_t *__restrict r = channels.channel(0), *__restrict g = channels.channel(1), *__restrict b = channels.channel(2);
    uint8_t* __restrict out = mask.ptr<uint8_t>(y);
    if (test_blue) blueTest(r, b, cols, max_blue_excess, neutral.ptr<uint8_t>(y));
    if (!any_hue) {
      for (int x = 0; x < cols; ++x) {
        // cv::COLOR_RGB2HSV for 8 bits, step by step (its fixed-point tables and rounding)
        const int red = r[x], green = g[x], blue = b[x];
        const int v = std::max(red, std::max(green, blue));
        const int diff = v - std::min(red, std::min(green, blue));
        const int s = (diff * tables.saturation[v] + (1 << (kHsvShift - 1))) >> kHsvShift;
        int h;
        if (v == red) {
          h = green - blue;
        } else if (v == green) {
          h = blue - red + 2 * diff;
        } else {
          h = red - green + 4 * diff;
        }
        h = (h * tables.hue[diff] + (1 << (kHsvShift - 1))) >> kHsvShift;
        if (h < 0) h += 180;
        out[x] = low[0] <= h && h <= high[0] && low[1] <= s && s <= high[1] && low[2] <= v && v <= high[2] ? 255 : 0;
      }
      continue;
    }
    // V and max - min for the row (vectorised), then the test by V (a lookup a pixel)
    uint8_t *__restrict value = value_row.data(), *__restrict spread = spread_row.data();
    for (int x = 0; x < cols; ++x) {
      const uint8_t v = std::max(r[x], std::max(g[x], b[x]));
      value[x] = v;
      spread[x] = static_cast<uint8_t>(v - std::min(r[x], std::min(g[x], b[x])));
    }
    testByValue(value, spread, cols, passing, most_spread, least_value, out);
  }
}

void labChannel(const cv::Mat& rgb, int presmooth, int channel, const cv::Mat& ignore, cv::Mat& plane,
                std::vector<int>& histogram, std::vector<int>& lightness_histogram) {
  requireRgb(rgb, "labChannel");
  if (channel < 0 || channel > 2) throw std::invalid_argument("labChannel: the channel is 0, 1 or 2");
  if (!ignore.empty() && (ignore.type() != CV_8U || ignore.size() != rgb.size()))
    throw std::invalid_argument("labChannel: expected the pixels to ignore as a uint8 mask of the image's size");
  const bool smooth = presmooth > 1;
  const int window = smooth ? presmooth * presmooth : 1;
  if (smooth && window > kSmallBoxMax) throw std::invalid_argument("labChannel: presmooth is at most 16 px");
  const std::vector<uint16_t>& table = labTable(channel);
  std::unique_ptr<SmallBoxSum> sums;
  if (smooth) sums = std::make_unique<SmallBoxSum>(rgb, presmooth);
  const MeanDivisor divisor(window);
  const std::vector<uint8_t> mean = divisor.exact ? std::vector<uint8_t>() : meanTable(window);
  plane.create(rgb.size(), CV_8U);
  // four partial histograms a channel: the sky's run of one level would otherwise wait on each
  // increment of the same counter
  std::vector<int> partial(4 * 256, 0), partial_lightness(4 * 256, 0);
  const int cols = rgb.cols;
  // the row's (mean) levels side by side, and one byte more: each pixel's colour is read as four bytes
  std::vector<uint8_t> levels(3 * static_cast<size_t>(cols) + 1);
  for (int y = 0; y < rgb.rows; ++y) {
    if (smooth) {
      const uint16_t* summed = sums->next();
      if (divisor.exact) {
        meansOf(summed, 3 * cols, divisor, levels.data());  // SIMD (looked up, labChannel took 15 % longer)
      } else {
        for (int i = 0; i < 3 * cols; ++i) levels[i] = mean[summed[i]];
      }
    } else {
      std::copy(rgb.ptr<uint8_t>(y), rgb.ptr<uint8_t>(y) + 3 * cols, levels.begin());
    }
    const uint8_t* ignored = ignore.empty() ? nullptr : ignore.ptr<uint8_t>(y);
    if (ignored == nullptr) {
      lookUpRow<false>(levels.data(), cols, table.data(), nullptr, plane.ptr<uint8_t>(y), partial.data(),
                       partial_lightness.data());
    } else {
      lookUpRow<true>(levels.data(), cols, table.data(), ignored, plane.ptr<uint8_t>(y), partial.data(),
                      partial_lightness.data());
    }
  }
  histogram = foldPartials(partial);
  lightness_histogram = foldPartials(partial_lightness);
}

cv::Mat smoothPixels(const cv::Mat& rgb, int size, double max_step) {
  requireRgb(rgb, "smoothPixels");
  requireSize(size, "smoothPixels");
  if (size > kSmallBoxMax) throw std::invalid_argument("smoothPixels: the window is at most 257 px");
  const int rows = rgb.rows, cols = rgb.cols, before = size / 2;
  cv::Mat gray;
  cv::cvtColor(rgb, gray, cv::COLOR_RGB2GRAY);  // OpenCV's own (SIMD): 3 x faster than a plain loop
  // The absolute step to the previous neighbour in each direction (0 where there is none), summed
  // over `size` pixels along that direction, the windows centred and the steps' image reflected at
  // its borders (BORDER_REFLECT_101, as cv::blur and cv::filter2D would). One output row at a time:
  // along the row the window's steps are added up; down the column and the diagonals each row's
  // sums are the last row's (a column over on the diagonals) with the step entering the window
  // added and the one leaving it taken off, the step rows made as they are needed. Whole images of
  // steps and sums, padded copies and four passes over them were memory traffic, not arithmetic.
  const cv::Point directions[] = {{1, 0}, {0, 1}, {1, 1}, {-1, 1}};  // (dx, dy): row, column, diagonals
  auto reflect = [](int p, int length) { return cv::borderInterpolate(p, length, cv::BORDER_REFLECT_101); };
  std::vector<int> padded_column(cols + size - 1);
  for (int px = 0; px < cols + size - 1; ++px) padded_column[px] = reflect(px - before, cols);
  // the step of direction d at image pixel (y, x)
  auto step = [&](const cv::Point& d, int y, int x) -> int {
    const int y0 = y - d.y, x0 = x - d.x;
    if (y0 < 0 || x0 < 0 || x0 >= cols) return 0;
    return std::abs(gray.at<uint8_t>(y, x) - gray.at<uint8_t>(y0, x0));
  };
  // the steps of image row y (reflected into the image) along the padded columns
  std::vector<uint8_t> step_row(cols), padded_row(cols + size - 1);
  auto paddedSteps = [&](const cv::Point& d, int padded_y, std::vector<uint8_t>& out) {
    const int y = reflect(padded_y - before, rows), y0 = y - d.y;
    const uint8_t* __restrict here = gray.ptr<uint8_t>(y);
    uint8_t* __restrict steps = step_row.data();
    std::fill(step_row.begin(), step_row.end(), 0);
    if (y0 >= 0) {
      const uint8_t* __restrict previous = gray.ptr<uint8_t>(y0);
      const int x0 = std::max(d.x, 0), x1 = cols + std::min(d.x, 0);
      for (int x = x0; x < x1; ++x) steps[x] = static_cast<uint8_t>(std::abs(here[x] - previous[x - d.x]));
    }
    std::copy(step_row.begin(), step_row.end(), out.begin() + before);
    for (int px = 0; px < before; ++px) out[px] = step_row[padded_column[px]];  // the reflected borders
    for (int px = before + cols; px < cols + size - 1; ++px) out[px] = step_row[padded_column[px]];
  };
  // the window of output (y, x) in direction d: padded pixels (y + i, x + column(i)), i < size
  auto windowColumn = [&](const cv::Point& d, int i) { return d.x == 0 ? before : (d.x == 1 ? i : size - 1 - i); };
  auto windowSum = [&](const cv::Point& d, int y, int x) {
    int sum = 0;
    for (int i = 0; i < size; ++i)
      sum += step(d, reflect(y + i - before, rows), padded_column[x + windowColumn(d, i)]);
    return static_cast<uint16_t>(sum);
  };
  std::vector<std::vector<uint16_t>> sums(4, std::vector<uint16_t>(cols, 0));
  std::vector<uint16_t> previous(cols);
  std::vector<uint8_t> entering(cols + size - 1), leaving(cols + size - 1);
  const int largest = largestSmoothSum(size, max_step);
  cv::Mat smooth(rows, cols, CV_8U);
  for (int y = 0; y < rows; ++y) {
    for (int k = 0; k < 4; ++k) {
      const cv::Point& d = directions[k];
      std::vector<uint16_t>& sum = sums[k];
      if (d.y == 0) {  // along the row
        paddedSteps(d, y + before, padded_row);
        uint16_t* __restrict total = sum.data();
        std::fill(sum.begin(), sum.end(), 0);
        for (int i = 0; i < size; ++i) {
          const uint8_t* __restrict in = padded_row.data() + i;
          for (int x = 0; x < cols; ++x) total[x] += in[x];
        }
        continue;
      }
      if (y == 0) {
        for (int x = 0; x < cols; ++x) sum[x] = windowSum(d, 0, x);
        continue;
      }
      std::swap(sum, previous);
      paddedSteps(d, y + size - 1, entering);  // i = size - 1 of output row y
      paddedSteps(d, y - 1, leaving);          // i = 0 of output row y - 1
      uint16_t* __restrict now = sum.data();
      const uint16_t* __restrict last = previous.data();
      const uint8_t *__restrict in = entering.data(), *__restrict out = leaving.data();
      if (d.x == 0) {
        for (int x = 0; x < cols; ++x) now[x] = static_cast<uint16_t>(last[x] + in[x + before] - out[x + before]);
      } else if (d.x == 1) {  // S(y, x) = S(y - 1, x - 1) + P(y + size - 1, x + size - 1) - P(y - 1, x - 1)
        for (int x = 1; x < cols; ++x) now[x] = static_cast<uint16_t>(last[x - 1] + in[x + size - 1] - out[x - 1]);
        now[0] = windowSum(d, y, 0);
      } else {  // S(y, x) = S(y - 1, x + 1) + P(y + size - 1, x) - P(y - 1, x + size)
        for (int x = 0; x + 1 < cols; ++x) now[x] = static_cast<uint16_t>(last[x + 1] + in[x] - out[x + size]);
        now[cols - 1] = windowSum(d, y, cols - 1);
      }
    }
    // raw pointers: through the vectors, every uint8_t store might move their data (aliasing), and
    // the loops were not vectorised
    uint8_t* __restrict out = smooth.ptr<uint8_t>(y);
    const uint16_t *__restrict s0 = sums[0].data(), *__restrict s1 = sums[1].data();
    const uint16_t *__restrict s2 = sums[2].data(), *__restrict s3 = sums[3].data();
    for (int x = 0; x < cols; ++x) {
      const int smallest = std::min(std::min(s0[x], s1[x]), std::min(s2[x], s3[x]));
      out[x] = static_cast<uint8_t>(-static_cast<int>(smallest <= largest));
    }
  }
  return smooth;
}

cv::Mat smoothPixelsWhere(const cv::Mat& rgb, const cv::Mat& where, int size, double max_step) {
  requireRgb(rgb, "smoothPixelsWhere");
  requireSize(size, "smoothPixelsWhere");
  if (where.type() != CV_8U || where.size() != rgb.size())
    throw std::invalid_argument("smoothPixelsWhere: expected a uint8 mask of the image's size");
  if (size > kSmallBoxMax) throw std::invalid_argument("smoothPixelsWhere: the window is at most 257 px");
  const int rows = rgb.rows, cols = rgb.cols, before = size / 2, after = size - 1 - before;
  const int largest = largestSmoothSum(size, max_step);
  cv::Mat smooth(rows, cols, CV_8U, cv::Scalar(0));
  if (largest < 0) return smooth;
  cv::Mat gray;
  cv::cvtColor(rgb, gray, cv::COLOR_RGB2GRAY);
  // Window i of direction k at (y, x) is image pixel (y + window_y[k] (i - before), x + window_x[k]
  // (i - before)) (the anti-diagonal's x runs backwards: x + (size - 1 - i) - before), the step there
  // the absolute difference to its neighbour (-step_y[k], -step_x[k]) away, as smoothPixels sums them.
  const int step_y[] = {0, 1, 1, 1}, step_x[] = {1, 0, 1, -1};
  const int window_y[] = {0, 1, 1, 1}, window_x[] = {1, 0, 1, -1};
  auto reflect = [](int p, int length) { return cv::borderInterpolate(p, length, cv::BORDER_REFLECT_101); };
  // a step where the window may leave the image: both coordinates reflected, no step without a neighbour
  auto borderStep = [&](int k, int y, int x) -> int {
    y = reflect(y, rows);
    x = reflect(x, cols);
    const int y0 = y - step_y[k], x0 = x - step_x[k];
    if (y0 < 0 || x0 < 0 || x0 >= cols) return 0;
    return std::abs(gray.at<uint8_t>(y, x) - gray.at<uint8_t>(y0, x0));
  };
  // inside the image, window i of direction k is the pixel at offset window[k][i] from (y, x), its
  // neighbour neighbour[k] further on
  const ptrdiff_t stride = static_cast<ptrdiff_t>(gray.step[0]);
  std::vector<ptrdiff_t> window(4 * static_cast<size_t>(size));
  ptrdiff_t neighbour[4];
  for (int k = 0; k < 4; ++k) {
    neighbour[k] = -step_y[k] * stride - step_x[k];
    for (int i = 0; i < size; ++i) {
      const int o = i - before;
      window[k * size + i] = window_y[k] * o * stride + (window_x[k] >= 0 ? window_x[k] * o : after - i);
    }
  }
  auto isSmooth = [&](int y, int x, bool inner) {
    for (int k = 0; k < 4; ++k) {
      int sum = 0;
      if (inner) {
        const uint8_t* here = gray.ptr<uint8_t>(y) + x;
        const ptrdiff_t* offsets = window.data() + k * size;
        const ptrdiff_t back = neighbour[k];
        for (int i = 0; i < size; ++i) sum += std::abs(here[offsets[i]] - here[offsets[i] + back]);
      } else {
        for (int i = 0; i < size; ++i) {
          const int o = i - before;
          sum += borderStep(k, y + window_y[k] * o, window_x[k] >= 0 ? x + window_x[k] * o : x + after - i);
        }
      }
      if (sum <= largest) return true;
    }
    return false;
  };
#if defined(__SSE2__)
  // Inside the image, 16 pixels of a row at a time where enough of them are wanted: each direction's
  // sums for all 16 at once (SSE2: absolute differences of bytes, added up in 16 bits), the smallest
  // kept. On textured ground (gravel near the camera: a fifth of a frame) every direction is summed
  // and the early exit of the pixel-by-pixel test saved little.
  constexpr int kBlock = 16, kDenseBlock = 3;  // at least this many wanted: cheaper as a block (callgrind: 3 < 5 < 1 pixel at a time)
  const __m128i zero = _mm_setzero_si128(), limit = _mm_set1_epi16(static_cast<int16_t>(largest));  // <= 128 x 255 where blocks are used
  auto blockSmooth = [&](int y, int x0, const uint8_t* wanted, uint8_t* out) {
    const uint8_t* here = gray.ptr<uint8_t>(y) + x0;
    __m128i best_low = zero, best_high = zero;  // (set by the first direction)
    for (int k = 0; k < 4; ++k) {
      __m128i low = zero, high = zero;
      for (int i = 0; i < size; ++i) {
        const uint8_t* a = here + window[k * size + i];
        const __m128i p = _mm_loadu_si128(reinterpret_cast<const __m128i*>(a));
        const __m128i q = _mm_loadu_si128(reinterpret_cast<const __m128i*>(a + neighbour[k]));
        const __m128i step = _mm_or_si128(_mm_subs_epu8(p, q), _mm_subs_epu8(q, p));
        low = _mm_add_epi16(low, _mm_unpacklo_epi8(step, zero));
        high = _mm_add_epi16(high, _mm_unpackhi_epi8(step, zero));
      }
      // unsigned 16-bit minimum from SSE2's signed one: the sums stay under 32768 (size <= 128)
      best_low = k == 0 ? low : _mm_min_epi16(best_low, low);
      best_high = k == 0 ? high : _mm_min_epi16(best_high, high);
    }
    // smooth: best <= largest, i.e. not best > largest; then only where wanted
    const __m128i rough = _mm_packs_epi16(_mm_cmpgt_epi16(best_low, limit), _mm_cmpgt_epi16(best_high, limit));
    const __m128i want = _mm_loadu_si128(reinterpret_cast<const __m128i*>(wanted));
    const __m128i wanted_mask = _mm_xor_si128(_mm_cmpeq_epi8(want, zero), _mm_set1_epi8(-1));
    _mm_storeu_si128(reinterpret_cast<__m128i*>(out), _mm_andnot_si128(rough, wanted_mask));
  };
  auto wantedIn = [&](const uint8_t* wanted) {
    const __m128i want = _mm_loadu_si128(reinterpret_cast<const __m128i*>(wanted));
    return __builtin_popcount(~_mm_movemask_epi8(_mm_cmpeq_epi8(want, zero)) & 0xffff);
  };
  const bool blocks = size <= 128;
#endif
  for (int y = 0; y < rows; ++y) {
    const uint8_t* wanted = where.ptr<uint8_t>(y);
    uint8_t* out = smooth.ptr<uint8_t>(y);
    // windows and their steps' neighbours inside the image: no reflection, no bounds
    const bool inner_row = y - before - 1 >= 0 && y + after < rows;
    const int inner_from = inner_row ? before + 1 : cols, inner_to = inner_row ? cols - after - 1 : cols;
    for (int x = nextSet(wanted, 0, cols); x < cols; x = nextSet(wanted, x + 1, cols)) {
#if defined(__SSE2__)
      if (blocks && x >= inner_from && x + kBlock <= inner_to && wantedIn(wanted + x) >= kDenseBlock) {
        blockSmooth(y, x, wanted + x, out + x);
        x += kBlock - 1;
        continue;
      }
#endif
      const bool inner = x >= inner_from && x < inner_to;
      out[x] = isSmooth(y, x, inner) ? 255 : 0;
    }
  }
  return smooth;
}

cv::Mat removeSpeckle(const cv::Mat& mask, const cv::Mat& core, int size, int min_level, bool grow) {
  if (mask.type() != CV_8U || core.type() != CV_8U || mask.size() != core.size())
    throw std::invalid_argument("removeSpeckle: expected two uint8 masks of one size");
  requireSize(size, "removeSpeckle");
  const int rows = mask.rows, cols = mask.cols, window = size * size;
  if (window > kSmallBoxMax) throw std::invalid_argument("removeSpeckle: the window is at most 16 px");
  SmallBoxSum sums(core, size);
  // a window is solid when its rounded mean reaches min_level: roundedMean(sum) >= L exactly when
  // 2 sum + n >= 2 n L, so one comparison of the sum a pixel, without a lookup
  const int min_sum = min_level <= 0 ? 0 : (window * (2 * min_level - 1) + 1) / 2;
  cv::Mat solid(rows, cols, CV_8U);
  for (int y = 0; y < rows; ++y) {
    const uint16_t* summed = sums.next();
    uint8_t* out = solid.ptr<uint8_t>(y);
    int x = 0;
#if defined(__SSE2__)
    // 16 at a time (GCC left the comparison of 16-bit sums into bytes scalar): sum >= min_sum is
    // sum > min_sum - 1, unsigned, which SSE2's signed comparison gives with both sides' top bit flipped
    const __m128i flip = _mm_set1_epi16(static_cast<int16_t>(0x8000));
    const __m128i below = _mm_set1_epi16(static_cast<int16_t>((min_sum - 1) ^ 0x8000));
    for (; min_sum > 0 && x + 16 <= cols; x += 16) {
      const __m128i low = _mm_xor_si128(_mm_loadu_si128(reinterpret_cast<const __m128i*>(summed + x)), flip);
      const __m128i high = _mm_xor_si128(_mm_loadu_si128(reinterpret_cast<const __m128i*>(summed + x + 8)), flip);
      _mm_storeu_si128(reinterpret_cast<__m128i*>(out + x),
                       _mm_packs_epi16(_mm_cmpgt_epi16(low, below), _mm_cmpgt_epi16(high, below)));
    }
#endif
    for (; x < cols; ++x) out[x] = static_cast<uint8_t>(-static_cast<int>(summed[x] >= min_sum));
  }
  // every part of the core connected to a solid window's core: a flood over the core from its pixels
  // next to a solid one (what cv::connectedComponents and a label lookup gave, without labelling the
  // whole image; seeding only the flood's first ring, not every solid pixel, halved the filter's time)
  std::vector<cv::Point> frontier;
  for (int y = 0; grow && y < rows; ++y) {
    const uint8_t* in_core = core.ptr<uint8_t>(y);
    uint8_t* out = solid.ptr<uint8_t>(y);
    for (int x = 0; x < cols; ++x) {
      // eight pixels at a time past those with no core pixel outside the solid windows (most of them)
      while (x + 8 <= cols) {
        uint64_t core_word, solid_word;
        std::memcpy(&core_word, in_core + x, 8);
        std::memcpy(&solid_word, out + x, 8);
        if ((core_word & ~solid_word) != 0) break;
        x += 8;
      }
      if (x >= cols) break;
      if (!in_core[x] || out[x]) continue;
      bool next_to_solid = false;
      for (int ny = std::max(0, y - 1); ny <= std::min(rows - 1, y + 1) && !next_to_solid; ++ny) {
        const uint8_t* core_row = core.ptr<uint8_t>(ny);
        const uint8_t* solid_row = solid.ptr<uint8_t>(ny);
        for (int nx = std::max(0, x - 1); nx <= std::min(cols - 1, x + 1); ++nx) {
          if (core_row[nx] && solid_row[nx]) {
            next_to_solid = true;
            break;
          }
        }
      }
      if (!next_to_solid) continue;
      out[x] = 255;
      frontier.emplace_back(x, y);
    }
  }
  // the flood a run at a time: a seed's run along its row taken whole, the rows above and below
  // scanned over it (one pixel wider each side: 8-connected) for one seed a run (a seed a pixel with
  // its eight neighbours tested was a third of the filter's instructions)
  auto unreached = [&](int y, int x) { return core.ptr<uint8_t>(y)[x] && !solid.ptr<uint8_t>(y)[x]; };
  while (!frontier.empty()) {
    const cv::Point p = frontier.back();
    frontier.pop_back();
    uint8_t* out = solid.ptr<uint8_t>(p.y);
    int left = p.x, right = p.x;
    while (left > 0 && unreached(p.y, left - 1)) out[--left] = 255;
    while (right + 1 < cols && unreached(p.y, right + 1)) out[++right] = 255;
    for (const int y : {p.y - 1, p.y + 1}) {
      if (y < 0 || y >= rows) continue;
      const int end = std::min(cols - 1, right + 1);
      for (int x = std::max(0, left - 1); x <= end; ++x) {
        if (!unreached(y, x)) continue;
        solid.ptr<uint8_t>(y)[x] = 255;
        frontier.emplace_back(x, y);
        while (x + 1 <= end && unreached(y, x + 1)) ++x;  // the rest of this run: the seed's own walk takes it
      }
    }
  }
  cv::Mat keep;
  cv::dilate(solid, keep, cv::Mat::ones(size, size, CV_8U));
  cv::Mat kept;
  cv::bitwise_and(mask, keep, kept);
  return kept;
}

std::vector<int> channelHistogram(const cv::Mat& image, int channel) {
  if (image.type() != CV_8UC3) throw std::invalid_argument("channelHistogram: expected an H x W x 3 uint8 image");
  if (channel < 0 || channel > 2) throw std::invalid_argument("channelHistogram: the channel is 0, 1 or 2");
  // four partial histograms: consecutive pixels of one level would otherwise wait on each other's
  // increment of the same counter
  std::vector<int> partial(4 * 256, 0);
  for (int y = 0; y < image.rows; ++y) {
    const uint8_t* row = image.ptr<uint8_t>(y) + channel;
    int x = 0;
    for (; x + 4 <= image.cols; x += 4) {
      ++partial[row[3 * x]];
      ++partial[256 + row[3 * x + 3]];
      ++partial[512 + row[3 * x + 6]];
      ++partial[768 + row[3 * x + 9]];
    }
    for (; x < image.cols; ++x) ++partial[row[3 * x]];
  }
  return foldPartials(partial);
}

cv::Mat removeClippedGlow(const cv::Mat& rgb, const cv::Mat& mask, int max_excess, double min_fraction,
                          int cast_reference, double split_max_green_share) {
  requireRgb(rgb, "removeClippedGlow");
  if (mask.type() != CV_8U || mask.size() != rgb.size())
    throw std::invalid_argument("removeClippedGlow: expected a uint8 mask of the image's size");
  // glow: blue clipped, and blue - red (saturated at 0) above the bound
  auto glow = [](const uint8_t* pixel, int bound) {
    const int red = pixel[0], blue = pixel[2];
    return (blue >= kClipped) & (std::max(blue - red, 0) > bound);
  };
  // whether the glow with this bound is too much of the mask (in most frames it is not): counted over
  // the mask's set pixels only
  auto fires = [&](int bound) {
    long glowing = 0, masked = 0;
    forEachSet(mask, [&](int y, int x) {
      glowing += glow(rgb.ptr<uint8_t>(y) + 3 * x, bound);
      ++masked;
    });
    return glowing > min_fraction * std::max(1L, masked);
  };
  cv::Mat kept = mask.clone();
  if (!fires(max_excess)) return kept;
  int bound = max_excess;
  if (cast_reference < 255) {
    // the light's cast: the median blue - red of the mask's pixels clipped in no channel (the turbine's
    // shade); a bluer one than `cast_reference` raises the bound by as much, or a white turbine clipped
    // in blue under a cool white balance (blue - red 35 where the glow's is 120) is taken for glow
    std::vector<long> excess(511, 0);
    long unclipped = 0;
    forEachSet(mask, [&](int y, int x) {
      const uint8_t* pixel = rgb.ptr<uint8_t>(y) + 3 * x;
      const int red = pixel[0], green = pixel[1], blue = pixel[2];
      if (std::max(red, std::max(green, blue)) >= kClipped) return;
      ++excess[blue - red + 255];
      ++unclipped;
    });
    if (unclipped > 0) {
      long seen = 0;
      int median = 0;
      while (seen + excess[median] <= (unclipped - 1) / 2) seen += excess[median++];
      const int cast = median - 255;
      if (cast > cast_reference) {
        bound += cast - cast_reference;
        if (!fires(bound)) return kept;
      }
    }
  }
  if (split_max_green_share > 0.0 && splitClippedByHue(rgb, kept, split_max_green_share)) return kept;
  for (int y = 0; y < rgb.rows; ++y) {
    const uint8_t* in = rgb.ptr<uint8_t>(y);
    uint8_t* out = kept.ptr<uint8_t>(y);
    for (int x = 0; x < rgb.cols; ++x) {
      if (out[x] && glow(in + 3 * x, bound)) out[x] = 0;
    }
  }
  return kept;
}

cv::Mat removeSmallComponents(const cv::Mat& mask, int min_area) {
  if (mask.type() != CV_8U) throw std::invalid_argument("removeSmallComponents: expected a uint8 mask");
  cv::Mat kept = mask.clone();
  if (min_area <= 1 || mask.empty()) return kept;
  const int rows = mask.rows, cols = mask.cols;
  // Run by run: each row's runs of set pixels, joined (union-find) with the previous row's runs they
  // touch at a side or a corner (8-connected: [a0, a1] and [b0, b1] overlap once widened by one), a
  // piece's area the sum of its runs' lengths. A flood per piece visited every pixel's neighbours:
  // a tenth of an outdoor detection.
  struct Run {
    int y, x0, x1;  // inclusive
  };
  std::vector<Run> runs;
  std::vector<int> parent;
  auto root = [&parent](int k) {
    while (parent[k] != k) k = parent[k] = parent[parent[k]];
    return k;
  };
  size_t previous_begin = 0, previous_end = 0;
  for (int y = 0; y < rows; ++y) {
    const uint8_t* in = mask.ptr<uint8_t>(y);
    const size_t row_begin = runs.size();
    size_t other = previous_begin;  // the previous row's runs, swept once
    for (int x = nextSet(in, 0, cols); x < cols; x = nextSet(in, x, cols)) {
      const int x0 = x;
      while (x < cols && in[x]) ++x;
      const int k = static_cast<int>(runs.size());
      runs.push_back({y, x0, x - 1});
      parent.push_back(k);
      // runs above ending before x0 - 1 touch neither this run nor the later ones
      while (other < previous_end && runs[other].x1 < x0 - 1) ++other;
      for (size_t j = other; j < previous_end && runs[j].x0 <= x; ++j) {  // x = this run's x1 + 1
        const int a = root(static_cast<int>(j)), b = root(k);
        if (a != b) parent[std::max(a, b)] = std::min(a, b);
      }
    }
    previous_begin = row_begin;
    previous_end = runs.size();
  }
  std::vector<int> area(runs.size(), 0);
  for (size_t k = 0; k < runs.size(); ++k) area[root(static_cast<int>(k))] += runs[k].x1 - runs[k].x0 + 1;
  for (size_t k = 0; k < runs.size(); ++k) {
    if (area[root(static_cast<int>(k))] >= min_area) continue;
    uint8_t* out = kept.ptr<uint8_t>(runs[k].y);
    std::fill(out + runs[k].x0, out + runs[k].x1 + 1, 0);
  }
  return kept;
}

void horizontalRuns(const cv::Mat& mask, int run, std::vector<int>& kept, std::vector<int>& runs) {
  if (mask.type() != CV_8U) throw std::invalid_argument("horizontalRuns: expected a uint8 mask");
  requireSize(run, "horizontalRuns");
  const int cols = mask.cols, before = run / 2, after = run - 1 - run / 2;
  kept.assign(mask.rows, 0);
  runs.assign(mask.rows, 0);
  // Run by run: a window [x - before, x + after] (clipped to the image: beyond it counts as set for
  // the erosion) lies within one run of set pixels, so the erosion of a run [a, b] is [a + before,
  // b - after] (from 0 or to the last column where the run touches the border), and the dilation
  // widens that by `after` and `before`. Opened runs stay apart (by b1 - a2 >= 2 - 1 pixels), so each
  // run of the mask gives at most one of the opening.
  for (int y = 0; y < mask.rows; ++y) {
    const uint8_t* in = mask.ptr<uint8_t>(y);
    int x = 0;
    while (x < cols) {
      x = nextSet(in, x, cols);
      if (x == cols) break;
      const int a = x;
      x = nextUnset(in, x, cols);
      const int b = x - 1;
      const int eroded_from = a == 0 ? 0 : a + before, eroded_to = b == cols - 1 ? cols - 1 : b - after;
      if (eroded_from > eroded_to) continue;
      const int from = std::max(0, eroded_from - after), to = std::min(cols - 1, eroded_to + before);
      kept[y] += to - from + 1;
      runs[y] += 1;
    }
  }
}

}  // namespace detection
}  // namespace wind_turbine_inspection
