#include "wind_turbine_inspection/detection/hub_search.h"

#include "wind_turbine_inspection/detection/small_statistics.h"

#include <algorithm>
#include <cmath>

namespace wind_turbine_inspection {
namespace detection {
namespace {

constexpr double kResidualScalePx = 4.0;  // the support falls off with the axes' spread about the hub
// a hub the last pass moved less than this is not passed round again (0.2 -> 0.5 px: 36 of the 1618
// simulator views differ, most by under 0.1 px, the figures only in the 100-scenario Bebop 2's p95,
// 4.11 -> 3.98 px; 35.52 -> 35.09 M instructions a tum_sim frame)
constexpr double kConvergedPx = 0.5;
constexpr int kOnMaskPx = 6;              // a hub lies within this of the mask

cv::Point2d scaledPoint(const cv::Point2d& p, double factor) {
  return {(p.x + 0.5) * factor - 0.5, (p.y + 0.5) * factor - 0.5};
}

// whether every blade is there and their axes meet within accept_residual_px
bool allBladesMeet(const std::vector<Arm>& blades, const std::vector<double>& residuals, const HubSearchParameters& p) {
  std::vector<double> finite;
  for (double r : residuals)
    if (std::isfinite(r)) finite.push_back(r);
  const int n = p.n_blades;
  return p.accept_residual_px > 0 && static_cast<int>(blades.size()) >= n && static_cast<int>(finite.size()) >= n &&
         *std::max_element(finite.begin(), finite.end()) <= p.accept_residual_px;
}

std::vector<Arm> chosenArms(const ArmsAroundHub& found) {
  std::vector<Arm> blades;
  for (int k : found.blades) blades.push_back(found.arms[static_cast<size_t>(k)]);
  return blades;
}

}  // namespace

HubFromBlades hubFromBlades(const std::vector<Arm>& blades, const std::vector<SegmentPx>& segments,
                            const std::vector<Arm>* arms, const HubSearchParameters& p) {
  std::vector<Line> lines;
  std::vector<double> weights;
  for (const Arm& blade : blades) {
    std::optional<Line> axis;
    if (p.axis_from_edges && blade.has_axis && blade.segment_ids.size() >= 2) {
      std::vector<SegmentPx> edges;
      for (int id : blade.segment_ids) edges.push_back(segments.at(static_cast<size_t>(id)));
      axis = edgeAxis(edges, blade.axis_point, blade.axis_direction);
    }
    if (!axis && blade.has_axis) axis = Line{blade.axis_point, blade.axis_direction};
    if (axis) {
      lines.push_back(*axis);
      weights.push_back(blade.axis_weight);
    }
  }
  HubFromBlades out;
  if (lines.size() < 2) return out;
  const Arm* tower = nullptr;  // the longest tower with an axis (the first of the longest)
  if (arms != nullptr && p.tower_axis_weight > 0)
    for (const Arm& arm : *arms)
      if (arm.kind == ArmKind::kTower && arm.has_axis && (tower == nullptr || arm.extent > tower->extent)) tower = &arm;
  if (tower != nullptr) {
    // the tower's axis runs up through the nacelle to the hub when the rotor faces the camera (or the
    // camera looks up from below): one more line, as strong as `tower_axis_weight` blades
    const double weight = p.tower_axis_weight * smallMean(weights);
    lines.push_back({tower->axis_point, tower->axis_direction});
    weights.push_back(weight);
    const LinesMeeting meeting = intersectLines(lines, weights, p.least_squares);
    out.hub = meeting.hub;
    out.residuals = meeting.residuals;
    if (out.residuals.size() == lines.size()) out.residuals.pop_back();
    return out;
  }
  const LinesMeeting meeting = intersectLines(lines, weights, p.least_squares);
  out.hub = meeting.hub;
  out.residuals = meeting.residuals;
  return out;
}

double bladeSupport(const std::vector<Arm>& blades, const std::vector<double>& residuals) {
  if (blades.empty()) return 0.0;
  double spread = 10.0;  // no axis meets the hub: as if 10 px apart
  bool any = false;
  for (double r : residuals)
    if (std::isfinite(r)) {
      spread = any ? std::max(spread, r) : r;
      any = true;
    }
  double score = 0.0;
  for (const Arm& blade : blades) score += blade.score();
  return static_cast<double>(blades.size()) * 1e6 + score * std::exp(-spread / kResidualScalePx);
}

Arm scaledArm(const Arm& arm, double factor) {
  Arm out = arm;
  out.length = arm.length * factor;
  out.extent = arm.extent * factor;
  out.reach = arm.reach * factor;
  out.tip = scaledPoint(arm.tip, factor);
  out.axis_point = scaledPoint(arm.axis_point, factor);
  out.hub_offset = arm.hub_offset * factor;
  out.root_width = arm.root_width * factor;
  out.far_width = arm.far_width * factor;
  for (cv::Point2d& p : out.centre_line) p = scaledPoint(p, factor);
  out.edge_length = arm.edge_length * factor;
  return out;
}

std::vector<HubCandidate> coarseCandidates(const cv::Mat& mask, const cv::Mat& small,
                                           const std::vector<cv::Point2d>& guesses,
                                           const std::vector<SegmentPx>& segments,
                                           const GroupingParameters& coarse_pass, const HubSearchParameters& p,
                                           std::optional<MaskBounds> small_bounds, std::vector<TracedPass>* trace) {
  const double coarse = p.coarse_scale, factor = 1.0 / coarse;
  std::vector<HubCandidate> candidates;
  for (const cv::Point2d& guess : guesses) {
    const cv::Point2d hub_small = scaledPoint(guess, coarse);
    const double radius = std::max(p.coarse_slack_px, p.hub_blob_factor * hubBlobRadius(small, hub_small) + coarse);
    const ArmsAroundHub found = groupArms(small, hub_small, radius, coarse_pass, std::nullopt, small_bounds, nullptr);
    if (trace != nullptr) {
      TracedPass pass{guess, {}};
      for (const Arm& arm : found.arms) pass.arms.push_back(scaledArm(arm, factor));
      trace->push_back(std::move(pass));
    }
    if (found.blades.size() < 2) continue;
    std::vector<Arm> blades;
    for (int k : found.blades) blades.push_back(scaledArm(found.arms[k], factor));
    const HubFromBlades meeting = hubFromBlades(blades, segments, nullptr, p);
    if (!meeting.hub || !maskNear(mask, *meeting.hub, kOnMaskPx)) continue;
    HubCandidate candidate;
    candidate.support = bladeSupport(blades, meeting.residuals);
    candidate.hub = *meeting.hub;
    candidate.reach = blades[0].reach;
    std::vector<double> roots;
    for (const Arm& blade : blades) {
      candidate.reach = std::max(candidate.reach, blade.reach);
      roots.push_back(blade.root_width);
    }
    candidate.root_width = median(roots);
    candidates.push_back(candidate);
    if (allBladesMeet(blades, meeting.residuals, p)) break;  // the other guesses cannot do better
  }
  return candidates;
}

std::optional<RefinedHub> refineHub(const cv::Mat& mask, const cv::Point2d& start, double max_radius,
                                    std::optional<MaskBounds> bounds, const std::vector<SegmentPx>& segments,
                                    const GroupingParameters& fine_pass, const HubSearchParameters& p,
                                    std::vector<TracedPass>* trace) {
  double support = -1.0;
  RefinedHub kept;
  kept.hub = start;
  for (int pass = 0; pass < std::max(1, p.iterations); ++pass) {
    const double disk = p.hub_blob_factor * hubBlobRadius(mask, kept.hub) + 1.0;
    ArmsAroundHub found = groupArms(mask, kept.hub, disk, fine_pass, max_radius, bounds, &segments);
    if (trace != nullptr) trace->push_back({kept.hub, found.arms});
    // the arms round the hub that is kept (the blades stay those that made it): the hidden blade's
    // tower shows round the right hub, not always round a hub 30 px off
    if (support >= 0.0) {
      kept.arms = found.arms;
      kept.blades_in_arms = false;
    }
    if (found.blades.size() < 2) break;
    const std::vector<Arm> blades = chosenArms(found);
    const HubFromBlades meeting = hubFromBlades(blades, segments, &found.arms, p);
    if (!meeting.hub || !maskNear(mask, *meeting.hub, kOnMaskPx)) break;
    const double new_support = bladeSupport(blades, meeting.residuals);
    if (new_support < support) break;
    const double moved = std::hypot(meeting.hub->x - kept.hub.x, meeting.hub->y - kept.hub.y);
    support = new_support;
    kept.hub = *meeting.hub;
    kept.blades = blades;
    kept.blade_indices = found.blades;
    kept.blades_in_arms = true;
    kept.residuals = meeting.residuals;
    kept.arms = std::move(found.arms);
    if (moved < kConvergedPx) break;
  }
  if (static_cast<int>(kept.blades.size()) < p.min_blades_seen) return std::nullopt;
  return kept;
}

}  // namespace detection
}  // namespace wind_turbine_inspection
