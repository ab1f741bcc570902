// Pose-only optimisation and the analytic Jacobians the optimisers rely on.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <random>
#include <vector>

#include "wind_turbine_inspection/slam/frame.h"
#include "wind_turbine_inspection/slam/odometry_buffer.h"
#include "wind_turbine_inspection/slam/pose_optimizer.h"
#include "wind_turbine_inspection/slam/pose_parameterization.h"

using namespace wti::slam;

namespace {

const Intrinsics kCamera{374.67, 374.67, 320.5, 180.5, 40.0};

Eigen::Isometry3d makePose(const Eigen::Vector3d& axis_angle, const Eigen::Vector3d& t) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  if (axis_angle.norm() > 0) {
    T.linear() = Eigen::AngleAxisd(axis_angle.norm(), axis_angle.normalized()).toRotationMatrix();
  }
  T.translation() = t;
  return T;
}

double rotationErrorDeg(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle() * 180.0 / M_PI;
}

struct Scene {
  std::vector<PoseObservation> observations;
  std::vector<bool> is_outlier;
};

// Points 3-30 m in front of the true camera, projected with pixel noise; a share of them replaced
// by random pixels (wrong matches).
Scene makeScene(const Eigen::Isometry3d& Tcw, int n, double noise_px, double outlier_share, bool with_depth,
                unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> noise(0.0, noise_px);
  Scene scene;
  const Eigen::Isometry3d Twc = Tcw.inverse();
  while (static_cast<int>(scene.observations.size()) < n) {
    const double z = 3.0 + 27.0 * u(rng);
    const double px = 20.0 + 600.0 * u(rng);
    const double py = 20.0 + 320.0 * u(rng);
    const Eigen::Vector3d pc((px - kCamera.cx) / kCamera.fx * z, (py - kCamera.cy) / kCamera.fy * z, z);
    PoseObservation o;
    o.point_world = Twc * pc;
    const bool outlier = u(rng) < outlier_share;
    if (outlier) {
      o.pixel = Eigen::Vector2d(640.0 * u(rng), 360.0 * u(rng));
    } else {
      o.pixel = Eigen::Vector2d(px + noise(rng), py + noise(rng));
    }
    o.has_depth = with_depth;
    o.u_right = o.pixel.x() - kCamera.bf / z + (outlier ? 0.0 : noise(rng));
    o.inv_sigma2 = 1.0;
    scene.observations.push_back(o);
    scene.is_outlier.push_back(outlier);
  }
  return scene;
}

}  // namespace

TEST(PoseOptimizer, RecoversAKnownPoseFromNoisyMatchesWithOutliers) {
  const Eigen::Isometry3d truth = makePose(Eigen::Vector3d(0.05, -0.2, 0.03), Eigen::Vector3d(0.4, -0.1, 1.2));
  const Scene scene = makeScene(truth, 300, 0.7, 0.25, false, 1);
  // start 10 cm and 2 degrees away
  const Eigen::Isometry3d initial = makePose(Eigen::Vector3d(0.02, 0.02, -0.02), Eigen::Vector3d(0.06, -0.05, 0.06)) * truth;
  const auto result = optimizePose(initial, scene.observations, kCamera, OptimizerConfig{});
  EXPECT_LT((result.Tcw.translation() - truth.translation()).norm(), 0.01);
  EXPECT_LT(rotationErrorDeg(result.Tcw, truth), 0.05);
  // the wrong matches are called outliers, the right ones inliers
  int caught = 0, outliers = 0, false_alarms = 0;
  for (size_t i = 0; i < scene.is_outlier.size(); ++i) {
    if (scene.is_outlier[i]) {
      ++outliers;
      caught += result.inlier[i] ? 0 : 1;
    } else {
      false_alarms += result.inlier[i] ? 0 : 1;
    }
  }
  EXPECT_GE(caught, outliers * 95 / 100);
  EXPECT_LE(false_alarms, 15);
  EXPECT_EQ(result.inliers, static_cast<int>(scene.is_outlier.size()) - caught - false_alarms);
}

TEST(PoseOptimizer, DepthObservationsFixTheTranslation) {
  const Eigen::Isometry3d truth = makePose(Eigen::Vector3d(0.0, 0.1, 0.0), Eigen::Vector3d(-0.3, 0.2, 0.5));
  const Scene scene = makeScene(truth, 200, 0.5, 0.1, true, 2);
  const Eigen::Isometry3d initial = makePose(Eigen::Vector3d(0.0, 0.0, 0.01), Eigen::Vector3d(0.1, 0.0, -0.2)) * truth;
  const auto result = optimizePose(initial, scene.observations, kCamera, OptimizerConfig{});
  EXPECT_LT((result.Tcw.translation() - truth.translation()).norm(), 0.01);
  EXPECT_LT(rotationErrorDeg(result.Tcw, truth), 0.05);
}

