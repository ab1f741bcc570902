// Morphology of binary masks by an elliptical element, as OpenCV's gives it bit for bit.
//
// cv::morphologyEx with cv::getStructuringElement(MORPH_ELLIPSE, ...) visits every element pixel
// for every image pixel: closing the hub's window (detector.close_around, a disk as wide as the
// blades' roots) cost 5 % of a simulator frame. An ellipse's rows are runs centred on its middle
// column, so a pixel of the dilation is set when, on some row of the element, the nearest set pixel
// of the matching image row is within that run's half-width: one pass for the distances along each
// row, then a comparison a pixel and element row, 16 pixels at a time.
//
// Knows nothing of ROS or Python (the binding is in segmentation_filters_python.cpp).
#pragma once

#include <opencv2/core.hpp>

#include <vector>

namespace wind_turbine_inspection {
namespace detection {

// cv::morphologyEx(mask, MORPH_CLOSE, getStructuringElement(MORPH_ELLIPSE, (size, size))) of a uint8
// mask of 0 and 255, with OpenCV's default anchor and borders (nothing set beyond the image for the
// dilation, everything for the erosion). size odd, 1..255.
cv::Mat closeWithEllipse(const cv::Mat& mask, int size);

// Per row of cv::getStructuringElement(MORPH_ELLIPSE, (size, size)) its half-width about the middle
// column (-1: an empty row): a pixel is in the mask dilated by the element when, for some row i, image
// row y + i - size / 2 has a set pixel within half_widths[i] columns of x. size odd >= 1.
std::vector<int> ellipseHalfWidths(int size);

}  // namespace detection
}  // namespace wind_turbine_inspection
