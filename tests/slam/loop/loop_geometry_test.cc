#include "slam/loop/loop_geometry.h"

#include <gtest/gtest.h>

#include <cmath>

namespace loopbench::loop {
namespace {

// Points in front of the matched camera, seen from a query camera at a known pose; depths exact
// (z in each camera), a tenth of the correspondences wrong.
struct Scene {
  geometry::PinholeCamera camera = geometry::PinholeCamera::FromHorizontalFov(640, 480, 70);
  geometry::Rigid3d query_from_match;
  std::vector<cv::Point2f> match_px, query_px;
  std::vector<double> match_depth, query_depth;
};

Scene MakeScene(const geometry::Rigid3d& query_from_match) {
  Scene s;
  s.query_from_match = query_from_match;
  for (int k = 0; k < 400 && s.match_px.size() < 150; ++k) {
    // A deterministic spread over the image and depths 2..8 m.
    const double u = std::fmod(k * 0.6180339887, 1.0), v = std::fmod(k * 0.7548776662, 1.0), w = std::fmod(k * 0.5698402910, 1.0);
    const Eigen::Vector3d in_match = s.camera.Backproject(Eigen::Vector2d(20 + 600 * u, 20 + 440 * v), 2 + 6 * w);
    const Eigen::Vector3d in_query = query_from_match * in_match;
    const auto px_query = s.camera.Project(in_query);
    if (!px_query || !s.camera.Contains(*px_query)) continue;
    const auto px_match = s.camera.Project(in_match);
    s.match_px.emplace_back(static_cast<float>((*px_match).x()), static_cast<float>((*px_match).y()));
    s.query_px.emplace_back(static_cast<float>(px_query->x()), static_cast<float>(px_query->y()));
    s.match_depth.push_back(in_match.z());
    s.query_depth.push_back(in_query.z());
  }
  // Outliers: every 10th query pixel moved far away.
  for (size_t k = 0; k < s.query_px.size(); k += 10) s.query_px[k] = cv::Point2f(640 - s.query_px[k].x, 480 - s.query_px[k].y);
  return s;
}

TEST(LoopGeometry, FivePointWithStereoScaleRecoversAKnownPose) {
  // A revisit 30 degrees yawed, 1.2 m aside and 0.4 m forward.
  const geometry::Rigid3d truth(Eigen::Quaterniond(Eigen::AngleAxisd(30 * M_PI / 180, Eigen::Vector3d::UnitY())),
                                Eigen::Vector3d(1.2, 0.1, 0.4));
  const Scene s = MakeScene(truth);
  ASSERT_GE(s.match_px.size(), 100u);
  const LoopGeometryResult result = EstimateLoopGeometry(s.camera, s.match_px, s.match_depth, s.query_px, s.query_depth, LoopGeometryOptions{});
  ASSERT_TRUE(result.success) << result.message;
  EXPECT_NEAR(result.scale_m, truth.translation.norm(), 0.02);
  EXPECT_LT((result.query_from_match.translation - truth.translation).norm(), 1e-3);
  EXPECT_LT(geometry::RotationAngleRad(result.query_from_match.rotation.conjugate() * truth.rotation), 1e-4);
  EXPECT_LT(result.rms_m, 1e-3);
  EXPECT_LT(result.rotation_disagreement_deg, 0.5);
  EXPECT_GE(result.aligned_inliers, 120);
  EXPECT_LT(result.aligned_inliers, static_cast<int>(s.match_px.size()));  // the outliers are out
}

TEST(LoopGeometry, QualityCheckRejectsWrongDepth) {
  const geometry::Rigid3d truth(Eigen::Quaterniond(Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitY())), Eigen::Vector3d(0.8, 0, 0.2));
  Scene s = MakeScene(truth);
  // Depths of the query image scrambled (a stereo failure): the 3-D alignment cannot agree.
  for (size_t k = 0; k < s.query_depth.size(); ++k) s.query_depth[k] = 2 + std::fmod(k * 3.7, 6.0);
  const LoopGeometryResult result = EstimateLoopGeometry(s.camera, s.match_px, s.match_depth, s.query_px, s.query_depth, LoopGeometryOptions{});
  EXPECT_FALSE(result.success);
  EXPECT_FALSE(result.message.empty());
}

TEST(LoopGeometry, TooFewMatchesIsAResultNotAnError) {
  const geometry::PinholeCamera camera = geometry::PinholeCamera::FromHorizontalFov(64, 48, 60);
  const LoopGeometryResult result = EstimateLoopGeometry(camera, {}, {}, {}, {}, LoopGeometryOptions{});
  EXPECT_FALSE(result.success);
  EXPECT_NE(result.message.find("too few"), std::string::npos);
}

}  // namespace
}  // namespace loopbench::loop

