// The colour segmentation's per-pixel filters (segmentation.py explains what each one is for).
//
// Each is a short chain of OpenCV operations (a box filter, a colour conversion, thresholds,
// absolute differences, connected components) that cost a pass over the image and a buffer
// each: composed from cv2 they were nearly half of a detection's time, most of it memory traffic
// for results one comparison later reduced to a bit. Here each chain is one or two passes with the
// same arithmetic, so the masks are those of the OpenCV composition bit for bit (the unit tests
// hold both side by side on simulator views, real photographs and random images): OpenCV's 8-bit
// HSV conversion (fixed point, 12 bits; the grey one is cv::cvtColor itself), box means rounded to
// nearest, borders reflected as BORDER_REFLECT_101. Box sizes are odd in every configuration, where a mean is never
// half-way; an even size rounds halves up.
//
// Knows nothing of ROS or Python (the bindings are in segmentation_filters_python.cpp).
#pragma once

#include <opencv2/core.hpp>

#include <array>
#include <vector>

namespace wind_turbine_inspection {
namespace detection {

// Inputs and outputs are CV_8UC3 RGB and CV_8U masks (0 / 255) of the same size.

// The HSV thresholds after a box filter of `presmooth` pixels (<= 1: none): 255 where every
// channel of cv::COLOR_RGB2HSV (H 0..179, S, V 0..255) lies within [low, high]. `neutral`, when
// max_blue_excess < 255, gets 255 where the smoothed blue minus red (saturated at 0) is at most
// max_blue_excess (clouds are bluer than the turbine); otherwise it is released (empty).
void hsvInRange(const cv::Mat& rgb, int presmooth, const std::array<int, 3>& low, const std::array<int, 3>& high,
                int max_blue_excess, cv::Mat& mask, cv::Mat& neutral);

// Channel `channel` of cv::COLOR_RGB2Lab after a box filter of `presmooth` pixels (<= 1: none), as
// cv::blur then cv::cvtColor give it (looked up in a table of every colour made by OpenCV's fixed
// point, lab_conversion.h), with its histogram and the histogram of L (channel 0), the two Otsu's
// threshold and the lightness rule read. (segmentation.segment's outdoor path: one channel is all its
// bounds test.) The pixels set in `ignore` (empty: none) are left out of both histograms.
void labChannel(const cv::Mat& rgb, int presmooth, int channel, const cv::Mat& ignore, cv::Mat& plane,
                std::vector<int>& histogram, std::vector<int>& lightness_histogram);

// 255 where the grey level (cv::COLOR_RGB2GRAY) changes little between neighbours: in one of four
// directions (along the row, the column, either diagonal) the mean absolute difference of adjacent
// pixels over `size` pixels, rounded to the nearest level, is at most `max_step`.
cv::Mat smoothPixels(const cv::Mat& rgb, int size, double max_step);

// smoothPixels evaluated only where `where` (CV_8U, the image's size) is set, 0 elsewhere: the same
// bits there. Per pixel, not streamed: where the test matters (the colour mask's grey, neutral
// pixels) is a few percent of a frame, and most of those are smooth along the first direction.
cv::Mat smoothPixelsWhere(const cv::Mat& rgb, const cv::Mat& where, int size, double max_step);

// The mask kept only within size / 2 of windows (size x size) of `core` whose mean level is at least
// `min_level`; with `grow`, also where `core` is connected (8-neighbours) to such a window's core
// pixels. (segmentation.remove_speckle; core may be the mask itself.)
cv::Mat removeSpeckle(const cv::Mat& mask, const cv::Mat& core, int size, int min_level, bool grow);

// How many pixels of a CV_8UC3 image take each level (0..255) in `channel` (0, 1 or 2): the
// histogram Otsu's threshold is chosen from (cv::calcHist of the channel, without extracting it).
std::vector<int> channelHistogram(const cv::Mat& image, int channel);

// Where the blue channel of an RGB image is clipped (>= 250) and blue minus red (saturated at 0) is
// above `max_excess`, within the mask: the over-exposed glow of the sky round the sun, grey in
// colour though bluer than it reads. Returns the mask without those pixels when they are more than
// `min_fraction` of the mask's pixels (a well exposed frame has a few along the blades' edges, and
// they belong there), else the mask as it is (a copy). With `cast_reference` < 255, when the median
// blue minus red of the mask's pixels clipped in no channel (the turbine's shade) is above it, the
// light is bluer than the configuration's: `max_excess` rises by the difference. With
// `split_max_green_share` > 0, when the rule fires and at most that share of the mask's blue-clipped
// pixels have green clipped too, those pixels are split instead by Otsu's threshold on green minus red
// (saturated at 0; cv::threshold's), and the greener side goes: the sky keeps its hue in red and
// green where blue clips, the turbine's shade is greyer (a brighter exposure: the tower clips in
// blue and read as glow under the fixed bound).
cv::Mat removeClippedGlow(const cv::Mat& rgb, const cv::Mat& mask, int max_excess, double min_fraction,
                          int cast_reference = 255, double split_max_green_share = 0.0);

// The mask without its 8-connected pieces of fewer than `min_area` pixels (what
// cv::connectedComponentsWithStats and the areas gave; its statistics were most of its time).
cv::Mat removeSmallComponents(const cv::Mat& mask, int min_area);

// Per row of a 0 / 255 mask opened by a 1 x `run` line (cv::morphologyEx MORPH_OPEN with its default
// anchor and borders): how many of its pixels stay (`kept`) and in how many runs (`runs`).
// (segmentation.remove_horizon_band: the rows a band of hazy ground covers.)
void horizontalRuns(const cv::Mat& mask, int run, std::vector<int>& kept, std::vector<int>& runs);

}  // namespace detection
}  // namespace wind_turbine_inspection
