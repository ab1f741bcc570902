// The whole core on a synthetic scene rendered here with OpenCV: two textured planes (a wall 8 m
// ahead and the ground 1.5 m below the camera) seen by a camera that moves sideways and forward
// while it yaws. Checks tracking accuracy with depth on every frame, with depth only at
// initialisation, without any depth, through black frames (lost, then relocalised), a reset, the
// threaded mapper, and bad input.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>
#include <vector>

#include "wind_turbine_inspection/slam/system.h"

using namespace wti::slam;

namespace {

constexpr int kWidth = 640;
constexpr int kHeight = 360;
constexpr double kFx = 374.67;
constexpr double kCx = 320.5;
constexpr double kCy = 180.5;
constexpr double kRate = 30.0;

cv::Mat makeTexture(int width, int height, unsigned seed) {
  cv::Mat texture(height, width, CV_8UC1, cv::Scalar(110));
  cv::RNG rng(seed);
  for (int i = 0; i < width * height / 250; ++i) {
    const cv::Point centre(rng.uniform(0, width), rng.uniform(0, height));
    const int grey = rng.uniform(0, 256);
    switch (i % 3) {
      case 0:
        cv::circle(texture, centre, rng.uniform(2, 14), cv::Scalar(grey), cv::FILLED, cv::LINE_AA);
        break;
      case 1:
        cv::rectangle(texture, centre, centre + cv::Point(rng.uniform(3, 24), rng.uniform(3, 24)), cv::Scalar(grey),
                      cv::FILLED);
        break;
      default:
        cv::line(texture, centre, centre + cv::Point(rng.uniform(-20, 20), rng.uniform(-20, 20)), cv::Scalar(grey),
                 rng.uniform(1, 4), cv::LINE_AA);
    }
  }
  cv::GaussianBlur(texture, texture, cv::Size(3, 3), 0.7);
  return texture;
}

// A textured rectangle: origin + a * (u e1 + v e2) for texture pixel (u, v).
struct Plane {
  Eigen::Vector3d origin, e1, e2, normal;
  double metres_per_pixel;
  cv::Mat texture;
};

class Scene {
 public:
  Scene() {
    // the wall: z = 8, x in [-8, 8], y in [-5, 5] (camera frame at t = 0: x right, y down, z ahead)
    planes_.push_back({{-8.0, -5.0, 8.0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, 0.01, makeTexture(1600, 1000, 11)});
    // the ground: y = 1.5, x in [-8, 8], z from 8 back to 0.5
    planes_.push_back({{-8.0, 1.5, 8.0}, {1, 0, 0}, {0, 0, -1}, {0, 1, 0}, 0.01, makeTexture(1600, 750, 12)});
  }

  // The true camera pose at frame i: sideways, forward and a slow yaw.
  static Eigen::Isometry3d truth(int i) {
    const double t = i / kRate;
    Eigen::Isometry3d Twc = Eigen::Isometry3d::Identity();
    Twc.linear() = (Eigen::AngleAxisd(0.06 * std::sin(2.0 * t), Eigen::Vector3d::UnitY()) *
                    Eigen::AngleAxisd(0.02 * std::sin(3.0 * t), Eigen::Vector3d::UnitX()))
                       .toRotationMatrix();
    Twc.translation() = Eigen::Vector3d(1.0 * t, -0.05 * std::sin(4.0 * t), 0.6 * t);
    return Twc;
  }

  // Grey image and true depth (NaN where nothing is seen) from camera pose Twc.
  void render(const Eigen::Isometry3d& Twc, cv::Mat& image, cv::Mat& depth, unsigned noise_seed) const {
    const Eigen::Isometry3d Tcw = Twc.inverse();
    const Eigen::Matrix3d R = Tcw.linear();
    const Eigen::Vector3d t = Tcw.translation();
    Eigen::Matrix3d K;
    K << kFx, 0, kCx, 0, kFx, kCy, 0, 0, 1;
    image = cv::Mat(kHeight, kWidth, CV_8UC1, cv::Scalar(0));
    depth = cv::Mat(kHeight, kWidth, CV_32FC1, cv::Scalar(std::numeric_limits<float>::infinity()));
    for (const auto& plane : planes_) {
      Eigen::Matrix3d A;
      A.col(0) = plane.metres_per_pixel * (R * plane.e1);
      A.col(1) = plane.metres_per_pixel * (R * plane.e2);
      A.col(2) = R * plane.origin + t;
      const Eigen::Matrix3d H = K * A;
      cv::Mat Hcv(3, 3, CV_64F);
      for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c) {
          Hcv.at<double>(r, c) = H(r, c);
        }
      }
      cv::Mat warped, mask;
      cv::warpPerspective(plane.texture, warped, Hcv, image.size(), cv::INTER_LINEAR, cv::BORDER_CONSTANT);
      cv::warpPerspective(cv::Mat(plane.texture.size(), CV_8UC1, cv::Scalar(255)), mask, Hcv, image.size(),
                          cv::INTER_NEAREST, cv::BORDER_CONSTANT);
      // depth of the plane n.x = n.origin along each pixel's ray, in the camera
      const Eigen::Vector3d m = R * plane.normal;
      const double e = plane.normal.dot(plane.origin) + m.dot(t);
      for (int v = 0; v < kHeight; ++v) {
        for (int u = 0; u < kWidth; ++u) {
          const Eigen::Vector3d ray((u - kCx) / kFx, (v - kCy) / kFx, 1.0);
          const double denominator = m.dot(ray);
          if (std::fabs(denominator) < 1e-9) {
            continue;
          }
          const double z = e / denominator;
          if (z > 0.1 && mask.at<uint8_t>(v, u) != 0 && z < depth.at<float>(v, u)) {
            depth.at<float>(v, u) = static_cast<float>(z);
            image.at<uint8_t>(v, u) = warped.at<uint8_t>(v, u);
          }
        }
      }
    }
    depth.setTo(std::numeric_limits<float>::quiet_NaN(), depth == std::numeric_limits<float>::infinity());
    cv::Mat noise(image.size(), CV_16SC1);
    cv::RNG rng(noise_seed);
    rng.fill(noise, cv::RNG::NORMAL, 0, 1.5);
    cv::Mat noisy;
    image.convertTo(noisy, CV_16SC1);
    noisy += noise;
    noisy.convertTo(image, CV_8UC1);
  }

