// The mean and median of a few values as numpy gives them (np.mean, np.median), for the C++ that
// replaced the detector's Python: the same bits, so the hubs and lengths derived from them keep theirs.
#pragma once

#include <algorithm>
#include <vector>

namespace wind_turbine_inspection {
namespace detection {

// np.mean of fewer than eight values: summed in order (numpy sums pairwise only from eight), then divided
inline double smallMean(const std::vector<double>& values) {
  double sum = 0.0;
  for (double v : values) sum += v;
  return sum / static_cast<double>(values.size());
}

// np.median: the middle value, or the mean of the two middle ones; values not empty (the two middle
// order statistics by selection, not a sort: the same values in a third of the time)
inline double median(std::vector<double> values) {
  const size_t n = values.size(), upper = n / 2;
  std::nth_element(values.begin(), values.begin() + static_cast<long>(upper), values.end());
  const double high = values[upper];
  const double low = n % 2 == 1 ? high : *std::max_element(values.begin(), values.begin() + static_cast<long>(upper));
  return 0.5 * (low + high);
}

}  // namespace detection
}  // namespace wind_turbine_inspection
