// The SLAM core's camera agrees with OpenCV's projection model and rejects unusable calibrations.
#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>

#include "wind_turbine_inspection/slam/pinhole_camera.h"

using wti::slam::PinholeCamera;

namespace {
// Bebop 2 default calibration (bebop_driver/data/bebop2_camera_calib.yaml).
PinholeCamera bebop2() {
  return PinholeCamera(856, 480, 537.292878, 527.000348, 427.331854, 240.226888,
                       {0.004974, -0.000130, -0.001212, 0.002192, 0.0});
}
}  // namespace

TEST(PinholeCamera, ProjectsTheOpticalAxisToThePrincipalPoint) {
  const auto camera = bebop2();
  const auto pixel = camera.project(Eigen::Vector3d(0.0, 0.0, 10.0));
  ASSERT_TRUE(pixel.has_value());
  EXPECT_NEAR(pixel->x(), 427.331854, 1e-9);
  EXPECT_NEAR(pixel->y(), 240.226888, 1e-9);
}

TEST(PinholeCamera, BackProjectionInvertsProjection) {
  const auto camera = bebop2();
  const Eigen::Vector3d point(1.5, -0.7, 8.0);
  const auto pixel = camera.project(point);
  ASSERT_TRUE(pixel.has_value());
  const Eigen::Vector3d back = camera.backProject(*pixel, point.z());
  EXPECT_LT((back - point).norm(), 1e-9);
}

TEST(PinholeCamera, PointsBehindTheCameraDoNotProject) {
  const auto camera = bebop2();
  EXPECT_FALSE(camera.project(Eigen::Vector3d(0.0, 0.0, -1.0)).has_value());
  EXPECT_FALSE(camera.project(Eigen::Vector3d(0.0, 0.0, 0.0)).has_value());
  EXPECT_FALSE(camera.project(Eigen::Vector3d(std::nan(""), 0.0, 1.0)).has_value());
}

TEST(PinholeCamera, UndistortRecoversTheIdealPixelOfAnOpenCvDistortedProjection) {
  // AR.Drone 2 front camera: strong barrel distortion, so the test can fail if the model is wrong.
  const PinholeCamera camera(640, 360, 569.883158, 568.007065, 331.403348, 135.879365,
                             {-0.526629, 0.274357, 0.021143, -0.006394, 0.0});
  const std::vector<cv::Point3f> points = {{1.0f, 0.5f, 3.0f}, {-1.2f, 0.4f, 4.0f}, {0.6f, -0.5f, 2.5f}};
  std::vector<cv::Point2f> distorted;
  cv::projectPoints(points, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), camera.K(), camera.distortion(), distorted);
  const auto ideal = camera.undistort(distorted);
  ASSERT_EQ(ideal.size(), points.size());
  for (size_t i = 0; i < points.size(); ++i) {
    const auto expected = camera.project(Eigen::Vector3d(points[i].x, points[i].y, points[i].z));
    ASSERT_TRUE(expected.has_value());
    EXPECT_NEAR(ideal[i].x, expected->x(), 0.01) << "point " << i;
    EXPECT_NEAR(ideal[i].y, expected->y(), 0.01) << "point " << i;
    // and the distortion really moved the pixel, or the comparison above proves nothing
    EXPECT_GT(std::hypot(distorted[i].x - expected->x(), distorted[i].y - expected->y()), 5.0) << "point " << i;
  }
}

TEST(PinholeCamera, RejectsUnusableCalibrations) {
  EXPECT_THROW(PinholeCamera(0, 480, 500, 500, 320, 240), std::invalid_argument);
  EXPECT_THROW(PinholeCamera(640, 480, -1, 500, 320, 240), std::invalid_argument);
  EXPECT_THROW(PinholeCamera(640, 480, 500, std::nan(""), 320, 240), std::invalid_argument);
  EXPECT_THROW(PinholeCamera(640, 480, 500, 500, 320, 240, {0.1, 0.2, 0.3}), std::invalid_argument);
}

TEST(PinholeCamera, ImageBoundsFollowThePixelCentreConvention) {
  const auto camera = bebop2();
  EXPECT_TRUE(camera.inImage(Eigen::Vector2d(0.0, 0.0)));
  EXPECT_TRUE(camera.inImage(Eigen::Vector2d(855.4, 479.4)));
  EXPECT_FALSE(camera.inImage(Eigen::Vector2d(856.0, 100.0)));
  EXPECT_FALSE(camera.inImage(Eigen::Vector2d(10.0, 10.0), 20.0));
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
