// Which arms round a hub are blades: blade, tower or clutter by their measurements, then the blades
// that can be one rotor (grouping.py explains each test: what a blade, the tower, a band of horizon
// and clutter look like from the hub).
//
// They were Python over grouping.Arm objects: with the polar view's geometry, a fifth of a detection
// went to their interpreter overhead. The arithmetic is grouping.py's, step for step (Python's float
// remainder, its min and max, its sort's stability), so the same arms get the same kinds.
//
// Knows nothing of ROS or Python (the bindings are in arm_grouping_python.cpp).
#pragma once

#include "wind_turbine_inspection/detection/angles.h"
#include "wind_turbine_inspection/detection/arm_measurement.h"

#include <opencv2/core.hpp>

#include <string>
#include <vector>

namespace wind_turbine_inspection {
namespace detection {

enum class ArmKind { kClutter, kBlade, kTower };

const char* armKindName(ArmKind kind);  // "clutter", "blade", "tower": grouping.Arm's kinds

// An arm as the decisions see it (grouping.Arm): its measurement, its kind, its edge segments.
struct Arm : ArmMeasurement {
  ArmKind kind = ArmKind::kClutter;
  std::vector<int> segment_ids;
  double edge_length = 0.0;
  bool inferred = false;  // a blade not seen but inferred (hidden behind the tower: rotor_completion.h)

  double score() const { return length * (0.5 + fill) + 0.25 * edge_length; }
};

// Every length in the view's pixels (the caller scales the full-image parameters).
struct ClassifyParameters {
  double slack_px = 0.0;            // the radial test widened by the hub guess's uncertainty
  double radial_tolerance_px = 0.0; // a blade's root axis passes this close to the hub ...
  double radial_tolerance = 0.0;    // ... plus this share of its distance from the hub
  double min_blade_length_px = 0.0;
  double min_taper = 0.0;
  double min_mask_fill = 0.0;
  double max_width_ratio = 0.0;
  double foreshortened_taper = 0.0;
  double min_relative_length = 0.0;
  double foreshortened_min_relative = 0.0;
  bool reject_tower = true;
  double tower_min_widening = 0.0;
  double tower_max_tilt_rad = kPi;  // how far from straight down the tower may point (pi: any way)
};

// Sets each arm's kind and, for what is no blade, its reason (grouping.classify_arms). An arm that
// already has a reason is clutter; the kind an arm comes with stays when a test only gives a reason.
void classifyArms(std::vector<Arm>& arms, const ClassifyParameters& parameters);

struct SelectParameters {
  int n_blades = 3;
  double min_separation_rad = 0.0;  // between two blades' tip angles
  bool rotor_shape = true;          // the blades must be able to be one rotor (rotor_shape.h) ...
  double min_foreshortening = 0.0;  // ... seen at most this foreshortened (0: any view)
};

// The arm's angle seen from the hub: towards its tip, or its direction without one.
double tipAngle(const Arm& arm, const cv::Point2d& hub);

// Whether blades at these tip angles can be one rotor: always for other than two or three blades, other
// rotors than three-bladed ones and with the test off (grouping.can_be_one_rotor).
bool canBeOneRotor(const std::vector<double>& tip_angles, const SelectParameters& parameters);

// Indices of the blades kept, best first (grouping.select_blades): the best-scoring blade arms at
// least min_separation apart, if they can be one rotor; else the best-scoring three, or two, that can.
std::vector<int> selectBlades(const std::vector<Arm>& arms, const cv::Point2d& hub, const SelectParameters& parameters);

}  // namespace detection
}  // namespace wind_turbine_inspection
