// Whether two or three blade directions seen from the hub can be one three-bladed rotor's
// (rotor_shape.py explains the geometry: any view maps the blades' directions, 120 deg apart in the
// rotor plane, by one 2 x 2 linear map, whose singular values' ratio is the view's foreshortening).
//
// C++ because the blade selection (arm_classification.h) asks it of every pair and triple it
// weighs, a few dozen times a detection; rotor_shape.py calls this one too. Its arithmetic is the
// Python's it replaced, to the bit (test_arm_grouping.py).
//
// Knows nothing of ROS or Python.
#pragma once

#include <vector>

namespace wind_turbine_inspection {
namespace detection {

// The foreshortening of the most face-on view of a three-bladed rotor that shows blades in these
// directions (radians, any order): in (0, 1], 1 face on; 0 when no view does (three within a
// half-plane, two that coincide or are opposite, a direction that is not finite). Two or three
// directions; std::invalid_argument for other counts.
double rotorForeshortening(const std::vector<double>& angles);

// Whether a foreshortening is a rotor's within the bound on the view (0: any view).
inline bool shapeAllowed(double foreshortening, double min_foreshortening) {
  return foreshortening > 0.0 && foreshortening >= min_foreshortening;
}

}  // namespace detection
}  // namespace wind_turbine_inspection
