// Python's math.hypot for two numbers, to the bit: CPython computes it its own way (correctly rounded),
// not as the C library's hypot, which differs from it in the last bit now and then. The C++ that
// replaced the detector's Python uses this where the Python had math.hypot, so that lengths and
// foreshortenings keep their bits (test_arm_grouping.py holds it to math.hypot).
//
// The method: scaled by a power of two so that the larger lies in [0.5, 1) (exact), each square split
// exactly into its rounded value and its error (fma), the squares summed from 1 with both errors
// carried, the square root taken, then corrected once by the exact residual of its square.
#pragma once

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <limits>

namespace wind_turbine_inspection {
namespace detection {

inline double pythonHypot(double x, double y) {
  x = std::abs(x);
  y = std::abs(y);
  const double largest = std::max(x, y);
  if (std::isinf(x) || std::isinf(y)) return std::numeric_limits<double>::infinity();
  if (std::isnan(x) || std::isnan(y)) return std::numeric_limits<double>::quiet_NaN();
  if (largest == 0.0) return 0.0;
  int exponent = 0;
  std::frexp(largest, &exponent);
  if (exponent < -1023) {  // subnormal (2^-exponent would overflow): CPython's plainer sum, relative to the larger
    double sum = 1.0, error = 0.0;
    for (double v : {x / largest, y / largest}) {
      const double before = sum;
      sum += v * v;
      error += (before - sum) + v * v;
    }
    return largest * std::sqrt(sum - 1.0 + error);
  }
  const double scale = std::ldexp(1.0, -exponent);
  double sum = 1.0, square_errors = 0.0, sum_errors = 0.0;
  auto add = [&](double value, double error) {  // value: |value| <= sum, so the sum's error is exact
    const double total = sum + value;
    sum_errors += (sum - total) + value;
    square_errors += error;
    sum = total;
  };
  for (double v : {x * scale, y * scale}) {
    const double square = v * v;
    add(square, std::fma(v, v, -square));
  }
  double root = std::sqrt(sum - 1.0 + (square_errors + sum_errors));
  const double minus_square = -root * root;
  add(minus_square, std::fma(-root, root, -minus_square));
  root += (sum - 1.0 + (square_errors + sum_errors)) / (2.0 * root);
  return root / scale;
}

}  // namespace detection
}  // namespace wind_turbine_inspection