 private:
  std::vector<Plane> planes_;
};

const Scene& scene() {
  static const Scene instance;
  return instance;
}

PinholeCamera camera() { return PinholeCamera(kWidth, kHeight, kFx, kFx, kCx, kCy); }

// The rendered depth is exact: trust it as an exact sensor's (see depth.bf in config/slam.yaml).
SlamConfig exactDepth() {
  SlamConfig config;
  config.depth.bf = 400.0;
  config.depth.th_depth = 20.0;
  return config;
}

struct SceneRun {
  std::vector<TrackingResult> results;
  double max_position_error = 0.0;  // over the frames tracked OK
  double max_rotation_error_deg = 0.0;
};

double rotationErrorDeg(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle() * 180.0 / M_PI;
}

// Feeds frames [0, n) to the system; depth_for(i) says whether frame i gets depth, black(i)
// whether it is black.
template <typename DepthFor, typename Black>
SceneRun runScene(System& slam, int n, DepthFor depth_for, Black black) {
  SceneRun run;
  for (int i = 0; i < n; ++i) {
    cv::Mat image, depth;
    scene().render(Scene::truth(i), image, depth, static_cast<unsigned>(100 + i));
    if (black(i)) {
      image.setTo(0);
    }
    const auto result = slam.track(image, depth_for(i) ? depth : cv::Mat(), 1.0 + i / kRate);
    if (result.pose_valid) {
      run.max_position_error =
          std::max(run.max_position_error, (result.T_world_camera.translation() - Scene::truth(i).translation()).norm());
      run.max_rotation_error_deg =
          std::max(run.max_rotation_error_deg, rotationErrorDeg(result.T_world_camera, Scene::truth(i)));
    }
    run.results.push_back(result);
  }
  return run;
}

int count(const SceneRun& run, TrackingState state) {
  int n = 0;
  for (const auto& r : run.results) {
    n += r.state == state ? 1 : 0;
  }
  return n;
}

}  // namespace

TEST(Tracking, FollowsATexturedSceneWithDepthOnEveryFrame) {
  System slam(camera(), exactDepth());
  const SceneRun run = runScene(slam, 60, [](int) { return true; }, [](int) { return false; });
  EXPECT_TRUE(run.results.front().initialised);
  EXPECT_EQ(count(run, TrackingState::OK), 60);
  EXPECT_LT(run.max_position_error, 0.02);
  EXPECT_LT(run.max_rotation_error_deg, 0.2);
  EXPECT_GE(slam.keyFrameCount(), 2u);
  EXPECT_GT(run.results.back().tracked_points, 150);
  // the trajectory holds every frame, with the keyframes' refined poses
  const auto trajectory = slam.trajectory();
  ASSERT_EQ(trajectory.size(), 60u);
  EXPECT_DOUBLE_EQ(trajectory.front().timestamp, 1.0);
  EXPECT_LT((trajectory.back().pose.translation() - Scene::truth(59).translation()).norm(), 0.02);
  EXPECT_GT(slam.mapPoints().size(), 300u);
}

