// ORB extraction (count, spread, pyramid levels), the keypoint grid, depth per keypoint, and the
// configuration loader.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include <cmath>
#include <limits>
#include <set>
#include <stdexcept>

#include "wind_turbine_inspection/slam/features.h"
#include "wind_turbine_inspection/slam/orb_extractor.h"
#include "wind_turbine_inspection/slam/slam_config.h"

using namespace wti::slam;

namespace {

cv::Mat texture(int width, int height, unsigned seed) {
  cv::Mat image(height, width, CV_8UC1, cv::Scalar(128));
  cv::RNG rng(seed);
  for (int i = 0; i < 1500; ++i) {
    const cv::Point centre(rng.uniform(0, width), rng.uniform(0, height));
    const int grey = rng.uniform(0, 256);
    if (i % 2 == 0) {
      cv::circle(image, centre, rng.uniform(2, 12), cv::Scalar(grey), cv::FILLED, cv::LINE_AA);
    } else {
      const cv::Point size(rng.uniform(3, 20), rng.uniform(3, 20));
      cv::rectangle(image, centre, centre + size, cv::Scalar(grey), cv::FILLED);
    }
  }
  cv::GaussianBlur(image, image, cv::Size(3, 3), 0.8);
  return image;
}

std::shared_ptr<const CameraRig> makeRig(int w = 640, int h = 360) {
  return std::make_shared<const CameraRig>(PinholeCamera(w, h, 374.67, 374.67, w / 2.0, h / 2.0), DepthConfig{});
}

}  // namespace

TEST(OrbExtractor, ExtractsAboutTheRequestedNumberSpreadOverTheImageAndThePyramid) {
  const cv::Mat image = texture(640, 360, 1);
  OrbExtractor extractor(OrbConfig{});
  std::vector<cv::KeyPoint> keypoints;
  cv::Mat descriptors;
  extractor.extract(image, keypoints, descriptors);
  EXPECT_GT(keypoints.size(), 900u);
  EXPECT_LE(keypoints.size(), 1000u);
  EXPECT_EQ(descriptors.rows, static_cast<int>(keypoints.size()));
  EXPECT_EQ(descriptors.cols, 32);
  std::set<int> levels;
  std::set<int> cells;  // a 8 x 4 grid over the image: all of it is covered
  for (const auto& kp : keypoints) {
    levels.insert(kp.octave);
    cells.insert(static_cast<int>(kp.pt.x / 80) + 8 * static_cast<int>(kp.pt.y / 90));
    EXPECT_GE(kp.pt.x, 15.0f);
    EXPECT_LT(kp.pt.x, 625.0f);
  }
  EXPECT_EQ(levels.size(), 8u);
  EXPECT_EQ(cells.size(), 32u);
}

TEST(OrbExtractor, AFlatImageGivesNoFeatures) {
  OrbExtractor extractor(OrbConfig{});
  std::vector<cv::KeyPoint> keypoints;
  cv::Mat descriptors;
  extractor.extract(cv::Mat(360, 640, CV_8UC1, cv::Scalar(0)), keypoints, descriptors);
  EXPECT_TRUE(keypoints.empty());
  EXPECT_EQ(descriptors.rows, 0);
}

TEST(OrbExtractor, GridAndQuadtreeKeepTheStrongestAndAtMostN) {
  std::vector<cv::KeyPoint> corners;
  for (int i = 0; i < 400; ++i) {
    corners.emplace_back(static_cast<float>(i % 40) * 10.0f + 1.0f, static_cast<float>(i / 40) * 10.0f + 1.0f, 7.0f,
                         -1.0f, static_cast<float>(i % 7));
  }
  corners.emplace_back(5.0f, 5.0f, 7.0f, -1.0f, 100.0f);
  for (const bool quadtree : {false, true}) {
    const auto kept = quadtree ? distributeQuadtree(corners, 0, 400, 0, 100, 50) : distributeGrid(corners, 400, 100, 50, 5.0);
    EXPECT_LE(kept.size(), 50u);
    EXPECT_GE(kept.size(), 45u);
    bool strongest = false;
    for (const auto& kp : kept) {
      strongest = strongest || kp.response == 100.0f;
    }
    EXPECT_TRUE(strongest) << (quadtree ? "quadtree" : "grid");
  }
  // many corners at one pixel cannot split a quadtree forever
  std::vector<cv::KeyPoint> same(100, cv::KeyPoint(10.0f, 10.0f, 7.0f));
  EXPECT_EQ(distributeQuadtree(same, 0, 100, 0, 100, 10).size(), 1u);
}