TEST(PoseOptimizer, TooFewObservationsLeaveThePoseAlone) {
  const Eigen::Isometry3d initial = makePose(Eigen::Vector3d(0.0, 0.1, 0.0), Eigen::Vector3d(1.0, 2.0, 3.0));
  const Scene scene = makeScene(initial, 2, 0.5, 0.0, false, 3);
  const auto result = optimizePose(initial, scene.observations, kCamera, OptimizerConfig{});
  EXPECT_EQ(result.inliers, 0);
  EXPECT_LT((result.Tcw.translation() - initial.translation()).norm(), 1e-12);
}

namespace {

// The cost's analytic Jacobian on the pose's tangent (its first six columns) against finite
// differences along the manifold; `point` is the second parameter block, if the cost has one.
void expectPoseJacobianMatches(const ceres::CostFunction& cost, const PoseBlock& pose, const double* point,
                               double tolerance) {
  const int rows = cost.num_residuals();
  const double* params[2] = {pose.data(), point};
  std::vector<double> r(rows), j_pose(rows * 7), j_point(rows * 3);
  double* jacobians[2] = {j_pose.data(), j_point.data()};
  ASSERT_TRUE(cost.Evaluate(params, r.data(), jacobians));
  const PoseManifold manifold;
  const double h = 1e-7;
  for (int d = 0; d < 6; ++d) {
    double delta[6] = {0, 0, 0, 0, 0, 0};
    delta[d] = h;
    PoseBlock moved;
    manifold.Plus(pose.data(), delta, moved.data());
    const double* p2[2] = {moved.data(), point};
    std::vector<double> r2(rows);
    cost.Evaluate(p2, r2.data(), nullptr);
    for (int i = 0; i < rows; ++i) {
      EXPECT_NEAR((r2[i] - r[i]) / h, j_pose[i * 7 + d], tolerance * (1.0 + std::fabs(j_pose[i * 7 + d])))
          << "residual " << i << " tangent " << d;
    }
  }
}

}  // namespace

TEST(PoseParameterization, AnalyticJacobiansMatchFiniteDifferences) {
  const Eigen::Isometry3d T = makePose(Eigen::Vector3d(0.1, 0.3, -0.2), Eigen::Vector3d(0.2, -0.1, 0.5));
  PoseBlock pose = toPoseBlock(T);
  double point[3] = {1.0, 0.5, 6.0};
  const RightReprojection stereo(kCamera, 290.0, 0.8);
  const MonoReprojection mono(kCamera, 300.0, 200.0, 0.8);
  for (const ceres::CostFunction* cost : {static_cast<const ceres::CostFunction*>(&stereo),
                                          static_cast<const ceres::CostFunction*>(&mono)}) {
    expectPoseJacobianMatches(*cost, pose, point, 1e-3);
    const int rows = cost->num_residuals();
    const double* params[2] = {pose.data(), point};
    std::vector<double> r(rows), j_pose(rows * 7), j_point(rows * 3);
    double* jacobians[2] = {j_pose.data(), j_point.data()};
    ASSERT_TRUE(cost->Evaluate(params, r.data(), jacobians));
    const double h = 1e-7;
    for (int d = 0; d < 3; ++d) {
      double moved[3] = {point[0], point[1], point[2]};
      moved[d] += h;
      const double* p2[2] = {pose.data(), moved};
      std::vector<double> r2(rows);
      cost->Evaluate(p2, r2.data(), nullptr);
      for (int i = 0; i < rows; ++i) {
        EXPECT_NEAR((r2[i] - r[i]) / h, j_point[i * 3 + d], 1e-3 * (1.0 + std::fabs(j_point[i * 3 + d])));
      }
    }
  }
}

