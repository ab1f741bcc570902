// Triangulation between two known poses, and the map's bookkeeping: observations, culling of
// points and redundant keyframes, replacing duplicates, the spanning tree when a keyframe goes.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <memory>
#include <mutex>
#include <random>
#include <vector>

#include "wind_turbine_inspection/slam/features.h"
#include "wind_turbine_inspection/slam/frame.h"
#include "wind_turbine_inspection/slam/key_frame.h"
#include "wind_turbine_inspection/slam/local_bundle_adjuster.h"
#include "wind_turbine_inspection/slam/local_mapper.h"
#include "wind_turbine_inspection/slam/map.h"
#include "wind_turbine_inspection/slam/triangulation.h"

using namespace wti::slam;

namespace {

std::shared_ptr<const CameraRig> makeRig() {
  return std::make_shared<const CameraRig>(PinholeCamera(640, 360, 374.67, 374.67, 320.5, 180.5), DepthConfig{});
}

struct Keypoint {
  double u, v;
  int level = 0;
  float depth = -1.0f;
};

std::shared_ptr<const Features> makeFeatures(const std::shared_ptr<const CameraRig>& rig, const std::vector<Keypoint>& kps,
                                             unsigned seed = 7) {
  auto f = std::make_shared<Features>();
  f->rig = rig;
  f->pyramid = std::make_shared<const ScalePyramid>(8, 1.2f);
  std::mt19937 rng(seed);
  f->descriptors = cv::Mat(static_cast<int>(kps.size()), 32, CV_8U);
  for (size_t i = 0; i < kps.size(); ++i) {
    cv::KeyPoint kp(static_cast<float>(kps[i].u), static_cast<float>(kps[i].v), 31.0f, 0.0f, 50.0f, kps[i].level);
    f->keypoints.push_back(kp);
    f->keypoints_un.push_back(kp);
    f->depth.push_back(kps[i].depth);
    f->u_right.push_back(kps[i].depth > 0 ? static_cast<float>(kps[i].u - rig->bf / kps[i].depth) : -1.0f);
    f->depth_count += kps[i].depth > 0 ? 1 : 0;
    for (int b = 0; b < 32; ++b) {
      f->descriptors.at<uint8_t>(static_cast<int>(i), b) = static_cast<uint8_t>(rng() & 0xff);
    }
  }
  f->grid.build(f->keypoints_un, *rig);
  return f;
}

Eigen::Isometry3d cameraAt(const Eigen::Vector3d& centre, double yaw = 0.0) {
  Eigen::Isometry3d Twc = Eigen::Isometry3d::Identity();
  Twc.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitY()).toRotationMatrix();
  Twc.translation() = centre;
  return Twc.inverse();  // world -> camera
}

Keypoint project(const CameraRig& rig, const Eigen::Isometry3d& Tcw, const Eigen::Vector3d& pw, int level = 0,
                 bool with_depth = false) {
  const Eigen::Vector3d pc = Tcw * pw;
  return {rig.fx * pc.x() / pc.z() + rig.cx, rig.fy * pc.y() / pc.z() + rig.cy, level,
          with_depth ? static_cast<float>(pc.z()) : -1.0f};
}

std::shared_ptr<KeyFrame> makeKeyFrame(Map& map, const std::shared_ptr<const Features>& f, const Eigen::Isometry3d& Tcw) {
  Frame frame(map.maxKeyFrameId() + 100, 0.0, f);
  frame.setPose(Tcw);
  auto kf = std::make_shared<KeyFrame>(map.nextKeyFrameId(), frame);
  map.addKeyFrame(kf);
  return kf;
}

}  // namespace

TEST(Triangulation, LinearTriangulationRecoversThePointBetweenTwoKnownPoses) {
  const Eigen::Isometry3d T1 = cameraAt(Eigen::Vector3d(0, 0, 0));
  const Eigen::Isometry3d T2 = cameraAt(Eigen::Vector3d(0.5, 0.1, 0.2), 0.05);
  for (const Eigen::Vector3d& p : {Eigen::Vector3d(1.0, -0.5, 8.0), Eigen::Vector3d(-2.0, 1.0, 4.0)}) {
    const Eigen::Vector3d c1 = T1 * p;
    const Eigen::Vector3d c2 = T2 * p;
    const auto x = triangulateLinear(c1.head<2>() / c1.z(), T1, c2.head<2>() / c2.z(), T2);
    ASSERT_TRUE(x.has_value());
    EXPECT_LT((*x - p).norm(), 1e-6);
  }
}

