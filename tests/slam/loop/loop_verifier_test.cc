#include "slam/loop/loop_verifier.h"

#include <gtest/gtest.h>

#include "plane_scene.h"
#include "slam/io/error.h"

namespace loopbench::loop {
namespace {

constexpr double kDepthM = 4.0;

using Scene = testing::PlaneRevisit;

Scene MakeScene() {
  const geometry::Rigid3d world_from_keyframe(Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitY())),
                                              Eigen::Vector3d(1, 0.2, -3));
  return testing::MakePlaneRevisit(world_from_keyframe, 5, kDepthM, testing::SmallViewChange(6, 0.3, 0.4));
}

TEST(LoopVerifier, RecoversTheRevisitPoseThroughTheCornerMatcher) {
  const Scene scene = MakeScene();
  const LoopVerifier verifier(VerifyOptions{}, CornerMatcherOptions{}, testing::PlaneCamera());
  const VerifyResult result = verifier.Verify(scene.current, scene.map.keyframes()[0], scene.map, std::nullopt, 42);
  ASSERT_TRUE(result.success) << result.message;
  EXPECT_GE(result.num_inliers, 40);
  EXPECT_EQ(result.inlier_landmark_ids.size(), static_cast<size_t>(result.num_inliers));
  EXPECT_LT((result.world_from_cam.translation - scene.world_from_current.translation).norm(), 0.02);
  EXPECT_LT(geometry::RotationAngleRad(result.world_from_cam.rotation.inverse() * scene.world_from_current.rotation),
            0.3 * M_PI / 180);
  // Deterministic: the same inputs give the same pose bit for bit.
  const VerifyResult again = verifier.Verify(scene.current, scene.map.keyframes()[0], scene.map, std::nullopt, 42);
  EXPECT_EQ(again.world_from_cam.translation, result.world_from_cam.translation);
  EXPECT_EQ(again.num_inliers, result.num_inliers);
}

TEST(LoopVerifier, RejectsAnUnrelatedImage) {
  const Scene scene = MakeScene();
  const LoopVerifier verifier(VerifyOptions{}, CornerMatcherOptions{}, testing::PlaneCamera());
  const VerifyResult result =
      verifier.Verify(testing::TexturedImage(320, 240, 77), scene.map.keyframes()[0], scene.map, std::nullopt, 1);
  EXPECT_FALSE(result.success);
  EXPECT_FALSE(result.message.empty());
}

// Exact correspondences (the homography of each keyframe corner), so the checks after RANSAC
// are tested without the matcher.
std::vector<PointMatch> ExactMatches(const Scene& scene) {
  const geometry::Rigid3d current_from_keyframe =
      scene.world_from_current.Inverse() * scene.map.keyframes()[0].world_from_cam;
  const cv::Matx33d h = testing::PlaneHomography(current_from_keyframe, kDepthM);
  std::vector<PointMatch> matches;
  for (const auto& c : scene.map.keyframes()[0].corners_px) {
    // 0.4 px off the keyframe corner: within max_corner_distance_px, as the matcher's corners are.
    matches.push_back({c + cv::Point2f(0.4f, 0), testing::Apply(h, c), MatchOrigin::kKlt});
  }
  return matches;
}

TEST(LoopVerifier, ExactCorrespondencesGiveTheExactPoseAndTheChecksApply) {
  const Scene scene = MakeScene();
  const auto matches = ExactMatches(scene);
  VerifyOptions options;
  const LoopVerifier verifier(options, CornerMatcherOptions{}, testing::PlaneCamera());
  const VerifyResult exact = verifier.VerifyMatches(matches, scene.map.keyframes()[0], scene.map, std::nullopt, 3);
  ASSERT_TRUE(exact.success) << exact.message;
  EXPECT_EQ(exact.num_correspondences, static_cast<int>(matches.size()));
  EXPECT_EQ(exact.num_inliers, static_cast<int>(matches.size()));
  EXPECT_LT((exact.world_from_cam.translation - scene.world_from_current.translation).norm(), 1e-4);

  // A prior 1 m away fails the consistency bound, one 5 cm away passes.
  options.max_position_jump_m = 0.5;
  options.max_rotation_jump_deg = 5;
  const LoopVerifier bounded(options, CornerMatcherOptions{}, testing::PlaneCamera());
  geometry::Rigid3d prior = scene.world_from_current;
  prior.translation.x() += 1.0;
  const VerifyResult far = bounded.VerifyMatches(matches, scene.map.keyframes()[0], scene.map, prior, 3);
  EXPECT_FALSE(far.success);
  EXPECT_NEAR(far.position_jump_m, 1.0, 1e-3);
  prior.translation.x() -= 0.95;
  EXPECT_TRUE(bounded.VerifyMatches(matches, scene.map.keyframes()[0], scene.map, prior, 3).success);
  prior.rotation = prior.rotation * Eigen::Quaterniond(Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitX()));
  const VerifyResult turned = bounded.VerifyMatches(matches, scene.map.keyframes()[0], scene.map, prior, 3);
  EXPECT_FALSE(turned.success);
  EXPECT_NEAR(turned.rotation_jump_deg, 0.2 * 180 / M_PI, 0.05);

  // Too few correspondences for min_inliers.
  options = VerifyOptions{};
  options.min_inliers = static_cast<int>(matches.size()) + 1;
  const LoopVerifier greedy(options, CornerMatcherOptions{}, testing::PlaneCamera());
  EXPECT_FALSE(greedy.VerifyMatches(matches, scene.map.keyframes()[0], scene.map, std::nullopt, 3).success);
}

TEST(LoopVerifier, FindsLandmarksById) {
  const Scene scene = MakeScene();
  ASSERT_NE(FindLandmark(scene.map, 3), nullptr);
  EXPECT_EQ(FindLandmark(scene.map, 3)->id, 3);
  EXPECT_EQ(FindLandmark(scene.map, -1), nullptr);
  EXPECT_EQ(FindLandmark(scene.map, 1 << 30), nullptr);
  odometry::GlobalMap shifted;  // ids not equal to positions
  auto landmarks = scene.map.landmarks();
  for (auto& l : landmarks) l.id += 1000;
  shifted.AddLandmarks(landmarks);
  ASSERT_NE(FindLandmark(shifted, 1005), nullptr);
  EXPECT_EQ(FindLandmark(shifted, 1005)->keyframe_px, landmarks[5].keyframe_px);
}

TEST(VerifyOptions, ReadsKnownKeysAndRejectsUnknownOnes) {
  const VerifyOptions options = ReadVerifyOptions(nlohmann::json{{"min_inliers", 30}, {"max_position_jump_m", 2.0}}, "c.json");
  EXPECT_EQ(options.min_inliers, 30);
  EXPECT_EQ(ReadVerifyOptions(ToJson(options), "c.json").max_position_jump_m, 2.0);
  EXPECT_THROW(ReadVerifyOptions(nlohmann::json{{"min_inlier", 30}}, "c.json"), InputError);
  try {
    ReadVerifyOptions(nlohmann::json{{"minimal_solver", "epnp"}}, "c.json");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.place(), "loop.verify.minimal_solver");
  }
}

}  // namespace
}  // namespace loopbench::loop