TEST(Tracking, KeepsTheScaleFromDepthAtInitialisationOnly) {
  SlamConfig config = exactDepth();
  config.depth.use_depth_after_init = false;
  System slam(camera(), config);
  const SceneRun run = runScene(slam, 60, [](int) { return true; }, [](int) { return false; });
  EXPECT_EQ(count(run, TrackingState::OK), 60);
  for (size_t i = 1; i < run.results.size(); ++i) {
    EXPECT_EQ(run.results[i].depth_keypoints, 0) << "frame " << i;  // depth ignored once initialised
  }
  EXPECT_LT(run.max_position_error, 0.04);
  EXPECT_LT(run.max_rotation_error_deg, 0.3);
}

TEST(Tracking, FramesWithoutDepthWaitForInitialisationAndLaterOnesNeedNone) {
  System slam(camera(), exactDepth());
  // no depth on the first five frames, depth on the sixth only, none after
  const SceneRun run = runScene(slam, 30, [](int i) { return i == 5; }, [](int) { return false; });
  for (int i = 0; i < 5; ++i) {
    EXPECT_EQ(run.results[static_cast<size_t>(i)].state, TrackingState::NOT_INITIALISED);
    EXPECT_FALSE(run.results[static_cast<size_t>(i)].pose_valid);
  }
  EXPECT_TRUE(run.results[5].initialised);
  EXPECT_EQ(count(run, TrackingState::OK), 25);
  // the map frame is the camera at frame 5
  const auto trajectory = slam.trajectory();
  ASSERT_EQ(trajectory.size(), 25u);
  const Eigen::Isometry3d T5 = Scene::truth(5);
  const Eigen::Isometry3d expected = T5.inverse() * Scene::truth(29);
  EXPECT_LT((trajectory.back().pose.translation() - expected.translation()).norm(), 0.04);
}

TEST(Tracking, ReportsLostOnBlackFramesAndRelocalisesAfterThem) {
  SlamConfig config = exactDepth();
  config.tracking.reset_if_lost_with_keyframes = 0;  // a short test map is small; never reset
  System slam(camera(), config);
  const SceneRun run = runScene(slam, 70, [](int) { return true; }, [](int i) { return i >= 35 && i < 45; });
  for (int i = 0; i < 35; ++i) {
    EXPECT_EQ(run.results[static_cast<size_t>(i)].state, TrackingState::OK) << "frame " << i;
  }
  for (int i = 35; i < 45; ++i) {
    EXPECT_EQ(run.results[static_cast<size_t>(i)].state, TrackingState::LOST) << "frame " << i;
    EXPECT_FALSE(run.results[static_cast<size_t>(i)].pose_valid);
  }
  int recovered = -1;
  for (int i = 45; i < 70; ++i) {
    if (run.results[static_cast<size_t>(i)].state == TrackingState::OK) {
      recovered = i;
      break;
    }
  }
  ASSERT_GE(recovered, 45);
  EXPECT_LE(recovered, 50);  // within 5 frames (1/6 s)
  bool relocalised = false;
  for (int i = 45; i <= recovered; ++i) {
    relocalised = relocalised || run.results[static_cast<size_t>(i)].relocalised;
  }
  EXPECT_TRUE(relocalised);
  for (int i = recovered; i < 70; ++i) {
    EXPECT_EQ(run.results[static_cast<size_t>(i)].state, TrackingState::OK) << "frame " << i;
  }
  EXPECT_LT(run.max_position_error, 0.03);
  EXPECT_EQ(slam.resets(), 0);
}

TEST(Tracking, LostRightAfterInitialisationStartsAgain) {
  System slam(camera(), exactDepth());
  const SceneRun run = runScene(slam, 12, [](int) { return true; }, [](int i) { return i >= 3 && i < 5; });
  EXPECT_TRUE(run.results[0].initialised);
  EXPECT_EQ(run.results[3].state, TrackingState::LOST);
  EXPECT_TRUE(run.results[3].reset);
  EXPECT_EQ(slam.resets(), 1);
  EXPECT_EQ(run.results[4].state, TrackingState::NOT_INITIALISED);  // black: nothing to initialise from
  EXPECT_TRUE(run.results[5].initialised);
  EXPECT_EQ(run.results[11].state, TrackingState::OK);
  EXPECT_EQ(slam.trajectory().size(), 7u);  // the new map's frames only
}

TEST(Tracking, TheThreadedMapperTracksAsWell) {
  SlamConfig config = exactDepth();
  config.mapping.threaded = true;
  System slam(camera(), config);
  const SceneRun run = runScene(slam, 45, [](int) { return true; }, [](int) { return false; });
  EXPECT_EQ(count(run, TrackingState::OK), 45);
  EXPECT_LT(run.max_position_error, 0.03);
  for (const auto& r : run.results) {
    EXPECT_EQ(r.mapping_ms, 0.0);  // no mapping on the caller's thread
  }
}