TEST(Triangulation, AMatchBetweenTwoViewsPassesTheChecksOnlyWhenGeometryAgrees) {
  const auto rig = makeRig();
  const Eigen::Isometry3d T1 = cameraAt(Eigen::Vector3d(0, 0, 0));
  const Eigen::Isometry3d T2 = cameraAt(Eigen::Vector3d(0.6, 0.0, 0.0), -0.03);
  const Eigen::Vector3d p(0.5, 0.3, 6.0);
  const auto f1 = makeFeatures(rig, {project(*rig, T1, p)});
  // the second keypoint is 8 px across the (horizontal) epipolar line
  const auto f2 = makeFeatures(rig, {project(*rig, T2, p), {project(*rig, T2, p).u + 1.0, project(*rig, T2, p).v + 8.0}});
  const OptimizerConfig config;
  const auto good = triangulateMatch({*f1, T1}, 0, {*f2, T2}, 0, config);
  ASSERT_TRUE(good.has_value());
  EXPECT_LT((*good - p).norm(), 0.01);
  // a keypoint off the epipolar geometry does not reproject in both views
  EXPECT_FALSE(triangulateMatch({*f1, T1}, 0, {*f2, T2}, 1, config).has_value());
}

TEST(Triangulation, WithoutParallaxOnlyADepthReadingMakesAPoint) {
  const auto rig = makeRig();
  const Eigen::Isometry3d T1 = cameraAt(Eigen::Vector3d(0, 0, 0));
  const Eigen::Isometry3d T2 = cameraAt(Eigen::Vector3d(0.001, 0.0, 0.0));  // 1 mm at 8 m
  const Eigen::Vector3d p(0.2, -0.1, 8.0);
  const auto f1 = makeFeatures(rig, {project(*rig, T1, p)});
  const auto f2 = makeFeatures(rig, {project(*rig, T2, p)});
  EXPECT_FALSE(triangulateMatch({*f1, T1}, 0, {*f2, T2}, 0, OptimizerConfig{}).has_value());
  const auto f1_depth = makeFeatures(rig, {project(*rig, T1, p, 0, true)});
  const auto from_depth = triangulateMatch({*f1_depth, T1}, 0, {*f2, T2}, 0, OptimizerConfig{});
  ASSERT_TRUE(from_depth.has_value());
  EXPECT_LT((*from_depth - p).norm(), 1e-3);
}

TEST(Triangulation, ScaleInconsistentLevelsAreRejected) {
  const auto rig = makeRig();
  const Eigen::Isometry3d T1 = cameraAt(Eigen::Vector3d(0, 0, 0));
  const Eigen::Isometry3d T2 = cameraAt(Eigen::Vector3d(0.6, 0.0, 0.0));
  const Eigen::Vector3d p(0.5, 0.3, 6.0);
  // same distance from both cameras, but seen at level 0 and level 5: not the same corner
  const auto f1 = makeFeatures(rig, {project(*rig, T1, p, 0)});
  const auto f2 = makeFeatures(rig, {project(*rig, T2, p, 5)});
  EXPECT_FALSE(triangulateMatch({*f1, T1}, 0, {*f2, T2}, 0, OptimizerConfig{}).has_value());
}

TEST(MapPointCulling, RecentPointsAreJudgedByFoundRatioAndObservations) {
  MapPoint point(0, Eigen::Vector3d::Zero(), /*first keyframe*/ 10, 0);
  point.n_obs = 2;
  EXPECT_EQ(judgeRecentPoint(point, 11, 2, 0.25), RecentPointVerdict::KEEP_WATCHING);
  // two keyframes later still only two observations: culled (monocular rule: <= 2)
  EXPECT_EQ(judgeRecentPoint(point, 12, 2, 0.25), RecentPointVerdict::CULL);
  point.n_obs = 3;
  EXPECT_EQ(judgeRecentPoint(point, 12, 2, 0.25), RecentPointVerdict::KEEP_WATCHING);
  EXPECT_EQ(judgeRecentPoint(point, 12, 3, 0.25), RecentPointVerdict::CULL);  // with depth: <= 3
  EXPECT_EQ(judgeRecentPoint(point, 13, 2, 0.25), RecentPointVerdict::MATURE);
  // tracking looked for it 20 times and found it 4 times
  point.visible = 20;
  point.found = 4;
  EXPECT_EQ(judgeRecentPoint(point, 11, 2, 0.25), RecentPointVerdict::CULL);
  point.found = 5;
  EXPECT_EQ(judgeRecentPoint(point, 11, 2, 0.25), RecentPointVerdict::KEEP_WATCHING);
  point.bad = true;
  EXPECT_EQ(judgeRecentPoint(point, 11, 2, 0.25), RecentPointVerdict::CULL);
}

