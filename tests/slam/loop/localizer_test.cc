#include "slam/loop/localizer.h"

#include <gtest/gtest.h>

#include <algorithm>

#include "plane_scene.h"
#include "slam/io/error.h"

namespace loopbench::loop {
namespace {

TEST(Localizer, FindsTheKeyframeAndThePoseFromItsLandmarks) {
  odometry::GlobalMap map;
  std::int64_t next_id = 0;
  for (int k = 0; k < 5; ++k) {
    const geometry::Rigid3d world_from_keyframe(Eigen::Quaterniond(Eigen::AngleAxisd(0.5 * k, Eigen::Vector3d::UnitY())),
                                                Eigen::Vector3d(3.0 * k, 0, 1.0 * k));
    testing::AddPlaneKeyframe(&map, k, world_from_keyframe, 100 + static_cast<std::uint64_t>(k), 4.0, &next_id);
  }
  const geometry::Rigid3d keyframe_from_current = testing::SmallViewChange(5, 0.2, 0.3);
  const geometry::Rigid3d world_from_current = map.keyframes()[3].world_from_cam * keyframe_from_current;
  const cv::Mat current =
      testing::Warp(map.keyframes()[3].left, testing::PlaneHomography(keyframe_from_current.Inverse(), 4.0));

  const LoopVerifier verifier(VerifyOptions{}, CornerMatcherOptions{}, testing::PlaneCamera());
  Localizer localizer(LocalizeOptions{}, &verifier);
  const LocalizeResult result = localizer.Localize(current, map, 9);
  ASSERT_TRUE(result.success) << result.message;
  EXPECT_EQ(result.keyframe_index, 3);
  // The cheap score puts it among the verified few.
  EXPECT_NE(std::find(result.candidates.begin(), result.candidates.end(), 3), result.candidates.end());
  EXPECT_LT((result.verification.world_from_cam.translation - world_from_current.translation).norm(), 0.02);

  // An image of no keyframe: nothing verifies.
  const LocalizeResult lost = localizer.Localize(testing::TexturedImage(320, 240, 999), map, 9);
  EXPECT_FALSE(lost.success);
  EXPECT_FALSE(lost.message.empty());
  EXPECT_FALSE(localizer.Localize(current, odometry::GlobalMap{}, 9).success);

  // A verified pose with fewer inliers than the localizer's own bound is no relocalization.
  LocalizeOptions strict;
  strict.min_inliers = result.verification.num_inliers + 1;
  const LocalizeResult too_weak = Localizer(strict, &verifier).Localize(current, map, 9);
  EXPECT_FALSE(too_weak.success);
  EXPECT_NE(too_weak.message.find("loop.localize.min_inliers"), std::string::npos) << too_weak.message;
  strict.min_inliers = result.verification.num_inliers;
  EXPECT_TRUE(Localizer(strict, &verifier).Localize(current, map, 9).success);
}

TEST(LocalizeOptions, ReadsKnownKeysAndRejectsUnknownOnes) {
  EXPECT_EQ(ReadLocalizeOptions(nlohmann::json{{"num_candidates", 5}}, "c.json").num_candidates, 5);
  EXPECT_EQ(ReadLocalizeOptions(ToJson(LocalizeOptions{}), "c.json").thumbnail_width_px, 32);
  EXPECT_THROW(ReadLocalizeOptions(nlohmann::json{{"candidates", 5}}, "c.json"), InputError);
  EXPECT_THROW(ReadLocalizeOptions(nlohmann::json{{"num_candidates", 0}}, "c.json"), InputError);
  EXPECT_EQ(ReadLocalizeOptions(nlohmann::json{{"min_inliers", 30}}, "c.json").min_inliers, 30);
  EXPECT_THROW(ReadLocalizeOptions(nlohmann::json{{"min_inliers", -1}}, "c.json"), InputError);
}

}  // namespace
}  // namespace loopbench::loop
