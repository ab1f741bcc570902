// The arms around a hub guess measured on the mask's polar image, and a blade walked out to its tip.
//
// The detector's innermost loop (grouping.py explains the method): per arm a few hundred small
// array operations, called ten to twenty times an image. In numpy they cost most of a detection
// (about 0.3 ms an arm in call overhead alone); here they are plain loops. Python keeps the
// decisions that use these measurements (blade, tower or clutter; the hub; the confidence).
//
// Knows nothing of ROS or Python (the bindings are in arm_measurement_python.cpp).
#pragma once

#include <opencv2/core.hpp>

#include <string>
#include <vector>

namespace wind_turbine_inspection {
namespace detection {

// The mask resampled around one hub guess (grouping.PolarView): row k is our angle k * step
// (counter-clockwise, v down), column j the radius j * radius_step.
struct PolarImage {
  cv::Mat samples;           // CV_8U rays x radii, the interpolated mask (0..255)
  cv::Mat binary;            // CV_8U, samples >= 128 as 0/1
  std::vector<double> reach; // per ray, px from the hub where it leaves the mask for good
  double hub_u = 0.0, hub_v = 0.0;
  double disk_radius = 0.0;
  double step = 0.0;         // rad between rows
  double radius_step = 0.0;  // px between columns
  int image_width = 0, image_height = 0;

  int firstColumn() const;
};

// Every length in the view's pixels (the caller scales the full-image parameters).
struct ArmParameters {
  double min_ray_px = 0.0;         // a ray belongs to an arm when it reaches this far beyond the disk
  double min_length_px = 0.0;      // an arm's longest ray must reach min(this, disk + 3 * scale)
  double arm_margin_rad = 0.0;     // the rays either side of a run taken into its region
  double width_jump = 0.0;         // an arm ends where its width jumps beyond this x its narrowest
  double width_bulge_px = 0.0;     // ... unless, cut there, it would narrow less than `min_taper` and,
  double min_taper = 0.0;          // within this many px, it is one piece under the limit again (0 = off)
  double root_fraction = 0.0;      // the root axis: centre points within this share of the extent
  double tip_fraction = 0.0;       // the tip: centre points within this share of the extent from the end
  double scale = 1.0;              // the view's size relative to the full image
};

struct ArmMeasurement {
  int index = 0;             // the run's index among the view's runs
  std::string reason;        // empty when measured; "too small", "too short", "no axis"
  double reach = 0.0;
  double extent = 0.0;
  double fill = 0.0;
  double root_width = 0.0, far_width = 0.0, outer_taper = 0.0, taper = 0.0;
  bool reaches_border = false;
  std::vector<cv::Point2d> centre_line;
  bool has_tip = false;
  cv::Point2d tip;
  double length = 0.0;
  bool has_axis = false;
  cv::Point2d axis_point, axis_direction, full_direction;
  double direction = 0.0;    // rad, our angle of axis_direction
  double hub_offset = 0.0;
  double axis_weight = 0.0;
};

// grouping.polar_view's sampling: the mask around the hub by cv::warpPolar (bilinear, `columns`
// radii out to `radius`, `rays` angles, samples beyond the image 0), the rows turned to our
// counter-clockwise order, the binary (samples >= 128) and each ray's reach: the first column from
// `start` where `gap` columns in a row (fewer at the ray's end) are empty, times radius / columns.
// Fills samples, binary, reach and radius_step of `view`.
void samplePolar(const cv::Mat& mask, const cv::Point2d& hub, double radius, int columns, int rays, int start, int gap,
                 PolarImage& view);

// samplePolar's view with only the samples measureArms(view, p) reads, the rest 0: each ray out to its
// reach (and `gap` beyond), and the rays of each of its runs, with their margins, out to the run's
// longest reach; the columns past the last of them dropped (the same radius_step). The same reach,
// and the same measured arms, at a third of the samples or less (the sky round a turbine is most of
// a full view). Sets disk_radius and step too (step = 2 pi / rays).
void samplePolarForArms(const cv::Mat& mask, const cv::Point2d& hub, double radius, int columns, int rays, int start,
                        int gap, double disk_radius, const ArmParameters& p, PolarImage& view);

// The radius of the mask's blob at the hub (the spinner, the nacelle): the distance from the hub's
// pixel (rounded half to even, as Python's round) to the nearest background pixel (cv::distanceTransform,
// L2, 5 x 5) within `window` pixels, the image border counting as background only where the mask does
// not run into it; 0 off the image or off the mask (grouping.hub_blob_radius).
double hubBlobRadius(const cv::Mat& mask, const cv::Point2d& hub, int window = 48);

// Row indices of each arm: circular runs of rays reaching `min_ray` beyond the disk, split where
// the reach dips between two arms (grouping.ray_runs).
std::vector<std::vector<int>> rayRuns(const PolarImage& view, double min_ray);

// Every arm of the view, measured (grouping.measure_arms); arms too small to measure are left out
// or carry a reason.
std::vector<ArmMeasurement> measureArms(const PolarImage& view, const ArmParameters& parameters);

// The tip of a curved blade walked along the mask from its measured tip (grouping.trace_tip):
// `full_direction` may be (0, 0) when the arm has none. Returns the new tip.
cv::Point2d traceTip(const cv::Mat& mask, const cv::Point2d& tip, const cv::Point2d& hub,
                     const cv::Point2d& full_direction, const std::vector<cv::Point2d>& centre_line,
                     double far_width, double step_px = 2.0, int max_steps = 2000);

}  // namespace detection
}  // namespace wind_turbine_inspection