TEST(PoseParameterization, PlusAndMinusAreInverse) {
  const PoseManifold manifold;
  const PoseBlock x = toPoseBlock(makePose(Eigen::Vector3d(0.3, -0.1, 0.2), Eigen::Vector3d(1.0, 2.0, -3.0)));
  const double delta[6] = {0.01, -0.02, 0.03, 0.1, -0.2, 0.3};
  PoseBlock y;
  ASSERT_TRUE(manifold.Plus(x.data(), delta, y.data()));
  double back[6];
  ASSERT_TRUE(manifold.Minus(y.data(), x.data(), back));
  for (int i = 0; i < 6; ++i) {
    EXPECT_NEAR(back[i], delta[i], 1e-9);
  }
  const Eigen::Isometry3d round_trip = fromPoseBlock(x.data());
  const Eigen::Isometry3d expected = makePose(Eigen::Vector3d(0.3, -0.1, 0.2), Eigen::Vector3d(1.0, 2.0, -3.0));
  EXPECT_LT((round_trip.matrix() - expected.matrix()).norm(), 1e-12);
}

TEST(PoseParameterization, CameraCentrePriorJacobianMatchesFiniteDifferences) {
  const PoseBlock pose = toPoseBlock(makePose(Eigen::Vector3d(0.2, -0.4, 0.1), Eigen::Vector3d(1.5, -0.7, 2.0)));
  Eigen::Matrix3d w;
  w << 25.0, 1.0, 0.0, 1.0, 10.0, 2.0, 0.0, 2.0, 40.0;
  const CameraCentrePrior prior(Eigen::Vector3d(0.3, 0.2, -1.0), w);
  const double* params[1] = {pose.data()};
  double r[3];
  ASSERT_TRUE(prior.Evaluate(params, r, nullptr));
  const Eigen::Vector3d expected = w * (fromPoseBlock(pose.data()).inverse().translation() - Eigen::Vector3d(0.3, 0.2, -1.0));
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(r[i], expected[i], 1e-9);
  }
  expectPoseJacobianMatches(prior, pose, nullptr, 1e-4);
}

// Only far points (1-2 km: the scenery behind a blade) fix the rotation but hardly the position:
// without a prior the optimiser keeps the (wrong) initial position; with the odometry's centre it
// goes there, and the rotation still comes from the points.
TEST(PoseOptimizer, CentrePriorFixesThePositionFarPointsCannot) {
  const Eigen::Isometry3d truth = makePose(Eigen::Vector3d(0.0, 0.2, 0.0), Eigen::Vector3d(0.5, -1.0, 0.2));
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> noise(0.0, 0.5);
  std::vector<PoseObservation> observations;
  for (int i = 0; i < 150; ++i) {
    const double z = 1000.0 + 1000.0 * u(rng);
    const double px = 20.0 + 600.0 * u(rng), py = 20.0 + 320.0 * u(rng);
    PoseObservation o;
    o.point_world = truth.inverse() * Eigen::Vector3d((px - kCamera.cx) / kCamera.fx * z,
                                                      (py - kCamera.cy) / kCamera.fy * z, z);
    o.pixel = Eigen::Vector2d(px + noise(rng), py + noise(rng));
    observations.push_back(o);
  }
  // the initial guess: the true rotation off by 2 deg, the position 0.5 m low (a stalled climb)
  Eigen::Isometry3d initial = truth;
  initial.linear() = Eigen::AngleAxisd(0.035, Eigen::Vector3d::UnitX()).toRotationMatrix() * truth.linear();
  const Eigen::Vector3d true_centre = truth.inverse().translation();
  initial.translation() = -initial.linear() * (true_centre + Eigen::Vector3d(0.0, 0.5, 0.0));
  const auto alone = optimizePose(initial, observations, kCamera, OptimizerConfig{});
  EXPECT_GT((alone.Tcw.inverse().translation() - true_centre).norm(), 0.3) << "far points fix the position";
  CentrePrior prior;
  prior.centre = true_centre + Eigen::Vector3d(0.01, 0.0, -0.01);
  prior.sqrt_information = Eigen::Matrix3d::Identity() / 0.02;
  const auto held = optimizePose(initial, observations, kCamera, OptimizerConfig{}, &prior);
  EXPECT_LT((held.Tcw.inverse().translation() - true_centre).norm(), 0.05);
  EXPECT_LT(rotationErrorDeg(held.Tcw, truth), 0.1);
  EXPECT_GT(held.inliers, 140);
}

// Near points fix the position well: a prior 0.3 m off (an odometry glitch) barely moves it.
TEST(PoseOptimizer, NearPointsOutweighAWrongCentrePrior) {
  const Eigen::Isometry3d truth = makePose(Eigen::Vector3d(0.1, -0.2, 0.05), Eigen::Vector3d(-0.4, 0.3, 1.0));
  const Scene scene = makeScene(truth, 200, 0.5, 0.0, false, 11);
  const Eigen::Vector3d true_centre = truth.inverse().translation();
  CentrePrior prior;
  prior.centre = true_centre + Eigen::Vector3d(0.3, 0.0, 0.0);
  prior.sqrt_information = Eigen::Matrix3d::Identity() / 0.02;
  const auto result = optimizePose(truth, scene.observations, kCamera, OptimizerConfig{}, &prior);
  EXPECT_LT((result.Tcw.inverse().translation() - true_centre).norm(), 0.03);
}