TEST(Features, DepthIsReadPerKeypointAndInvalidReadingsMeanNone) {
  const cv::Mat image = texture(640, 360, 2);
  OrbExtractor extractor(OrbConfig{});
  const auto rig = makeRig();
  cv::Mat depth(360, 640, CV_32FC1, cv::Scalar(4.0f));
  depth(cv::Rect(0, 0, 160, 360)).setTo(std::numeric_limits<float>::quiet_NaN());
  depth(cv::Rect(160, 0, 160, 360)).setTo(0.0f);
  depth(cv::Rect(320, 0, 160, 360)).setTo(std::numeric_limits<float>::infinity());
  const auto f = extractFeatures(image, depth, extractor, rig);
  ASSERT_GT(f->size(), 500u);
  int with = 0;
  for (size_t i = 0; i < f->size(); ++i) {
    const float x = f->keypoints[i].pt.x;
    if (x < 478.0f) {
      EXPECT_FALSE(f->hasDepth(i)) << x;
    } else if (x > 482.0f) {
      ASSERT_TRUE(f->hasDepth(i)) << x;
      EXPECT_FLOAT_EQ(f->depth[i], 4.0f);
      EXPECT_NEAR(f->u_right[i], f->keypoints_un[i].pt.x - rig->bf / 4.0, 1e-4);
      ++with;
    }
  }
  EXPECT_GE(f->depth_count, with);
  EXPECT_GT(with, 50);
  // a frame without depth at all
  const auto none = extractFeatures(image, cv::Mat(), extractor, rig);
  EXPECT_EQ(none->depth_count, 0);
}

TEST(Features, RejectsImagesAndDepthsOfTheWrongKind) {
  OrbExtractor extractor(OrbConfig{});
  const auto rig = makeRig();
  const cv::Mat image = texture(640, 360, 3);
  EXPECT_THROW(extractFeatures(cv::Mat(360, 640, CV_32FC1), cv::Mat(), extractor, rig), std::invalid_argument);
  EXPECT_THROW(extractFeatures(texture(320, 180, 3), cv::Mat(), extractor, rig), std::invalid_argument);
  EXPECT_THROW(extractFeatures(image, cv::Mat(180, 320, CV_32FC1, cv::Scalar(1.0f)), extractor, rig),
               std::invalid_argument);
  EXPECT_THROW(extractFeatures(image, cv::Mat(360, 640, CV_16UC1, cv::Scalar(1000)), extractor, rig),
               std::invalid_argument);
}

TEST(Features, TheGridFindsExactlyTheKeypointsInAWindow) {
  const cv::Mat image = texture(640, 360, 4);
  OrbExtractor extractor(OrbConfig{});
  const auto f = extractFeatures(image, cv::Mat(), extractor, makeRig());
  for (const auto& [x, y, r] : std::vector<std::tuple<float, float, float>>{{320, 180, 10}, {20, 20, 30}, {600, 340, 4}}) {
    const auto found = f->inArea(x, y, r, 1, 3);
    std::set<size_t> expected;
    for (size_t i = 0; i < f->size(); ++i) {
      const auto& kp = f->keypoints_un[i];
      if (std::fabs(kp.pt.x - x) < r && std::fabs(kp.pt.y - y) < r && kp.octave >= 1 && kp.octave <= 3) {
        expected.insert(i);
      }
    }
    EXPECT_EQ(std::set<size_t>(found.begin(), found.end()), expected);
  }
}

TEST(Features, ThumbnailsRankTheSameViewAboveAnother) {
  OrbExtractor extractor(OrbConfig{});
  const auto rig = makeRig();
  const cv::Mat a = texture(640, 360, 5);
  cv::Mat a_shifted;
  const cv::Mat shift = (cv::Mat_<double>(2, 3) << 1, 0, 4, 0, 1, 3);
  cv::warpAffine(a, a_shifted, shift, a.size(), cv::INTER_LINEAR,
                 cv::BORDER_REFLECT);
  const auto fa = extractFeatures(a, cv::Mat(), extractor, rig);
  const auto fb = extractFeatures(a_shifted, cv::Mat(), extractor, rig);
  const auto fc = extractFeatures(texture(640, 360, 6), cv::Mat(), extractor, rig);
  EXPECT_GT(thumbnailSimilarity(fa->thumbnail, fb->thumbnail), 0.8);
  EXPECT_LT(thumbnailSimilarity(fa->thumbnail, fc->thumbnail), 0.5);
  const auto black = extractFeatures(cv::Mat(360, 640, CV_8UC1, cv::Scalar(0)), cv::Mat(), extractor, rig);
  EXPECT_TRUE(black->thumbnail.empty());
  EXPECT_EQ(thumbnailSimilarity(black->thumbnail, fa->thumbnail), -1.0);
}

