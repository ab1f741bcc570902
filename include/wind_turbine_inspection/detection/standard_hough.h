// The standard (rho, theta) Hough transform of an edge image: cv::HoughLines' lines, to the bit, in less
// time.
//
// cv::HoughLines was the largest single cost of an outdoor frame with the standard Hough (1.1 of ~6 ms
// a 640 x 360 frame). Its method is kept as it is: the same float sine and cosine tables, every edge
// pixel voting in every theta row with its float products rounded as cvRound rounds them, the local
// maxima over the four neighbours (strictly above the lower and left ones), sorted by votes and then by
// their cell. What is faster is only the layout: a pixel's rho indices are computed four thetas at a
// time (SSE2), and the accumulator spans only the rho the pixels' bounding box reaches (OpenCV's spans
// 2 (width + height) + 1, most of it empty, and is scanned whole for maxima).
// test_standard_hough.py holds its lines to cv2.HoughLines' on drawn, random and photo edge images.
//
// Knows nothing of ROS or Python (the binding is in edge_segments_python.cpp).
#pragma once

#include <opencv2/core.hpp>

#include <vector>

namespace wind_turbine_inspection {
namespace detection {

// The lines (rho, theta) cv::HoughLines(edges, rho, theta, threshold) finds, strongest first, in its
// order. `edges` is CV_8U (non-zero: an edge pixel); rho and theta positive.
std::vector<cv::Vec2f> standardHough(const cv::Mat& edges, double rho, double theta, int threshold);

}  // namespace detection
}  // namespace wind_turbine_inspection
