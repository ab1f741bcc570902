// Where the detector's lines meet (hub.py and grouping.py explain what each step is for):
//
// - voteHubs: the first hub guesses, robust centroids of the edge segments' pairwise intersections;
// - assignSegments: the edge segments lying along each arm;
// - edgeAxis: a blade's axis, the bisector of its two edge lines;
// - intersectLines: the point nearest to the blade axes, with the outlier axis dropped.
//
// They were numpy: a few dozen small array operations each, called a few times per pass, so their
// interpreter overhead, not their arithmetic, was a fifth of a detection's time. The arithmetic is
// the numpy version's, step for step; sums of more than a few terms may round differently in their
// last bits (numpy sums pairwise), which the unit tests bound against the numpy references.
//
// Knows nothing of ROS or Python (the bindings are in line_geometry_python.cpp).
#pragma once

#include <opencv2/core.hpp>

#include <optional>
#include <vector>

namespace wind_turbine_inspection {
namespace detection {

// A segment (u1, v1, u2, v2) in image pixels.
using SegmentPx = cv::Vec4d;

struct HubVoteParameters {
  double min_cross_deg = 20.0;  // pairs crossing at a shallower angle do not vote
  double cell_px = 4.0;         // the accumulator's cell
  int count = 1;                // how many guesses (peaks)
  double separation_px = 20.0;  // between two peaks
  double near_px = 4.0;         // an intersection within this of the mask votes
};

// Whether std::hypot(dx, dy) <= radius (radius > 0), as hypot decides it, but with hypot only where the
// squares are too close to tell (the vote's centroids asked it of every intersection three times a
// guess: hypot was a fiftieth of an outdoor frame)
bool withinDistance(double dx, double dy, double radius);

// Hub guesses, best first (at most `count`); none without two segments crossing on the mask.
// Only the first 120 segments vote (the vote is quadratic in them): pass the longest first.
std::vector<cv::Point2d> voteHubs(const std::vector<SegmentPx>& segments, const cv::Mat& mask,
                                  const HubVoteParameters& parameters);

struct Line {
  cv::Point2d point, direction;  // direction: unit length
};

// The bisector of the two edge lines of a blade whose centre-line axis is (axis_point,
// axis_direction): its segments split by the side of the axis their middles lie on, a weighted
// principal axis through each side's end points; none unless both sides have a segment.
std::optional<Line> edgeAxis(const std::vector<SegmentPx>& segments, const cv::Point2d& axis_point,
                             const cv::Point2d& axis_direction);

struct LinesMeeting {
  std::optional<cv::Point2d> hub;  // none when fewer than two lines are left or they are parallel
  std::vector<double> residuals;   // each line's distance from the hub (infinite without one)
};

// The lines' meeting point: least squares (`least_squares`) or the weighted centroid of the pairwise
// intersections; with three or more lines the farthest is dropped while it misses by more than
// `outlier_px` and three times the others.
LinesMeeting intersectLines(const std::vector<Line>& lines, const std::vector<double>& weights, bool least_squares,
                            double outlier_px = 6.0);

// What assignSegments needs of an arm.
struct ArmCone {
  bool has_axis = false;
  cv::Point2d axis_direction;
  double root_width = 0.0, length = 0.0, extent = 0.0;
};

struct ArmEdges {
  std::vector<int> segment_ids;
  double edge_length = 0.0;  // the segments' summed length
  bool assigned = false;     // false for an arm without an axis (its fields are left as they were)
};

// Each arm's segments: within its angular cone seen from the hub, no farther than its length, on a
// line passing near the hub and turned from the arm's axis by at most `max_edge_turn_rad` (pi / 2:
// any); each segment to the longest-reaching arm (by extent) that takes it.
std::vector<ArmEdges> assignSegments(const std::vector<SegmentPx>& segments, const cv::Point2d& hub,
                                     const std::vector<ArmCone>& arms, double arm_margin_rad,
                                     double radial_tolerance, double max_edge_turn_rad);

}  // namespace detection
}  // namespace wind_turbine_inspection
