#include "slam/loop/corner_loop_pose.h"

#include <gtest/gtest.h>

#include <cmath>

#include "slam/io/error.h"
#include "tests/slam/loop/plane_scene.h"

namespace loopbench::loop {
namespace {

// A textured wall 2.5 m in front of the match camera; its right image is the left one shifted
// by the disparity fx B / Z, the query image the plane's homography warp from a camera yawed by
// 12 deg and stepped aside.
struct WallPair {
  geometry::StereoRig rig;
  cv::Mat match_left, match_right, query_left;
  geometry::Rigid3d query_from_match;
};

WallPair MakeWallPair(std::uint64_t seed) {
  constexpr double kDepthM = 2.5;
  WallPair pair;
  pair.rig.camera = testing::PlaneCamera();
  pair.rig.baseline_m = 0.12;
  pair.match_left = testing::TexturedImage(320, 240, seed);
  const double disparity_px = pair.rig.DisparityPx(kDepthM);
  pair.match_right = testing::Warp(pair.match_left, cv::Matx33d(1, 0, -disparity_px, 0, 1, 0, 0, 0, 1));
  const geometry::Rigid3d match_from_query = testing::SmallViewChange(12, 0.25, 0.2);
  pair.query_from_match = match_from_query.Inverse();
  pair.query_left = testing::Warp(pair.match_left, testing::PlaneHomography(pair.query_from_match, kDepthM));
  return pair;
}

TEST(CornerLoopPose, RecoversAKnownRelativePose) {
  const WallPair pair = MakeWallPair(21);
  const CornerLoopPose pose =
      EstimateCornerLoopPose(pair.match_left, pair.match_right, pair.query_left, pair.rig, CornerLoopPoseOptions{}, 5);
  ASSERT_TRUE(pose.success) << pose.message;
  EXPECT_EQ(pose.message, "ok (corner pose)");
  EXPECT_GE(pose.inliers, 40);
  EXPECT_LT(pose.rms_px, 1.0);
  // Stereo depth from a 1-D KLT at 320x240: centimetres at 2.5 m.
  EXPECT_LT((pose.query_from_match.translation - pair.query_from_match.translation).norm(), 0.05);
  EXPECT_LT(geometry::RotationAngleRad(pose.query_from_match.rotation.conjugate() * pair.query_from_match.rotation) * 180 / M_PI,
            1.0);
  // Deterministic for a stream.
  const CornerLoopPose again =
      EstimateCornerLoopPose(pair.match_left, pair.match_right, pair.query_left, pair.rig, CornerLoopPoseOptions{}, 5);
  EXPECT_EQ(again.inliers, pose.inliers);
  EXPECT_EQ(again.query_from_match.translation, pose.query_from_match.translation);
}

TEST(CornerLoopPose, FailsWithAReasonOnUnrelatedOrFlatImages) {
  const WallPair pair = MakeWallPair(21);
  const cv::Mat other = testing::TexturedImage(320, 240, 99);
  const CornerLoopPose unrelated =
      EstimateCornerLoopPose(pair.match_left, pair.match_right, other, pair.rig, CornerLoopPoseOptions{}, 5);
  EXPECT_FALSE(unrelated.success);
  EXPECT_EQ(unrelated.message.rfind("corner pose: ", 0), 0u) << unrelated.message;
  const cv::Mat flat(240, 320, CV_8UC1, cv::Scalar(120));
  const CornerLoopPose blank = EstimateCornerLoopPose(flat, flat, flat, pair.rig, CornerLoopPoseOptions{}, 5);
  EXPECT_FALSE(blank.success);
  // Bounds the inliers cannot meet make it fail too.
  CornerLoopPoseOptions strict;
  strict.min_inliers = 100000;
  EXPECT_FALSE(EstimateCornerLoopPose(pair.match_left, pair.match_right, pair.query_left, pair.rig, strict, 5).success);
}

TEST(CornerLoopPoseOptions, ReadsKnownKeysAndRejectsUnknownOnes) {
  const CornerLoopPoseOptions options =
      ReadCornerLoopPoseOptions({{"enabled", false}, {"min_inliers", 30}}, "loop.appearance.corner_pose", "config.json");
  EXPECT_FALSE(options.enabled);
  EXPECT_EQ(options.min_inliers, 30);
  EXPECT_EQ(options.max_rms_px, CornerLoopPoseOptions{}.max_rms_px);
  EXPECT_THROW(ReadCornerLoopPoseOptions({{"min_inlier", 30}}, "loop.appearance.corner_pose", "config.json"), InputError);
  EXPECT_THROW(ReadCornerLoopPoseOptions({{"min_inlier_ratio", 2}}, "loop.appearance.corner_pose", "config.json"), InputError);
  EXPECT_EQ(ToJson(ReadCornerLoopPoseOptions(ToJson(options), "p", "x")), ToJson(options));
  // The matcher's KLT runs on the base level only unless asked otherwise; the rest of the
  // matcher keeps its own defaults.
  EXPECT_EQ(options.matcher.klt_pyramid_levels, 0);
  EXPECT_EQ(options.matcher.klt_warp, CornerMatcherOptions{}.klt_warp);
  EXPECT_EQ(ReadCornerLoopPoseOptions({{"klt_pyramid_levels", 2}}, "p", "x").matcher.klt_pyramid_levels, 2);
  try {
    ReadCornerLoopPoseOptions({{"klt_pyramid_levels", 7}}, "loop.appearance.corner_pose", "config.json");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.place(), "loop.appearance.corner_pose.klt_pyramid_levels");
  }
}

}  // namespace
}  // namespace loopbench::loop
