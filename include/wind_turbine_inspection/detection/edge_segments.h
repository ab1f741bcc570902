// Line segments from an edge image (lines.py explains the method): the standard Hough transform's
// rho-theta lines cut into the runs of edge pixels along them, and segments re-fitted to the edge
// pixels near them.
//
// Both walk every edge pixel once per line or segment. In numpy that was a dozen array operations a
// line (and np.cov and eigh a segment): three quarters of an outdoor detection with the standard
// Hough transform. The arithmetic is numpy's: float32 where lines.py computed in float32 (the
// distances to a line, the positions along it), double elsewhere; the direction of a fit comes from
// the closed-form eigenvector where numpy called LAPACK, so it may differ in its last bits.
//
// Knows nothing of ROS or Python (the bindings are in edge_segments_python.cpp).
#pragma once

#include <opencv2/core.hpp>

#include <vector>

namespace wind_turbine_inspection {
namespace detection {

struct HoughRunParameters {
  int max_lines = 60;          // the strongest lines looked at (cv::HoughLines gives them strongest first)
  double max_gap_px = 3.0;     // a run goes on over gaps up to this
  double min_length_px = 10.0; // shorter runs are dropped
};

// The runs of edge pixels within 1 px of each line (rho, theta) of cv::HoughLines, as segments
// (u1, v1, u2, v2); a line within 2 px and 2 deg of a stronger one (or of its opposite) is a duplicate.
std::vector<cv::Vec4f> houghRuns(const cv::Mat& edges, const std::vector<cv::Vec2f>& lines,
                                 const HoughRunParameters& parameters);

// Each segment re-fitted (total least squares) to the edge pixels within 1.5 px of it and within its
// extent (1 px beyond either end), keeping the fitted line's extent over them; a segment with fewer
// than four such pixels, or shorter than 1e-6 px, stays as it was.
std::vector<cv::Vec4f> refineSegments(const cv::Mat& edges, const std::vector<cv::Vec4f>& segments);

}  // namespace detection
}  // namespace wind_turbine_inspection