TEST(MapBookkeeping, APointLeftWithTwoObservationsIsCulled) {
  Map map;
  const auto rig = makeRig();
  const auto f = makeFeatures(rig, {{100, 100}, {200, 200}});
  const auto kf0 = makeKeyFrame(map, f, Eigen::Isometry3d::Identity());
  const auto kf1 = makeKeyFrame(map, f, Eigen::Isometry3d::Identity());
  const auto kf2 = makeKeyFrame(map, f, Eigen::Isometry3d::Identity());
  auto point = map.createMapPoint(Eigen::Vector3d(0, 0, 5), *kf0);
  map.addObservation(point, kf0, 0);
  map.addObservation(point, kf1, 0);
  map.addObservation(point, kf2, 0);
  EXPECT_EQ(point->n_obs, 3);
  EXPECT_EQ(kf1->map_points[0], point);
  map.eraseObservation(point, kf1);
  EXPECT_EQ(kf1->map_points[0], nullptr);
  EXPECT_TRUE(point->bad);  // two observations left
  EXPECT_EQ(kf0->map_points[0], nullptr);
  EXPECT_EQ(map.mapPointCount(), 0u);
}

TEST(MapBookkeeping, ReplacingADuplicateMovesItsObservations) {
  Map map;
  const auto rig = makeRig();
  const auto f = makeFeatures(rig, {{100, 100}, {200, 200}});
  const auto kf0 = makeKeyFrame(map, f, Eigen::Isometry3d::Identity());
  const auto kf1 = makeKeyFrame(map, f, Eigen::Isometry3d::Identity());
  const auto kf2 = makeKeyFrame(map, f, Eigen::Isometry3d::Identity());
  auto a = map.createMapPoint(Eigen::Vector3d(0, 0, 5), *kf0);
  auto b = map.createMapPoint(Eigen::Vector3d(0, 0, 5.01), *kf1);
  map.addObservation(a, kf0, 0);
  map.addObservation(a, kf1, 1);
  map.addObservation(b, kf1, 0);
  map.addObservation(b, kf2, 0);
  map.replace(a, b);
  EXPECT_TRUE(a->bad);
  EXPECT_EQ(resolve(a), b);
  EXPECT_EQ(kf0->map_points[0], b);
  EXPECT_EQ(kf1->map_points[1], nullptr);  // kf1 already saw b at keypoint 0
  EXPECT_EQ(kf1->map_points[0], b);
  EXPECT_EQ(b->observations.size(), 3u);
  EXPECT_EQ(map.mapPointCount(), 1u);
}

