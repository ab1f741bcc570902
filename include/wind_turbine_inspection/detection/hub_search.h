// The hub found from the blades (detector.py explains the search): each first guess looked at once on
// the shrunk mask, and the best candidates refined by full-resolution passes, each pass's hub where
// its blades' axes meet, until it settles.
//
// It was the detector's Python round the C++ passes (arm_grouping.h): per pass a few dozen small numpy
// operations on the blades, a tenth of a detection. The arithmetic is that Python's (kept as
// test/unit/hub_search_reference.py), step for step: numpy's small means and medians summed in order,
// Python's max, so the hubs are the same to the bit.
//
// Knows nothing of ROS or Python (the bindings are in arm_grouping_python.cpp).
#pragma once

#include "wind_turbine_inspection/detection/arm_classification.h"
#include "wind_turbine_inspection/detection/arm_grouping.h"
#include "wind_turbine_inspection/detection/line_geometry.h"
#include "wind_turbine_inspection/detection/mask_morphology.h"

#include <opencv2/core.hpp>

#include <optional>
#include <vector>

namespace wind_turbine_inspection {
namespace detection {

struct HubSearchParameters {
  bool axis_from_edges = true;     // a blade's axis: the bisector of its edges when it has both (else its root axis)
  bool least_squares = true;       // where the axes meet (intersectLines)
  double tower_axis_weight = 0.0;  // the tower's axis as one more line, this many blades strong (0: not)
  double hub_blob_factor = 1.0;    // the disk cut round the hub: this x the hub blob's radius, + 1 px
  int iterations = 3;              // full-resolution passes at most
  int n_blades = 3;
  int min_blades_seen = 2;
  double accept_residual_px = 0.0; // > 0: no more guesses once one shows every blade, axes meeting this close
  double coarse_scale = 0.5;       // the shrunk mask's size
  double coarse_slack_px = 0.0;    // the coarse disk at least this (the first guess's uncertainty, shrunk)
};

struct HubFromBlades {
  std::optional<cv::Point2d> hub;
  std::vector<double> residuals;  // each blade axis's distance from the hub (infinite without one)
};

// Where the blades' axes meet, with the longest tower among `arms` as one more line when
// tower_axis_weight > 0; none with fewer than two axes.
HubFromBlades hubFromBlades(const std::vector<Arm>& blades, const std::vector<SegmentPx>& segments,
                            const std::vector<Arm>* arms, const HubSearchParameters& parameters);

// How strongly blades support their hub: their number first, then their size and how well their axes meet.
double bladeSupport(const std::vector<Arm>& blades, const std::vector<double>& residuals);

// The arm's geometry in an image `factor` times larger (pixel centres kept): grouping.Arm.scaled.
Arm scaledArm(const Arm& arm, double factor);

struct HubCandidate {
  double support = 0.0;
  cv::Point2d hub;          // full-resolution pixels
  double reach = 0.0;       // the farthest ray of its blades
  double root_width = 0.0;  // its blades' median
};

// A pass's arms, for the detector's trace (a development aid): its hub and arms in full-resolution pixels.
struct TracedPass {
  cv::Point2d hub;
  std::vector<Arm> arms;
};

// Each first guess (full-resolution pixels) looked at on `small` (the mask shrunk by coarse_scale),
// its hub re-estimated from the blades it shows and kept when that lies on `mask`; the guesses after
// one whose blades are all there and meet are not looked at.
std::vector<HubCandidate> coarseCandidates(const cv::Mat& mask, const cv::Mat& small,
                                           const std::vector<cv::Point2d>& guesses,
                                           const std::vector<SegmentPx>& segments,
                                           const GroupingParameters& coarse_pass,
                                           const HubSearchParameters& parameters,
                                           std::optional<MaskBounds> small_bounds, std::vector<TracedPass>* trace);

struct RefinedHub {
  cv::Point2d hub;
  std::vector<Arm> arms;          // of the last pass (round the hub kept, or a pass after it that was not)
  std::vector<Arm> blades;        // of the pass kept, best first
  std::vector<int> blade_indices; // ... their indices among that pass's arms
  bool blades_in_arms = false;    // whether that pass is the last (blade_indices index `arms`)
  std::vector<double> residuals;  // of the blades' axes
};

// Full-resolution passes from a candidate's hub on the mask (closed round it by the caller): each pass's
// hub is where its blades' axes meet; a pass stops the search when it finds fewer than two blades, a hub
// off the mask or less support, and the hub settles when it moves less than 0.5 px. None with fewer than
// min_blades_seen blades.
std::optional<RefinedHub> refineHub(const cv::Mat& mask, const cv::Point2d& hub, double max_radius,
                                    std::optional<MaskBounds> bounds, const std::vector<SegmentPx>& segments,
                                    const GroupingParameters& fine_pass, const HubSearchParameters& parameters,
                                    std::vector<TracedPass>* trace);

}  // namespace detection
}  // namespace wind_turbine_inspection