// The driver's odometry of the camera: odom x ahead, y left, z up; the map's first camera at
// (2, -1, 1.5) in it; the motion scaled by `scale` (1 = exact).
Eigen::Isometry3d odometryOf(int i, double scale) {
  Eigen::Isometry3d T_odom_first = Eigen::Isometry3d::Identity();
  T_odom_first.linear() << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  T_odom_first.translation() = Eigen::Vector3d(2.0, -1.0, 1.5);
  Eigen::Isometry3d Twc = Scene::truth(i);
  Twc.translation() *= scale;
  return T_odom_first * Twc;
}

template <typename OdometryFor>
SceneRun runWithOdometry(System& slam, int n, OdometryFor odometry_for) {
  SceneRun run;
  for (int i = 0; i < n; ++i) {
    cv::Mat image, depth;
    scene().render(Scene::truth(i), image, depth, static_cast<unsigned>(100 + i));
    const auto result = slam.track(image, depth, 1.0 + i / kRate, odometry_for(i));
    if (result.pose_valid) {
      run.max_position_error =
          std::max(run.max_position_error, (result.T_world_camera.translation() - Scene::truth(i).translation()).norm());
    }
    run.results.push_back(result);
  }
  return run;
}

TEST(Tracking, TracksWithTheOdometrysPrediction) {
  System slam(camera(), exactDepth());
  const SceneRun run = runWithOdometry(slam, 60, [](int i) { return std::optional(odometryOf(i, 1.0)); });
  EXPECT_EQ(count(run, TrackingState::OK), 60);
  EXPECT_LT(run.max_position_error, 0.02);
}

// An odometry 15 % long (a wrong speed scale) on a well-textured view: the view decides.
TEST(Tracking, AWellSeenViewOutweighsAWrongOdometry) {
  System slam(camera(), exactDepth());
  const SceneRun run = runWithOdometry(slam, 60, [](int i) { return std::optional(odometryOf(i, 1.15)); });
  EXPECT_EQ(count(run, TrackingState::OK), 60);
  EXPECT_LT(run.max_position_error, 0.05);
}

TEST(Tracking, NonFiniteOdometryIsIgnored) {
  System slam(camera(), exactDepth());
  const SceneRun run = runWithOdometry(slam, 30, [](int i) {
    Eigen::Isometry3d T = odometryOf(i, 1.0);
    if (i % 2 == 1) {
      T.translation().x() = std::numeric_limits<double>::quiet_NaN();
    }
    return std::optional(T);
  });
  EXPECT_EQ(count(run, TrackingState::OK), 30);
  EXPECT_LT(run.max_position_error, 0.02);
}

TEST(Tracking, RejectsBadInput) {
  System slam(camera(), SlamConfig{});
  cv::Mat image, depth;
  scene().render(Scene::truth(0), image, depth, 1);
  EXPECT_THROW(slam.track(image, cv::Mat(180, 320, CV_32FC1, cv::Scalar(5.0f)), 1.0), std::invalid_argument);
  EXPECT_THROW(slam.track(cv::Mat(180, 320, CV_8UC1, cv::Scalar(0)), cv::Mat(), 1.0), std::invalid_argument);
  EXPECT_THROW(slam.track(cv::Mat(kHeight, kWidth, CV_32FC1), cv::Mat(), 1.0), std::invalid_argument);
  EXPECT_THROW(slam.track(image, depth, std::nan("")), std::invalid_argument);
  EXPECT_NO_THROW(slam.track(image, depth, 2.0));
  EXPECT_THROW(slam.track(image, depth, 2.0), std::invalid_argument);  // not after the last one
  EXPECT_THROW(slam.track(image, depth, 1.5), std::invalid_argument);
  // NaN, inf, negative and zero depth everywhere: handled as no depth
  cv::Mat bad(kHeight, kWidth, CV_32FC1, cv::Scalar(std::numeric_limits<float>::quiet_NaN()));
  bad(cv::Rect(0, 0, 200, kHeight)).setTo(std::numeric_limits<float>::infinity());
  bad(cv::Rect(200, 0, 200, kHeight)).setTo(-3.0f);
  bad(cv::Rect(400, 0, 240, kHeight)).setTo(0.0f);
  System fresh(camera(), SlamConfig{});
  const auto result = fresh.track(image, bad, 1.0);
  EXPECT_EQ(result.depth_keypoints, 0);
  EXPECT_EQ(result.state, TrackingState::NOT_INITIALISED);
  // a colour image is accepted (BGR)
  cv::Mat colour;
  cv::cvtColor(image, colour, cv::COLOR_GRAY2BGR);
  EXPECT_TRUE(fresh.track(colour, depth, 2.0).initialised);
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