TEST(KeyFrameCulling, AKeyFrameWhosePointsOthersSeeIsRedundant) {
  Map map;
  const auto rig = makeRig();
  std::vector<Keypoint> kps;
  for (int i = 0; i < 20; ++i) {
    kps.push_back({50.0 + 25.0 * i, 100.0, 1, 5.0f});  // close points with depth
  }
  const auto f = makeFeatures(rig, kps);
  std::vector<std::shared_ptr<KeyFrame>> kfs;
  for (int k = 0; k < 5; ++k) {
    kfs.push_back(makeKeyFrame(map, f, Eigen::Isometry3d::Identity()));
  }
  // every point of kf1 is seen by kf0, kf2 and kf3 at the same level; kf4 sees only half of them
  for (int i = 0; i < 20; ++i) {
    auto point = map.createMapPoint(Eigen::Vector3d(0, 0, 5), *kfs[1]);
    for (int k = 0; k < 4; ++k) {
      map.addObservation(point, kfs[static_cast<size_t>(k)], static_cast<size_t>(i));
    }
    if (i % 2 == 0) {
      map.addObservation(point, kfs[4], static_cast<size_t>(i));
    }
  }
  const double close = rig->close_depth;
  EXPECT_TRUE(isRedundant(*kfs[1], 0.9, close));
  // kf4's points are seen by four others too; a keyframe with half its points unique is not redundant
  auto unique_features = makeFeatures(rig, kps, 8);
  auto lonely = makeKeyFrame(map, unique_features, Eigen::Isometry3d::Identity());
  for (int i = 0; i < 20; ++i) {
    auto point = map.createMapPoint(Eigen::Vector3d(0, 0, 5), *lonely);
    map.addObservation(point, lonely, static_cast<size_t>(i));
    if (i % 2 == 0) {
      for (int k = 0; k < 3; ++k) {
        map.addObservation(point, kfs[static_cast<size_t>(k)], static_cast<size_t>(i));  // kfs' slots are reused: fine here
      }
    }
  }
  EXPECT_FALSE(isRedundant(*lonely, 0.9, close));
  // points far beyond the close threshold do not count for a keyframe with depth
  std::vector<Keypoint> far = kps;
  for (auto& k : far) {
    k.depth = static_cast<float>(close * 2.0);
  }
  auto far_kf = makeKeyFrame(map, makeFeatures(rig, far, 9), Eigen::Isometry3d::Identity());
  for (int i = 0; i < 20; ++i) {
    auto point = map.createMapPoint(Eigen::Vector3d(0, 0, 5), *far_kf);
    map.addObservation(point, far_kf, static_cast<size_t>(i));
    for (int k = 0; k < 3; ++k) {
      map.addObservation(point, kfs[static_cast<size_t>(k)], static_cast<size_t>(i));
    }
  }
  EXPECT_FALSE(isRedundant(*far_kf, 0.9, close));
  EXPECT_TRUE(isRedundant(*far_kf, 0.9, close * 3.0));  // the same points counted as close
}

// Two keyframes seeing only far points (150-300 m: the scenery behind a blade) or near ones (4-8
// m: a blade), the second's view as seen from 0.5 m below where the altimeter puts it (a map that
// drifted with the camera): the far view fixes that height poorly and the altimeter's prior wins;
// the near view fixes it well and wins over the prior. Returns the second keyframe's height.
double heightAfterBundleAdjustment(bool with_prior, double near, double far) {
  Map map;
  DepthConfig exact_depth;
  exact_depth.bf = 400.0;  // as the scene and true depth profiles trust it
  const auto rig = std::make_shared<const CameraRig>(PinholeCamera(640, 360, 374.67, 374.67, 320.5, 180.5), exact_depth);
  const Eigen::Vector3d up(0.0, -1.0, 0.0);  // the camera's y points down
  const Eigen::Vector3d altimeter_centre(0.5, -1.0, 0.0);
  const Eigen::Isometry3d T0 = cameraAt(Eigen::Vector3d::Zero());
  const Eigen::Isometry3d T1 = cameraAt(altimeter_centre - 0.5 * up);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Eigen::Vector3d> points;
  std::vector<Keypoint> kps0, kps1;
  while (points.size() < 60) {
    const double z = near + (far - near) * u(rng);
    const Eigen::Vector3d pw((40.0 + 560.0 * u(rng) - rig->cx) / rig->fx * z,
                             (40.0 + 280.0 * u(rng) - rig->cy) / rig->fy * z, z);
    points.push_back(pw);
    kps0.push_back(project(*rig, T0, pw, 0, true));  // the first keyframe's depth fixes the scale
    kps1.push_back(project(*rig, T1, pw));
  }
  auto kf0 = makeKeyFrame(map, makeFeatures(rig, kps0, 1), T0);
  auto kf1 = makeKeyFrame(map, makeFeatures(rig, kps1, 2), T1);
  for (size_t i = 0; i < points.size(); ++i) {
    auto point = map.createMapPoint(points[i], *kf0);
    map.addObservation(point, kf0, i);
    map.addObservation(point, kf1, i);
    point->computeDistinctiveDescriptor();
    point->updateNormalAndDepth();
  }
  map.updateConnections(kf0, 15);
  map.updateConnections(kf1, 15);
  if (with_prior) {
    CentrePrior prior;
    prior.centre = altimeter_centre;
    prior.sqrt_information = up * up.transpose() / 0.02;
    kf1->height_prior = prior;
  }
  std::unique_lock<std::mutex> lock(map.mutex());
  localBundleAdjustment(kf1, map, lock, MappingConfig{}, OptimizerConfig{});
  return up.dot(kf1->cameraCenter());
}

