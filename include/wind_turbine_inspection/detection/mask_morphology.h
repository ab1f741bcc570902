// Morphology of binary masks by an elliptical element, as OpenCV's gives it bit for bit.
//
// cv::morphologyEx with cv::getStructuringElement(MORPH_ELLIPSE, ...) visits every element pixel
// for every image pixel: closing the hub's window (detector.close_around, a disk as wide as the
// blades' roots) cost 5 % of a simulator frame. An ellipse's rows are runs centred on its middle
// column, so a pixel of the dilation is set when, on some row of the element, the nearest set pixel
// of the matching image row is within that run's half-width: one pass for the distances along each
// row, then a comparison a pixel and element row, 16 pixels at a time.
//
// Knows nothing of ROS or Python (the bindings are in segmentation_filters_python.cpp and
// arm_grouping_python.cpp).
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

// The mask closed (an ellipse `size` px across, rounded to odd) in a window 3 x size round `point`,
// unchanged elsewhere (detector.close_around: where the blade roots meet, the mask has gaps that are no
// part of the turbine's outline). Below 3 px, or a window narrower than the element, the mask itself.
cv::Mat closeAround(const cv::Mat& mask, const cv::Point2d& point, double size);

// closeAround, with a larger ellipse (1.5, 2 and 2.5 x `size`) while the hub is still in a hole: a shiny
// spinner that fails the colour test can leave a hole wider than the blades' roots (detector.close_hub).
cv::Mat closeHub(const cv::Mat& mask, const cv::Point2d& hub, double size);

// cv::dilate(mask, out, cv::Mat::ones(3, 3, CV_8U)) of a uint8 image (any levels): each pixel the
// largest of its 3 x 3 neighbourhood within the image (OpenCV's default border adds nothing). The arms'
// windows are small (tens of rows): OpenCV's filter set-up was most of each call.
cv::Mat dilate3x3(const cv::Mat& mask);

// Whether the mask has a pixel within `radius` (a square) of `point`: false off the image or not finite.
bool maskNear(const cv::Mat& mask, const cv::Point2d& point, int radius);

// (x0, y0, x1, y1): the bounding box of the mask's pixels grown by `margin`, clipped to the image;
// (0, 0, 0, 0) for an empty mask (lines.mask_roi).
cv::Vec4i maskBounds(const cv::Mat& mask, int margin);

}  // namespace detection
}  // namespace wind_turbine_inspection
