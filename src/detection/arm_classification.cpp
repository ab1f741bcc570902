#include "wind_turbine_inspection/detection/arm_classification.h"

#include "wind_turbine_inspection/detection/angles.h"
#include "wind_turbine_inspection/detection/python_hypot.h"
#include "wind_turbine_inspection/detection/rotor_shape.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>

namespace wind_turbine_inspection {
namespace detection {
namespace {

// a band through the hub (bandThroughTheHub): two arms this close to opposite, ...
constexpr double kBandOppositeRad = 4.0 * (kPi / 180.0);
constexpr double kBandWidthRatio = 1.4;  // ... as wide as each other within this ratio ...
constexpr double kBandThinness = 10.0;   // ... both at least this many times as long as they are wide
// an arm to the border whose outer part keeps this share of its width is no blade
constexpr double kBandOuterTaper = 0.85;
constexpr int kMaxRankedBlades = 8;  // the rotor is looked for among this many best-scoring blade arms

// a blade pointing at the camera: short, its root as wide as the spinner it grows from, but narrowing
// to a tip like any blade (a blob or the nacelle does not)
bool foreshortened(const Arm& arm, const ClassifyParameters& p) {
  return p.foreshortened_taper > 0 && arm.taper <= -p.foreshortened_taper &&
         arm.far_width <= p.max_width_ratio * arm.extent;
}

bool towerDirection(const Arm& arm, const ClassifyParameters& p) {
  return std::abs(wrapPi(arm.direction - kDown)) <= p.tower_max_tilt_rad;
}

// Whether arm k and an arm opposite it are one straight band of even width across the hub region:
// the smooth distant ground at the horizon, where it crosses the tower, reads as two long thin arms
// (random scenarios 20 and 39: the band was taken for a blade and the hub put 13-50 px low on it). A
// rotor's blades are never opposite (120 deg apart, and far more foreshortened than an inspection view
// is before two of them line up), and the tower widens away, unlike a band.
bool bandThroughTheHub(size_t k, const std::vector<Arm>& arms) {
  const Arm& arm = arms[k];
  for (size_t i = 0; i < arms.size(); ++i) {
    const Arm& other = arms[i];
    if (i == k || other.kind == ArmKind::kTower || other.extent <= 0 || other.root_width <= 0) continue;
    const bool opposite = std::abs(wrapPi(other.direction - arm.direction - kPi)) <= kBandOppositeRad;
    const double ratio = arm.root_width / other.root_width;
    const bool similar = 1.0 / kBandWidthRatio <= ratio && ratio <= kBandWidthRatio;
    const bool thin =
        std::min(arm.extent, other.extent) >= kBandThinness * std::max(arm.root_width, other.root_width);
    if (opposite && similar && thin) return true;
  }
  return false;
}

std::string offHubReason(double hub_offset) {
  char text[64];
  std::snprintf(text, sizeof text, "does not point at the hub (%.0f px off)", hub_offset);
  return text;
}

// Python's itertools.combinations order: the next k-subset of 0..n-1 after `index`, false after the last
bool nextCombination(std::vector<int>& index, int n) {
  const int k = static_cast<int>(index.size());
  int i = k - 1;
  while (i >= 0 && index[i] == n - k + i) --i;
  if (i < 0) return false;
  ++index[i];
  for (int j = i + 1; j < k; ++j) index[j] = index[j - 1] + 1;
  return true;
}

}  // namespace

const char* armKindName(ArmKind kind) {
  switch (kind) {
    case ArmKind::kBlade: return "blade";
    case ArmKind::kTower: return "tower";
    default: return "clutter";
  }
}

void classifyArms(std::vector<Arm>& arms, const ClassifyParameters& p) {
  std::vector<bool> end_on(arms.size(), false);  // blades accepted though wide for their length (end-on)
  for (size_t k = 0; k < arms.size(); ++k) {
    Arm& arm = arms[k];
    if (!arm.reason.empty()) {
      arm.kind = ArmKind::kClutter;
      continue;
    }
    const double near_end = std::max(0.0, arm.length - arm.extent);
    const double radial_limit =
        p.slack_px + p.radial_tolerance_px + p.radial_tolerance * (near_end + 0.5 * arm.extent);
    const bool too_wide = arm.root_width > p.max_width_ratio * arm.extent;
    if (p.reject_tower && arm.taper >= p.tower_min_widening && towerDirection(arm, p)) {
      arm.kind = ArmKind::kTower;
      arm.reason = "widens away from the hub";
    } else if (arm.hub_offset > radial_limit) {
      arm.reason = offHubReason(arm.hub_offset);
    } else if (arm.length < p.min_blade_length_px) {
      arm.reason = "too short";
    } else if (arm.taper > -p.min_taper) {
      arm.reason = "does not taper";
    } else if (arm.reaches_border && arm.outer_taper >= kBandOuterTaper) {
      // a band of even width running out of the image (the hazy horizon, a road): a blade cut by the
      // border still narrows all the way out
      arm.reason = "an even band to the image border";
    } else if (arm.fill < p.min_mask_fill) {
      arm.reason = "patchy along its axis";
    } else if (too_wide && !foreshortened(arm, p)) {
      arm.reason = "too wide for its length";
    } else {
      arm.kind = ArmKind::kBlade;
      end_on[k] = too_wide;
    }
  }
  for (size_t k = 0; k < arms.size(); ++k) {
    if (arms[k].kind == ArmKind::kBlade && bandThroughTheHub(k, arms)) {
      arms[k].kind = ArmKind::kClutter;
      arms[k].reason = "one band with the arm opposite (the horizon through the hub)";
    }
  }
  double longest = 0.0;
  for (const Arm& arm : arms)
    if (arm.kind == ArmKind::kBlade) longest = std::max(longest, arm.length);
  for (size_t k = 0; k < arms.size(); ++k) {
    Arm& arm = arms[k];
    if (arm.kind == ArmKind::kBlade && arm.length < p.min_relative_length * longest) {
      arm.kind = ArmKind::kClutter;
      arm.reason = "much shorter than the longest blade";
    } else if (end_on[k] && arm.length < p.foreshortened_min_relative * longest) {
      arm.kind = ArmKind::kClutter;
      arm.reason = "too wide for its length";
    }
  }
}

double tipAngle(const Arm& arm, const cv::Point2d& hub) {
  if (arm.has_tip) {
    const double du = arm.tip.x - hub.x, dv = arm.tip.y - hub.y;
    if (pythonHypot(du, dv) > 1e-6) return imageAngle(du, dv);
  }
  return arm.direction;
}

bool canBeOneRotor(const std::vector<double>& tip_angles, const SelectParameters& p) {
  if (!p.rotor_shape || p.n_blades != 3 || (tip_angles.size() != 2 && tip_angles.size() != 3)) return true;
  return shapeAllowed(rotorForeshortening(tip_angles), p.min_foreshortening);
}

std::vector<int> selectBlades(const std::vector<Arm>& arms, const cv::Point2d& hub, const SelectParameters& p) {
  std::vector<int> ranked;
  for (size_t k = 0; k < arms.size(); ++k)
    if (arms[k].kind == ArmKind::kBlade) ranked.push_back(static_cast<int>(k));
  std::vector<double> score(arms.size()), angle(arms.size());
  for (int k : ranked) {
    score[k] = arms[k].score();
    angle[k] = tipAngle(arms[k], hub);
  }
  std::stable_sort(ranked.begin(), ranked.end(), [&](int a, int b) { return -score[a] < -score[b]; });
  auto apart = [&](int k, const int* others, size_t count) {
    for (size_t i = 0; i < count; ++i)
      if (!(std::abs(wrapPi(angle[k] - angle[others[i]])) >= p.min_separation_rad)) return false;
    return true;
  };
  auto anglesOf = [&](const std::vector<int>& some) {
    std::vector<double> out;
    for (int k : some) out.push_back(angle[k]);
    return out;
  };
  std::vector<int> chosen;
  for (int k : ranked) {
    if (static_cast<int>(chosen.size()) >= p.n_blades) break;
    if (apart(k, chosen.data(), chosen.size())) chosen.push_back(k);
  }
  if (canBeOneRotor(anglesOf(chosen), p)) return chosen;
  // here the test is on, for a three-bladed rotor, and `chosen` holds two or three blades
  const int pool = std::min(static_cast<int>(ranked.size()), kMaxRankedBlades);
  for (int size = static_cast<int>(chosen.size()); size > 1; --size) {
    if (size > pool) continue;
    std::vector<int> best, index(size), some(size);
    double best_value = 0.0;
    std::iota(index.begin(), index.end(), 0);
    do {
      for (int i = 0; i < size; ++i) some[i] = ranked[index[i]];
      bool all_apart = true;
      for (int i = 1; i < size && all_apart; ++i) all_apart = apart(some[i], some.data(), i);
      if (!all_apart) continue;
      const double shape = rotorForeshortening(anglesOf(some));
      if (!shapeAllowed(shape, p.min_foreshortening)) continue;
      double value = 0.0;
      for (int k : some) value += score[k];
      if (p.min_foreshortening > 0.0) value *= shape;  // views about face on: the more face on, the likelier
      if (value > best_value) {
        best = some;
        best_value = value;
      }
    } while (nextCombination(index, pool));
    if (!best.empty()) return best;
  }
  chosen.resize(std::min<size_t>(chosen.size(), 1));
  return chosen;
}

}  // namespace detection
}  // namespace wind_turbine_inspection
