#include "wind_turbine_inspection/detection/rotor_shape.h"

#include "wind_turbine_inspection/detection/angles.h"
#include "wind_turbine_inspection/detection/python_hypot.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace wind_turbine_inspection {
namespace detection {
namespace {

double cross(double px, double py, double qx, double qy) { return px * qy - py * qx; }

// two unit vectors 120 deg apart, squeezed by f across their bisector, are 2 atan(sqrt(3) f) apart,
// squeezed along it 2 atan(sqrt(3) / f): the least squeezing that gives the angle between them
double pairForeshortening(double a, double b) {
  const double between = std::abs(std::remainder(a - b, kTwoPi));
  const double half = std::tan(0.5 * between);
  if (!(0.0 < between && between < kPi) || half <= 0.0) return 0.0;
  return std::min(half / std::sqrt(3.0), std::sqrt(3.0) / half);
}

}  // namespace

double rotorForeshortening(const std::vector<double>& angles) {
  if (angles.size() != 2 && angles.size() != 3)
    throw std::invalid_argument("foreshortening: two or three blade directions, not " + std::to_string(angles.size()));
  for (double a : angles)
    if (!std::isfinite(a)) return 0.0;
  if (angles.size() == 2) return pairForeshortening(angles[0], angles[1]);
  std::vector<double> ordered;
  for (double a : angles) ordered.push_back(floatRemainder(a, kTwoPi));
  std::sort(ordered.begin(), ordered.end());
  double dx[3], dy[3];
  for (int i = 0; i < 3; ++i) {
    dx[i] = std::cos(ordered[i]);
    dy[i] = std::sin(ordered[i]);
  }
  // the weights making sum(w_i d_i) zero: each the 2-D cross product of the other two (an identity)
  const double w[3] = {cross(dx[1], dy[1], dx[2], dy[2]), cross(dx[2], dy[2], dx[0], dy[0]),
                       cross(dx[0], dy[0], dx[1], dy[1])};
  const bool positive = w[0] > 0.0 && w[1] > 0.0 && w[2] > 0.0;
  const bool negative = w[0] < 0.0 && w[1] < 0.0 && w[2] < 0.0;
  if (!positive && !negative) return 0.0;
  // M u_0 = w_0 d_0 and M u_1 = w_1 d_1 for the rotor's own directions u_0 = (1, 0), u_1 = (cos 120,
  // sin 120) (the sorted directions and the u_k turn the same way): M = [w_0 d_0, w_1 d_1] U^-1, U^-1
  // = [[1, -cos 120 / sin 120], [0, 1 / sin 120]] (numpy's inverse of U to the bit)
  const double c = std::cos(kTwoPi / 3.0), s = std::sin(kTwoPi / 3.0);
  const double inverse01 = -c / s, inverse11 = 1.0 / s;
  const double p = std::abs(w[0]), q = std::abs(w[1]);
  const double m00 = p * dx[0] * 1.0 + q * dx[1] * 0.0, m01 = p * dx[0] * inverse01 + q * dx[1] * inverse11;
  const double m10 = p * dy[0] * 1.0 + q * dy[1] * 0.0, m11 = p * dy[0] * inverse01 + q * dy[1] * inverse11;
  // singular values: half the difference and the sum of the lengths of the conformal and
  // anti-conformal parts (closed form, no cancellation)
  const double conformal = pythonHypot(m00 + m11, m10 - m01), anti = pythonHypot(m00 - m11, m01 + m10);
  const double smallest = 0.5 * std::abs(conformal - anti), largest = 0.5 * (conformal + anti);
  return largest > 0.0 ? smallest / largest : 0.0;
}

}  // namespace detection
}  // namespace wind_turbine_inspection
