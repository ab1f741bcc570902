// The few numbers the segmentation reads off a whole image before it thresholds it (segmentation.py):
// Otsu's split of a channel's histogram, and the commonest colour of the image's border (a rotated or
// shrunk photo's fill). They were numpy at first: twenty small array operations a frame, each a few
// microseconds of interpreter and dispatch. Written out, each gives what its numpy did to the bit
// (test_segmentation_statistics.py holds both side by side). Knows nothing of ROS or Python.
#pragma once

#include <opencv2/core.hpp>

#include <array>
#include <cstdint>

namespace wind_turbine_inspection {
namespace detection {

struct OtsuSplit {
  int threshold = 0;        // the low class is the levels <= threshold
  double separation = 0.0;  // the distance of the two classes' means (0 when there is no split)
};

// Otsu's threshold of a 256-level histogram (counts >= 0): the level that maximises the between-class
// variance (the first such), and the distance of the class means there
OtsuSplit otsuOfHistogram(const std::array<double, 256>& histogram);

struct BorderColour {
  std::array<int, 3> rgb{};  // the commonest colour (the lowest R << 16 | G << 8 | B among equals)
  int count = 0;             // how often it occurs among the border's pixels
  int pixels = 0;            // the border's pixels: the first and last rows and columns, corners twice
};

// The commonest colour of an RGB uint8 image's border pixels
BorderColour commonestBorderColour(const cv::Mat& rgb);

}  // namespace detection
}  // namespace wind_turbine_inspection