TEST(SlamConfig, DefaultsAreValidAndAYamlFileOverridesSome) {
  EXPECT_NO_THROW(validate(SlamConfig{}));
  const auto config = parseSlamConfig(
      "# comment\norb:\n  n_features: 800  # a comment: with a colon\ndepth:\n  use_depth_after_init: false # and: more\n"
      "  bf: 60\nmapping:\n  threaded: true\n");
  EXPECT_EQ(config.orb.n_features, 800);
  EXPECT_FALSE(config.depth.use_depth_after_init);
  EXPECT_DOUBLE_EQ(config.depth.bf, 60.0);
  EXPECT_TRUE(config.mapping.threaded);
  EXPECT_EQ(config.orb.n_levels, 8);  // untouched: the default
  EXPECT_NO_THROW(parseSlamConfig(""));
}

TEST(SlamConfig, TheShippedFileHoldsTheDefaults) {
  const SlamConfig shipped = loadSlamConfig(std::string(WTI_SOURCE_DIR) + "/config/slam.yaml");
  const SlamConfig d;
  EXPECT_EQ(shipped.orb.n_features, d.orb.n_features);
  EXPECT_DOUBLE_EQ(shipped.orb.scale_factor, d.orb.scale_factor);
  EXPECT_EQ(shipped.orb.use_quadtree, d.orb.use_quadtree);
  EXPECT_DOUBLE_EQ(shipped.depth.bf, d.depth.bf);
  EXPECT_DOUBLE_EQ(shipped.depth.th_depth, d.depth.th_depth);
  EXPECT_DOUBLE_EQ(shipped.depth.max_depth_variation, d.depth.max_depth_variation);
  EXPECT_EQ(shipped.depth.use_depth_after_init, d.depth.use_depth_after_init);
  EXPECT_EQ(shipped.tracking.max_frames_between_keyframes, d.tracking.max_frames_between_keyframes);
  EXPECT_DOUBLE_EQ(shipped.tracking.local_map_radius, d.tracking.local_map_radius);
  EXPECT_EQ(shipped.tracking.reset_if_lost_with_keyframes, d.tracking.reset_if_lost_with_keyframes);
  EXPECT_EQ(shipped.mapping.threaded, d.mapping.threaded);
  EXPECT_EQ(shipped.mapping.ba_max_local_keyframes, d.mapping.ba_max_local_keyframes);
  EXPECT_DOUBLE_EQ(shipped.mapping.redundant_ratio, d.mapping.redundant_ratio);
  EXPECT_EQ(shipped.relocalisation.candidates, d.relocalisation.candidates);
  EXPECT_DOUBLE_EQ(shipped.optimizer.chi2_stereo, d.optimizer.chi2_stereo);
  // the close threshold puts the paper's D = 10 m among the close points on both cameras
  EXPECT_GT(d.depth.bf * d.depth.th_depth / 537.29, 10.0);
  EXPECT_GT(d.depth.bf * d.depth.th_depth / 374.67, 10.0);
}

TEST(SlamConfig, UnknownKeysWrongTypesAndBadValuesAreRejectedByName) {
  auto message = [](const std::string& yaml) {
    try {
      parseSlamConfig(yaml, "test.yaml");
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_NE(message("orb:\n  n_featurs: 800\n").find("orb.n_featurs: unknown key"), std::string::npos);
  EXPECT_NE(message("orbs:\n  n_features: 800\n").find("orbs: unknown section"), std::string::npos);
  EXPECT_NE(message("orb:\n  n_features: many\n").find("orb.n_features: expected an integer"), std::string::npos);
  EXPECT_NE(message("depth:\n  use_depth_after_init: 3\n").find("expected true or false"), std::string::npos);
  EXPECT_NE(message("orb:\n  scale_factor: 0.5\n").find("orb.scale_factor"), std::string::npos);
  EXPECT_NE(message("orb: [1, 2]\n").find("expected a mapping"), std::string::npos);
  EXPECT_THROW(loadSlamConfig("/nonexistent/slam.yaml"), std::runtime_error);
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
