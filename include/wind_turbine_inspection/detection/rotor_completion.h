// The rotor made of the hub search's candidates (detector.py explains each step): the best candidate's
// passes refined, the blades' tips followed out along the mask and their edges, a blade hidden by the
// tower inferred, and a rotor whose blades lie in separate pieces of the mask refused unless whole.
//
// It was the detector's Python after the search (kept as test/unit/rotor_completion_reference.py): per
// candidate a few dozen small numpy operations on the arms. The arithmetic is that Python's, with
// CPython's hypot (python_hypot.h), except the tips' reach along their edges: numpy took it as a matrix
// product (OpenBLAS, rounded as the CPU's kernel does), here it is the plain sum of products, which can
// differ in the last bits (blade lengths 1e-13 px apart).
//
// Knows nothing of ROS or Python (the bindings are in arm_grouping_python.cpp).
#pragma once

#include "wind_turbine_inspection/detection/arm_classification.h"
#include "wind_turbine_inspection/detection/arm_grouping.h"
#include "wind_turbine_inspection/detection/hub_search.h"
#include "wind_turbine_inspection/detection/line_geometry.h"

#include <opencv2/core.hpp>

#include <algorithm>
#include <optional>
#include <vector>

namespace wind_turbine_inspection {
namespace detection {

struct RotorParameters {
  double close_factor = 1.0;       // the mask closed round each candidate's hub, this x its blades' root width (0: not)
  bool trace_tip = true;           // the tips followed along the mask and the edges
  double max_tip_turn_rad = 0.0;   // ... unless that turns the hub-to-tip line further than this
  bool infer_hidden_blade = true;
  double tower_max_tilt_deg = 180.0;  // the tower's direction: below 90 deg, bounded (a level camera)
  SelectParameters select;         // which blade sets can be one rotor
  int min_blades_seen = 2;
};

// A blade hidden by the tower, merged with it or seen end-on beside it (grouping.hidden_blade): one blade
// missing and, in the widest gap the others leave, an arm that is no blade.
std::optional<Arm> hiddenBlade(const std::vector<Arm>& blades, const std::vector<Arm>& arms, const cv::Point2d& hub,
                               const RotorParameters& parameters);

// The tip walked along the mask from its measured tip (traceTip), kept unless it turns the hub-to-tip
// line by more than max_turn (grouping.trace_tip).
void followTip(const cv::Mat& mask, Arm& arm, const cv::Point2d& hub, double max_turn, double step_px = 2.0,
               int max_steps = 2000);

// The tip moved out to the farthest end of the blade's own edge segments along it, when that lies beyond
// it by at most 35 % (grouping.extend_tip_to_edges).
void extendTipToEdges(Arm& arm, const std::vector<SegmentPx>& segments, const cv::Point2d& hub);

// How many of the blades the mask holds in one piece (8-connected), each blade's piece being the one
// most of its centre line lies on (grouping.most_joined_blades).
int mostJoinedBlades(const cv::Mat& mask, const std::vector<Arm>& blades);

struct Rotor {
  cv::Mat mask;                  // the mask closed round the hub
  cv::Point2d hub;
  std::vector<Arm> blades;       // seen, best first, their tips followed
  std::optional<Arm> hidden;     // the one inferred
  std::vector<double> residuals; // of the seen blades' axes
  size_t bladeCount() const { return blades.size() + (hidden ? 1 : 0); }
};

// Which candidate's rotor wins: they are tried in order of support (the highest first, equals in their
// order); the first whose rotor accounts for n_blades blades (seen or inferred) is taken at once, else
// the one accounting for most (the earlier of equals). `evaluate(i)` makes candidate i's rotor, or none.
// The coarse pass can count as blades what the fine one rejects: where the hazy horizon band crossed
// the tower it saw four "blades" round a point on the tower, which kept two, while the guess at the
// true hub kept two and found the third behind the tower (Bebop 2 bench, random scenario 20,
// 2026-12-22: 75 px off before). Ranking ties by the blades' size and how well they meet instead moved
// more hubs the wrong way than the right one (60 scenarios: Bebop 2 hub p95 4.46 -> 5.20 px).
template <typename Evaluate>
std::optional<Rotor> chooseRotor(const std::vector<double>& supports, int n_blades, Evaluate&& evaluate) {
  std::vector<size_t> order(supports.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return -supports[a] < -supports[b]; });
  std::optional<Rotor> best;
  for (size_t i : order) {
    std::optional<Rotor> rotor = evaluate(i);
    if (!rotor) continue;
    if (!best || rotor->bladeCount() > best->bladeCount()) best = std::move(rotor);
    if (static_cast<int>(best->bladeCount()) >= n_blades) break;
  }
  return best;
}

// The candidates (hub_search.h) refined best-supported first (chooseRotor); the first whose passes account for every
// blade (seen or inferred), else the one accounting for most (a tie: the earlier). None when no
// candidate makes a rotor.
std::optional<Rotor> bestRotor(const cv::Mat& mask, const std::vector<HubCandidate>& candidates,
                               const std::vector<SegmentPx>& segments, const GroupingParameters& fine_pass,
                               const HubSearchParameters& search, const RotorParameters& parameters,
                               std::vector<TracedPass>* trace);

}  // namespace detection
}  // namespace wind_turbine_inspection
