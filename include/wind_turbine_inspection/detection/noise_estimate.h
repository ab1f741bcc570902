// The sensor noise of an image, estimated from the image (detection/noise.py: what it is for).
// Knows nothing of ROS or Python (the binding is in segmentation_filters_python.cpp).
#pragma once

#include <opencv2/core.hpp>

namespace wind_turbine_inspection {
namespace detection {

// The noise sigma of an RGB uint8 image's grey level (RGB2GRAY), in grey levels: Immerkaer's estimate (the mean
// absolute response of the difference of two Laplacians) on the grey level of every `step`-th pixel
// and row, over blocks of block x block samples, the `quantile` flattest block taken. 0 when the image
// has no whole block.
double noiseSigma(const cv::Mat& rgb, int step, int block, double quantile);

}  // namespace detection
}  // namespace wind_turbine_inspection
