// Angles as the detector's Python code computes them (numpy's float remainder takes the divisor's
// sign), so that the C++ passes wrap exactly as grouping.py's wrap_pi and image_angle.
#pragma once

#include <cmath>

namespace wind_turbine_inspection {
namespace detection {

constexpr double kPi = 3.14159265358979323846;
constexpr double kTwoPi = 2.0 * kPi;
constexpr double kDown = 1.5 * kPi;  // our angle of straight down in the image (v grows)

// numpy's float remainder: the sign of the divisor
inline double floatRemainder(double a, double b) {
  double r = std::fmod(a, b);
  if (r != 0.0 && ((r < 0.0) != (b < 0.0))) r += b;
  return r;
}

// grouping.wrap_pi: an angle difference in [-pi, pi)
inline double wrapPi(double angle) { return floatRemainder(angle + kPi, kTwoPi) - kPi; }

// grouping.image_angle: counter-clockwise from +u with v down, in [0, 2 pi)
inline double imageAngle(double du, double dv) { return floatRemainder(std::atan2(-dv, du), kTwoPi); }

}  // namespace detection
}  // namespace wind_turbine_inspection