namespace loopbench::loop {
namespace {

// A config that sets one geometry key keeps the geometry's own feature defaults (1000 points),
// not the visual words' (500): reading used to reset them whenever the geometry object existed.
TEST(LoopGeometryOptions, OneKeySetKeepsTheOtherDefaults) {
  const LoopGeometryOptions defaults;
  const LoopGeometryOptions read = ReadLoopGeometryOptions({{"inlier_per_m", 0.05}}, "loop.appearance.geometry", "cfg.json");
  EXPECT_EQ(read.inlier_per_m, 0.05);
  EXPECT_EQ(read.features.max_features, defaults.features.max_features);
  EXPECT_EQ(read.features.contrast_threshold, defaults.features.contrast_threshold);
  const LoopGeometryOptions partial =
      ReadLoopGeometryOptions({{"features", {{"contrast_threshold", 0.02}}}}, "loop.appearance.geometry", "cfg.json");
  EXPECT_EQ(partial.features.max_features, defaults.features.max_features);
  EXPECT_EQ(partial.features.contrast_threshold, 0.02);
}

}  // namespace
}  // namespace loopbench::loop

namespace loopbench::loop {
namespace {

// The stereo fallback alone recovers the pose from the stereo points (no essential matrix).
TEST(LoopGeometry, StereoFallbackRecoversAKnownPose) {
  const geometry::Rigid3d truth(Eigen::Quaterniond(Eigen::AngleAxisd(25 * M_PI / 180, Eigen::Vector3d::UnitY())),
                                Eigen::Vector3d(0.6, 0.05, -0.3));
  const Scene s = MakeScene(truth);
  const LoopGeometryResult result = EstimateStereoLoopGeometry(s.camera, s.match_px, s.match_depth, s.query_px, s.query_depth, LoopGeometryOptions{});
  ASSERT_TRUE(result.success) << result.message;
  EXPECT_TRUE(result.stereo_only);
  EXPECT_LT((result.query_from_match.translation - truth.translation).norm(), 1e-3);
  EXPECT_LT(geometry::RotationAngleRad(result.query_from_match.rotation.conjugate() * truth.rotation), 1e-4);
  EXPECT_GE(result.essential_inliers, 120);  // epipolar support of the pose
  // Deterministic: the same inputs give the same pose.
  const LoopGeometryResult again = EstimateStereoLoopGeometry(s.camera, s.match_px, s.match_depth, s.query_px, s.query_depth, LoopGeometryOptions{});
  EXPECT_EQ(again.query_from_match.translation, result.query_from_match.translation);
  EXPECT_EQ(again.aligned_inliers, result.aligned_inliers);
}

// Half the correspondences fit one pose, half another 3 m away (a repeated pattern): ambiguous.
TEST(LoopGeometry, StereoFallbackRejectsTwoPlaces) {
  const geometry::Rigid3d a(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0.2, 0, 0.1));
  const geometry::Rigid3d b(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0.2, 0, 3.1));
  Scene s = MakeScene(a);
  const Scene other = MakeScene(b);
  const size_t half = std::min(s.match_px.size(), other.match_px.size()) / 2;
  for (size_t k = 0; k < half; ++k) {
    s.match_px[k] = other.match_px[k], s.query_px[k] = other.query_px[k];
    s.match_depth[k] = other.match_depth[k], s.query_depth[k] = other.query_depth[k];
  }
  const LoopGeometryResult result = EstimateStereoLoopGeometry(s.camera, s.match_px, s.match_depth, s.query_px, s.query_depth, LoopGeometryOptions{});
  EXPECT_FALSE(result.success);
  EXPECT_NE(result.message.find("ambiguous"), std::string::npos) << result.message;
  // With the uniqueness test off, the stronger half wins.
  LoopGeometryOptions lax;
  lax.stereo_fallback_max_rival_ratio = 1.0;
  EXPECT_TRUE(EstimateStereoLoopGeometry(s.camera, s.match_px, s.match_depth, s.query_px, s.query_depth, lax).success);
}

// The fallback only runs where the 5-point geometry fails; off, the 5-point verdict stands.
TEST(LoopGeometry, StereoFallbackOnlyWhereTheEssentialGeometryFails) {
  const geometry::Rigid3d truth(Eigen::Quaterniond(Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitY())), Eigen::Vector3d(0.8, 0, 0.2));
  const Scene s = MakeScene(truth);
  const LoopGeometryResult result = EstimateLoopGeometry(s.camera, s.match_px, s.match_depth, s.query_px, s.query_depth, LoopGeometryOptions{});
  ASSERT_TRUE(result.success);
  EXPECT_FALSE(result.stereo_only);
  // An impossible rotation agreement makes the 5-point geometry fail; the fallback then verifies.
  LoopGeometryOptions strict;
  strict.max_rotation_disagreement_deg = 1e-12;
  const LoopGeometryResult fallback = EstimateLoopGeometry(s.camera, s.match_px, s.match_depth, s.query_px, s.query_depth, strict);
  ASSERT_TRUE(fallback.success) << fallback.message;
  EXPECT_TRUE(fallback.stereo_only);
  strict.stereo_fallback_hypotheses = 0;
  EXPECT_FALSE(EstimateLoopGeometry(s.camera, s.match_px, s.match_depth, s.query_px, s.query_depth, strict).success);
}

}  // namespace
}  // namespace loopbench::loop
