#include "slam/loop/guided_ncc.h"

#include <gtest/gtest.h>

#include "plane_scene.h"
#include "slam/io/error.h"
#include "slam/loop/loop_verifier.h"


namespace loopbench::loop {
namespace {

constexpr double kDepthM = 4.0;

using Scene = testing::PlaneRevisit;

// The keyframe's plane seen from a view change (forward > 0: nearer, so larger).
Scene MakeScene(double yaw_deg, double side_m, double forward_m) {
  const geometry::Rigid3d world_from_keyframe(Eigen::Quaterniond(Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitY())),
                                              Eigen::Vector3d(0.5, 0.1, -2));
  return testing::MakePlaneRevisit(world_from_keyframe, 11, kDepthM, testing::SmallViewChange(yaw_deg, side_m, forward_m));
}

// The true pixel in the current image of a keyframe pixel (the plane homography).
cv::Point2f TruePixel(const Scene& scene, const cv::Point2f& keyframe_px) {
  const cv::Matx33d h = testing::PlaneHomography(scene.keyframe_from_current.Inverse(), kDepthM);
  const cv::Vec3d p = h * cv::Vec3d(keyframe_px.x, keyframe_px.y, 1);
  return {static_cast<float>(p[0] / p[2]), static_cast<float>(p[1] / p[2])};
}

// A prior off by a few centimetres and half a degree, as the odometry's at a revisit.
geometry::Rigid3d Prior(const Scene& scene) {
  const geometry::Rigid3d error(Eigen::Quaterniond(Eigen::AngleAxisd(0.5 * M_PI / 180, Eigen::Vector3d::UnitY())),
                                Eigen::Vector3d(0.03, -0.01, 0.02));
  return scene.world_from_current * error;
}

void ExpectAccurateMatches(const Scene& scene, int min_matches) {
  const std::vector<PointMatch> matches = GuidedNccMatches(scene.current, scene.map.keyframes()[0], scene.map,
                                                           testing::PlaneCamera(), Prior(scene), GuidedNccOptions{});
  ASSERT_GE(static_cast<int>(matches.size()), min_matches);
  int within_1px = 0;
  for (const PointMatch& m : matches) {
    EXPECT_EQ(m.origin, MatchOrigin::kGuided);
    within_1px += cv::norm(m.b - TruePixel(scene, m.a)) <= 1.0;
  }
  EXPECT_GE(within_1px, static_cast<int>(0.9 * matches.size())) << within_1px << " of " << matches.size();
}

TEST(GuidedNcc, FindsLandmarksSeenFromNearer) { ExpectAccurateMatches(MakeScene(5, 0.2, 1.5), 30); }  // scale 1.6

TEST(GuidedNcc, FindsLandmarksSeenFromFarther) { ExpectAccurateMatches(MakeScene(-5, -0.2, -2.5), 30); }  // scale 0.6

// Smooth texture correlates somewhere in any search window, so an unrelated image yields some
// matches; they agree on no pose, and the verification rejects them.
TEST(GuidedNcc, AnUnrelatedImageDoesNotVerify) {
  const Scene scene = MakeScene(5, 0.2, 1.5);
  const cv::Mat unrelated = testing::TexturedImage(320, 240, 99);
  const LoopVerifier verifier(VerifyOptions{}, CornerMatcherOptions{}, testing::PlaneCamera());
  const std::vector<PointMatch> matches = GuidedNccMatches(unrelated, scene.map.keyframes()[0], scene.map,
                                                           testing::PlaneCamera(), Prior(scene), GuidedNccOptions{});
  EXPECT_FALSE(verifier.VerifyMatches(matches, scene.map.keyframes()[0], scene.map, Prior(scene), 3).success);
  EXPECT_FALSE(verifier.Verify(unrelated, scene.map.keyframes()[0], scene.map, Prior(scene), 3).success);
}

// In the verifier: at a 2x scale change the corner matcher and guided KLT do not verify; the
// NCC search does, to the true pose.
TEST(GuidedNcc, VerifiesARevisitFromNearerThatTheOtherStagesMiss) {
  const Scene scene = MakeScene(10, 0.1, 2.0);  // depth 4 m -> 2 m
  VerifyOptions without;
  without.guided_ncc = false;
  const LoopVerifier plain(without, CornerMatcherOptions{}, testing::PlaneCamera());
  const VerifyResult before = plain.Verify(scene.current, scene.map.keyframes()[0], scene.map, Prior(scene), 3);
  EXPECT_FALSE(before.success) << before.num_inliers;
  const LoopVerifier verifier(VerifyOptions{}, CornerMatcherOptions{}, testing::PlaneCamera());
  const VerifyResult result = verifier.Verify(scene.current, scene.map.keyframes()[0], scene.map, Prior(scene), 3);
  ASSERT_TRUE(result.success) << result.message;
  EXPECT_TRUE(result.guided);
  EXPECT_TRUE(result.searched);
  EXPECT_FALSE(before.searched);
  EXPECT_LT((result.world_from_cam.translation - scene.world_from_current.translation).norm(), 0.02);
  EXPECT_LT(geometry::RotationAngleRad(result.world_from_cam.rotation.inverse() * scene.world_from_current.rotation),
            0.3 * M_PI / 180);
}

TEST(GuidedNcc, OptionsAreChecked) {
  GuidedNccOptions options;
  options.window_px = 8;
  EXPECT_THROW(options.Check(), InputError);
  options = GuidedNccOptions{};
  options.min_score = 1.5;
  EXPECT_THROW(options.Check(), InputError);
  const VerifyOptions read = ReadVerifyOptions(
      nlohmann::json{{"guided_ncc", false}, {"guided_ncc_window_px", 9}, {"guided_ncc_search_px", 20}}, "v.json");
  EXPECT_FALSE(read.guided_ncc);
  EXPECT_EQ(read.guided_ncc_options.window_px, 9);
  EXPECT_EQ(read.guided_ncc_options.search_radius_px, 20);
  EXPECT_EQ(ToJson(read)["guided_ncc_search_px"], 20);
}

}  // namespace
}  // namespace loopbench::loop