TEST(LocalBundleAdjustment, TheAltimetersHeightPriorOutweighsFarSceneryNotANearView) {
  EXPECT_NEAR(heightAfterBundleAdjustment(false, 150.0, 300.0), 0.5, 0.05) << "without the prior: the view's height";
  EXPECT_NEAR(heightAfterBundleAdjustment(true, 150.0, 300.0), 1.0, 0.1) << "far scenery: the altimeter's height";
  EXPECT_NEAR(heightAfterBundleAdjustment(true, 4.0, 8.0), 0.5, 0.1) << "a near view: its own height";
}

TEST(KeyFrameCulling, CullingAKeyFrameHandsItsChildrenOnAndKeepsItsPose) {
  Map map;
  const auto rig = makeRig();
  std::vector<Keypoint> kps;
  for (int i = 0; i < 30; ++i) {
    kps.push_back({30.0 + 19.0 * i, 120.0});
  }
  const auto f = makeFeatures(rig, kps);
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  std::vector<std::shared_ptr<KeyFrame>> kfs;
  for (int k = 0; k < 4; ++k) {
    pose.translation() = Eigen::Vector3d(0.1 * k, 0, 0);
    kfs.push_back(makeKeyFrame(map, f, pose));
  }
  // kf0..kf3 all share the first 20 points; kf2 and kf3 share 10 more
  for (int i = 0; i < 30; ++i) {
    auto point = map.createMapPoint(Eigen::Vector3d(0, 0, 5), *kfs[0]);
    for (int k = (i < 20 ? 0 : 2); k < 4; ++k) {
      map.addObservation(point, kfs[static_cast<size_t>(k)], static_cast<size_t>(i));
    }
  }
  for (const auto& kf : kfs) {
    map.updateConnections(kf, 15);
  }
  // kf1's parent is kf0; make kf1 the parent of kf2 and kf3 for the test
  for (size_t k = 2; k < 4; ++k) {
    if (kfs[k]->parent) {
      kfs[k]->parent->children.erase(kfs[k]->id);
    }
    kfs[k]->parent = kfs[1];
    kfs[1]->children[kfs[k]->id] = kfs[k];
  }
  const Eigen::Isometry3d kf1_pose = kfs[1]->pose();
  map.setBad(kfs[1]);
  EXPECT_TRUE(kfs[1]->bad);
  EXPECT_EQ(map.keyFrameCount(), 3u);
  EXPECT_TRUE(kfs[1]->map_points.empty());   // its points forgot it ...
  EXPECT_EQ(kfs[1]->features->size(), 0u);   // ... and its features are released
  EXPECT_EQ(kfs[0]->map_points[0]->observations.count(kfs[1]->id), 0u);
  // the first child goes to kf0 (the candidate it is covisible with), the other to its most
  // covisible re-parented sibling
  ASSERT_TRUE(kfs[2]->parent && kfs[3]->parent);
  EXPECT_FALSE(kfs[2]->parent->bad);
  EXPECT_FALSE(kfs[3]->parent->bad);
  EXPECT_TRUE((kfs[2]->parent == kfs[0] && kfs[3]->parent == kfs[2]) ||
              (kfs[3]->parent == kfs[0] && kfs[2]->parent == kfs[3]));
  EXPECT_EQ(kfs[0]->weight(kfs[1]->id), 0);
  // the culled keyframe's pose is still composable through its parent
  EXPECT_LT((kfs[1]->resolvedPose().matrix() - kf1_pose.matrix()).norm(), 1e-12);
  kfs[0]->setPose(Eigen::Isometry3d(Eigen::Translation3d(0, 0, 1)));
  EXPECT_NEAR(kfs[1]->resolvedPose().translation().z(), 1.0, 1e-12);
  // the first keyframe is never culled
  map.setBad(kfs[0]);
  EXPECT_FALSE(kfs[0]->bad);
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