Eigen::Isometry3d atXyzYaw(double x, double y, double z, double yaw) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(x, y, z);
  return T;
}

TEST(OdometryBuffer, InterpolatesBetweenSamplesAndCarriesOnPastTheNewest) {
  OdometryBuffer buffer(0.3);
  EXPECT_FALSE(buffer.poseAt(1.0));
  ASSERT_TRUE(buffer.add(1.0, atXyzYaw(0.0, 0.0, 1.0, 0.0)));
  EXPECT_FALSE(buffer.poseAt(1.1)) << "one sample: no motion to carry on";
  ASSERT_TRUE(buffer.add(1.2, atXyzYaw(0.2, 0.0, 1.4, 0.2)));
  const auto mid = buffer.poseAt(1.1);
  ASSERT_TRUE(mid);
  EXPECT_NEAR(mid->translation().x(), 0.1, 1e-9);
  EXPECT_NEAR(mid->translation().z(), 1.2, 1e-9);
  EXPECT_NEAR(Eigen::AngleAxisd(mid->linear()).angle(), 0.1, 1e-9);
  const auto ahead = buffer.poseAt(1.4);
  ASSERT_TRUE(ahead);
  EXPECT_NEAR(ahead->translation().x(), 0.4, 1e-9);
  EXPECT_NEAR(ahead->translation().z(), 1.8, 1e-9);
  EXPECT_NEAR(Eigen::AngleAxisd(ahead->linear()).angle(), 0.4, 1e-9);
  EXPECT_FALSE(buffer.poseAt(1.51)) << "too far past the newest sample";
  EXPECT_FALSE(buffer.poseAt(0.9)) << "before the oldest";
  EXPECT_NEAR(buffer.poseAt(1.2)->translation().z(), 1.4, 1e-12);
}

TEST(OdometryBuffer, RefusesStaleAndNonFiniteSamples) {
  OdometryBuffer buffer;
  ASSERT_TRUE(buffer.add(2.0, atXyzYaw(1.0, 0.0, 1.0, 0.0)));
  EXPECT_FALSE(buffer.add(2.0, atXyzYaw(5.0, 0.0, 1.0, 0.0)));
  EXPECT_FALSE(buffer.add(1.5, atXyzYaw(5.0, 0.0, 1.0, 0.0)));
  EXPECT_FALSE(buffer.add(2.5, atXyzYaw(std::nan(""), 0.0, 1.0, 0.0)));
  EXPECT_FALSE(buffer.add(std::nan(""), atXyzYaw(1.0, 0.0, 1.0, 0.0)));
  EXPECT_EQ(buffer.size(), 1u);
  EXPECT_FALSE(buffer.poseAt(std::nan("")));
  ASSERT_TRUE(buffer.newestStamp());
  EXPECT_EQ(*buffer.newestStamp(), 2.0);
}

TEST(OdometryBuffer, LevellingKeepsTheHeadingAndPositionAndDropsTheTilt) {
  Eigen::Isometry3d T = atXyzYaw(1.0, 2.0, 3.0, 0.7);
  T.linear() = T.linear() * Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitY()).toRotationMatrix() *
               Eigen::AngleAxisd(-0.05, Eigen::Vector3d::UnitX()).toRotationMatrix();
  const Eigen::Isometry3d level = levelled(T);
  EXPECT_LT((level.translation() - T.translation()).norm(), 1e-12);
  EXPECT_LT((level.linear() - atXyzYaw(0.0, 0.0, 0.0, 0.7).linear()).norm(), 1e-9);
}

TEST(OdometryBuffer, KeepsOnlyTheRecentHistory) {
  OdometryBuffer buffer(0.3, 1.0);
  for (int i = 0; i <= 50; ++i) {
    ASSERT_TRUE(buffer.add(0.1 * i, atXyzYaw(0.1 * i, 0.0, 1.0, 0.0)));
  }
  EXPECT_LE(buffer.size(), 12u);
  EXPECT_FALSE(buffer.poseAt(1.0));
  EXPECT_NEAR(buffer.poseAt(4.55)->translation().x(), 4.55, 1e-9);
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
