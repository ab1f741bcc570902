#include "wind_turbine_inspection/detection/rotor_completion.h"

#include "wind_turbine_inspection/detection/angles.h"
#include "wind_turbine_inspection/detection/arm_measurement.h"
#include "wind_turbine_inspection/detection/mask_morphology.h"
#include "wind_turbine_inspection/detection/python_hypot.h"
#include "wind_turbine_inspection/detection/small_statistics.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <map>
#include <string>

namespace wind_turbine_inspection {
namespace detection {
namespace {

constexpr double kMinHiddenGap = 100.0 * (kPi / 180.0);  // the gap a hidden blade leaves, at least
// clutter this far from the symmetric direction can hide a blade
constexpr double kHiddenTolerance = 30.0 * (kPi / 180.0);
constexpr double kBesideExtent = 0.25;  // an arm beside the tower this long (x the shortest blade) is the blade itself
constexpr double kEdgeReachLimit = 1.35;  // an edge reaching beyond this x the traced length is not the blade's

// why a blade seen end-on is clutter (not a band, a patchy run or something passing the hub)
bool endOnReason(const std::string& reason) {
  return reason == "does not taper" || reason == "much shorter than the longest blade" || reason == "too short" ||
         reason == "too wide for its length";
}

struct InGap {
  const Arm* arm;
  double angle;  // of its far end, seen from the hub
};

// the first of the largest by `key` (Python's max)
template <typename Key>
const InGap& firstLargest(const std::vector<InGap>& items, Key key) {
  size_t best = 0;
  for (size_t i = 1; i < items.size(); ++i)
    if (key(items[best]) < key(items[i])) best = i;
  return items[best];
}

std::optional<Rotor> completeRotor(const cv::Mat& segmented, cv::Mat closed, const RefinedHub& refined,
                                   const std::vector<SegmentPx>& segments, const RotorParameters& p) {
  Rotor rotor;
  rotor.mask = std::move(closed);
  rotor.hub = refined.hub;
  rotor.blades = refined.blades;
  rotor.residuals = refined.residuals;
  if (p.trace_tip) {
    for (Arm& blade : rotor.blades) {
      followTip(rotor.mask, blade, rotor.hub, p.max_tip_turn_rad);
      extendTipToEdges(blade, segments, rotor.hub);
    }
  }
  rotor.hidden = hiddenBlade(rotor.blades, refined.arms, rotor.hub, p);
  if (rotor.hidden) {  // where no rotor has its third blade
    std::vector<double> angles;
    for (const Arm& blade : rotor.blades) angles.push_back(tipAngle(blade, rotor.hub));
    angles.push_back(tipAngle(*rotor.hidden, rotor.hub));
    if (!canBeOneRotor(angles, p.select)) rotor.hidden.reset();
  }
  // Blades in separate pieces of the mask as segmented (the closing at the hub bridges gaps) make a
  // rotor only when they are the whole of it: two blobs of a cloud are two arms round a hub between
  // them; a spinner that fails the colour test leaves a rotor's blades apart too, but all there.
  if (static_cast<int>(rotor.bladeCount()) < p.select.n_blades &&
      mostJoinedBlades(segmented, rotor.blades) < p.min_blades_seen)
    return std::nullopt;
  return rotor;
}

}  // namespace

std::optional<Arm> hiddenBlade(const std::vector<Arm>& blades, const std::vector<Arm>& arms, const cv::Point2d& hub,
                               const RotorParameters& p) {
  const int n = static_cast<int>(blades.size());
  if (!p.infer_hidden_blade || n != p.select.n_blades - 1 || n < 2) return std::nullopt;
  std::vector<double> angles;
  for (const Arm& blade : blades) angles.push_back(tipAngle(blade, hub));
  std::sort(angles.begin(), angles.end());
  // the widest gap between neighbours (of equal ones, the last: Python's max of (gap, index))
  double widest = -HUGE_VAL;
  int start = 0;
  for (int i = 0; i < n; ++i) {
    const double gap = floatRemainder(angles[(i + 1) % n] - angles[i], kTwoPi);
    if (gap >= widest) {
      widest = gap;
      start = i;
    }
  }
  if (widest < kMinHiddenGap) return std::nullopt;
  const double symmetric = floatRemainder(angles[start] + 0.5 * widest, kTwoPi);
  double shortest = blades[0].extent;
  for (const Arm& blade : blades) shortest = std::min(shortest, blade.extent);
  std::vector<InGap> in_gap, towers;  // the towers and clutter in the widest gap
  for (const Arm& arm : arms) {
    if ((arm.kind != ArmKind::kTower && arm.kind != ArmKind::kClutter) || arm.centre_line.empty()) continue;
    if (arm.extent < kBesideExtent * shortest) continue;  // a speck at the hub hides no blade
    const cv::Point2d& far = arm.centre_line.back();
    const double angle = imageAngle(far.x - hub.x, far.y - hub.y);
    const double from_start = floatRemainder(angle - angles[start], kTwoPi);
    if (0.0 < from_start && from_start < widest) {
      in_gap.push_back({&arm, angle});
      if (arm.kind == ArmKind::kTower) towers.push_back({&arm, angle});
    }
  }
  const Arm* arm = nullptr;
  double direction = 0.0;
  std::string reason;
  if (!towers.empty()) {
    // the tower is the widest at its root (or the one straight down); another arm in the gap is the
    // blade beside it, seen end-on from below (foreshortened, it neither tapers nor reaches far, or
    // it widens where it meets the tower's edge), on its own axis: the view from below is not symmetric
    const InGap* tower = &towers[0];
    if (p.tower_max_tilt_deg < 90.0) {
      // a level camera (the tower's direction bounded) sees the tower straight down: a blade merged with
      // its side widens like it and can be the wider at its root (random 26#0's Bebop 2 view)
      for (const InGap& t : towers)
        if (std::abs(wrapPi(t.angle - kDown)) < std::abs(wrapPi(tower->angle - kDown))) tower = &t;
    } else {
      tower = &firstLargest(towers, [](const InGap& t) { return std::make_pair(t.arm->root_width, t.arm->extent); });
    }
    std::vector<InGap> others;
    for (const InGap& t : in_gap)
      if (t.arm != tower->arm && (t.arm->kind == ArmKind::kTower || endOnReason(t.arm->reason))) others.push_back(t);
    if (!others.empty()) {
      const InGap& beside = firstLargest(others, [](const InGap& t) { return t.arm->extent; });
      arm = beside.arm;
      direction = beside.angle;
      reason = "a short blade beside the tower";
    } else {
      arm = tower->arm;
      direction = tower->angle;
      reason = "inferred behind the tower";
    }
  } else {
    // clutter: a blade and the tower merged into one blob; the blade goes where the rotor's symmetry
    // wants it, if the blob is near there and long enough to hide a blade
    std::vector<InGap> near;
    for (const InGap& t : in_gap)
      if (std::abs(wrapPi(t.angle - symmetric)) <= kHiddenTolerance && t.arm->extent >= 0.5 * shortest)
        near.push_back(t);
    if (near.empty()) return std::nullopt;
    arm = firstLargest(near, [](const InGap& t) { return t.arm->extent; }).arm;
    direction = symmetric;
    reason = "inferred beside the tower";
  }
  std::vector<double> lengths;
  for (const Arm& blade : blades) lengths.push_back(blade.length);
  Arm hidden;
  hidden.index = -1;
  hidden.kind = ArmKind::kBlade;
  hidden.reason = reason;
  hidden.direction = direction;
  hidden.length = std::min(median(lengths), arm->length);
  hidden.has_tip = true;
  hidden.tip = {hub.x + std::cos(direction) * hidden.length, hub.y + -std::sin(direction) * hidden.length};
  hidden.inferred = true;
  return hidden;
}

void followTip(const cv::Mat& mask, Arm& arm, const cv::Point2d& hub, double max_turn, double step_px, int max_steps) {
  if (!arm.has_tip || arm.inferred) return;
  const cv::Point2d full = arm.has_axis ? arm.full_direction : cv::Point2d(0.0, 0.0);
  const cv::Point2d tip = traceTip(mask, arm.tip, hub, full, arm.centre_line, arm.far_width, step_px, max_steps);
  const double turn = wrapPi(imageAngle(tip.x - hub.x, tip.y - hub.y) - tipAngle(arm, hub));
  if (std::abs(turn) > max_turn) return;  // the walk left the blade (down the tower beside a short one)
  arm.tip = tip;
  arm.length = pythonHypot(tip.x - hub.x, tip.y - hub.y);
}

void extendTipToEdges(Arm& arm, const std::vector<SegmentPx>& segments, const cv::Point2d& hub) {
  if (!arm.has_tip || arm.inferred || arm.segment_ids.empty()) return;
  const double du = arm.tip.x - hub.x, dv = arm.tip.y - hub.y;
  const double length = pythonHypot(du, dv);
  if (length < 1e-6) return;
  const double unit_u = du / length, unit_v = dv / length;
  double reach = -HUGE_VAL;
  for (int id : arm.segment_ids) {
    const SegmentPx& s = segments.at(static_cast<size_t>(id));
    for (int end = 0; end < 4; end += 2)
      reach = std::max(reach, (s[end] - hub.x) * unit_u + (s[end + 1] - hub.y) * unit_v);
  }
  if (length < reach && reach <= kEdgeReachLimit * length) {
    arm.tip = {hub.x + unit_u * reach, hub.y + unit_v * reach};
    arm.length = reach;
  }
}

int mostJoinedBlades(const cv::Mat& mask, const std::vector<Arm>& blades) {
  const cv::Rect box = cv::boundingRect(mask);
  if (box.width == 0 || box.height == 0) return 0;
  cv::Mat labels;
  cv::connectedComponents(mask(box), labels, 8, CV_32S);
  std::map<int, int> blades_in_piece;
  for (const Arm& blade : blades) {
    if (blade.centre_line.empty()) continue;
    std::map<int, int> hits;  // the labels its centre line lies on, counted
    for (const cv::Point2d& p : blade.centre_line) {
      const int u = std::clamp(static_cast<int>(std::nearbyint(p.x)) - box.x, 0, box.width - 1);
      const int v = std::clamp(static_cast<int>(std::nearbyint(p.y)) - box.y, 0, box.height - 1);
      const int label = labels.at<int>(v, u);
      if (label > 0) ++hits[label];
    }
    if (hits.empty()) continue;
    int piece = hits.begin()->first;  // the most hit, the lowest label of equals (numpy's argmax)
    for (const auto& [label, count] : hits)
      if (count > hits[piece]) piece = label;
    ++blades_in_piece[piece];
  }
  int most = 0;
  for (const auto& [piece, count] : blades_in_piece) most = std::max(most, count);
  return most;
}

std::optional<Rotor> bestRotor(const cv::Mat& mask, const std::vector<HubCandidate>& candidates,
                               const std::vector<SegmentPx>& segments, const GroupingParameters& fine_pass,
                               const HubSearchParameters& search, const RotorParameters& p,
                               std::vector<TracedPass>* trace) {
  std::vector<double> supports;
  for (const HubCandidate& candidate : candidates) supports.push_back(candidate.support);
  return chooseRotor(supports, p.select.n_blades, [&](size_t i) -> std::optional<Rotor> {
    const HubCandidate& candidate = candidates[i];
    cv::Mat closed = p.close_factor > 0 ? closeHub(mask, candidate.hub, p.close_factor * candidate.root_width) : mask;
    const std::optional<RefinedHub> refined = refineHub(closed, candidate.hub, 1.3 * candidate.reach + 20.0,
                                                        maskBounds(closed, 1), segments, fine_pass, search, trace);
    if (!refined) return std::nullopt;
    return completeRotor(mask, closed, *refined, segments, p);
  });
}

}  // namespace detection
}  // namespace wind_turbine_inspection
