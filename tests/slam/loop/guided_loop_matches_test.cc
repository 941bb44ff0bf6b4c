#include "slam/loop/guided_loop_matches.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>

#include "slam/io/error.h"
#include "slam/loop/loop_geometry.h"

namespace loopbench::loop {
namespace {

// Two stereo feature sets of one scene (points at 2..8 m seen from a match camera and from a
// query camera at a known pose), like a revisit of a repetitive place: only kUnique points have
// a descriptor of their own; the others come in groups of kGroupSize near-identical descriptors
// spread over the image, so Lowe's ratio test over the whole image rejects them.
constexpr int kUnique = 12;
constexpr int kGroupSize = 8;

struct TwoViews {
  geometry::PinholeCamera camera = geometry::PinholeCamera::FromHorizontalFov(320, 240, 66);
  geometry::Rigid3d query_from_match;
  StereoFeatures match, query;
};

// Deterministic pseudo-random numbers in [0, 1).
double Unit(std::uint64_t k) {
  k = (k ^ (k >> 30)) * 0xBF58476D1CE4E5B9ull;
  k = (k ^ (k >> 27)) * 0x94D049BB133111EBull;
  return static_cast<double>((k ^ (k >> 31)) >> 11) / 9007199254740992.0;
}

TwoViews MakeTwoViews(const geometry::Rigid3d& query_from_match) {
  TwoViews views;
  views.query_from_match = query_from_match;
  std::vector<cv::Mat> rows;
  for (int k = 0; k < 2000 && views.match.sift.keypoints.size() < 200; ++k) {
    const Eigen::Vector3d in_match =
        views.camera.Backproject(Eigen::Vector2d(10 + 300 * Unit(3 * k + 1), 10 + 220 * Unit(3 * k + 2)), 2 + 6 * Unit(3 * k + 3));
    const Eigen::Vector3d in_query = query_from_match * in_match;
    const auto px_query = views.camera.Project(in_query);
    if (!px_query || !views.camera.Contains(*px_query)) continue;
    const auto px_match = views.camera.Project(in_match);
    const int index = static_cast<int>(views.match.sift.keypoints.size());
    // The descriptor's base: its own for the first kUnique points, else its group's.
    const int base = index < kUnique ? index : kUnique + (index - kUnique) % ((200 - kUnique) / kGroupSize);
    cv::Mat descriptor(1, 128, CV_32F), seen(1, 128, CV_32F);
    for (int d = 0; d < 128; ++d) {
      const float value = static_cast<float>(80 * Unit(1000003ull * static_cast<std::uint64_t>(base + 1) + d));
      descriptor.at<float>(d) = value + static_cast<float>(2 * Unit(7919ull * index + d));
      seen.at<float>(d) = value + static_cast<float>(2 * Unit(104729ull * index + d));
    }
    views.match.sift.keypoints.emplace_back(cv::Point2f(static_cast<float>(px_match->x()), static_cast<float>(px_match->y())), 4.f);
    views.query.sift.keypoints.emplace_back(cv::Point2f(static_cast<float>(px_query->x()), static_cast<float>(px_query->y())), 4.f);
    views.match.sift.descriptors.push_back(descriptor);
    views.query.sift.descriptors.push_back(seen);
    views.match.depth_m.push_back(in_match.z());
    views.query.depth_m.push_back(in_query.z());
  }
  return views;
}

const geometry::Rigid3d kRevisit(Eigen::Quaterniond(Eigen::AngleAxisd(25 * M_PI / 180, Eigen::Vector3d::UnitY())),
                                 Eigen::Vector3d(0.8, 0.05, 0.3));

LoopGeometryOptions GuidedOptions() {
  LoopGeometryOptions options;
  options.guided_radius_px = 10;
  return options;
}

TEST(GuidedMatches, NearTheTruePosePairsEveryFeatureWithItself) {
  const TwoViews views = MakeTwoViews(kRevisit);
  ASSERT_EQ(views.match.sift.keypoints.size(), 200u);
  // A hypothesis 3 cm and 0.5 deg off, as a pose from a dozen matches is.
  const geometry::Rigid3d hypothesis(
      kRevisit.rotation * Eigen::Quaterniond(Eigen::AngleAxisd(0.5 * M_PI / 180, Eigen::Vector3d::UnitX())),
      kRevisit.translation + Eigen::Vector3d(0.03, 0, 0));
  const std::vector<FeaturePair> pairs = GuidedMatches(views.camera, views.match, views.query, hypothesis, GuidedOptions());
  EXPECT_GE(pairs.size(), 175u);  // a few lie within the radius of a sibling
  for (const FeaturePair& p : pairs) EXPECT_EQ(p.query, p.match);
}

TEST(GuidedMatches, AWrongPoseFindsAlmostNothing) {
  const TwoViews views = MakeTwoViews(kRevisit);
  const geometry::Rigid3d wrong(kRevisit.rotation, kRevisit.translation + Eigen::Vector3d(1.0, 0, 0));
  const std::vector<FeaturePair> pairs = GuidedMatches(views.camera, views.match, views.query, wrong, GuidedOptions());
  int right = 0;
  for (const FeaturePair& p : pairs) right += p.query == p.match;
  EXPECT_LT(pairs.size(), 20u);
  EXPECT_LT(right, 5);
}

TEST(GuidedMatches, NoStereoDepthGivesNoPairs) {
  TwoViews views = MakeTwoViews(kRevisit);
  LoopGeometryOptions options = GuidedOptions();
  for (double& z : views.match.depth_m) z = std::nan("");
  EXPECT_TRUE(GuidedMatches(views.camera, views.match, views.query, kRevisit, options).empty());
}

TEST(LoopGeometry, GuidedPairsVerifyWhereTheRatioTestKeepsTooFew) {
  const TwoViews views = MakeTwoViews(kRevisit);
  // The ratio test keeps about the kUnique distinct points: fewer than min_essential_inliers.
  LoopGeometryOptions unguided;
  unguided.guided_radius_px = 0;
  const LoopGeometryResult plain = EstimateLoopGeometry(views.camera, views.match, views.query, unguided);
  ASSERT_FALSE(plain.success);
  EXPECT_LT(plain.matches, unguided.min_essential_inliers);
  EXPECT_FALSE(plain.guided);
  const LoopGeometryResult guided = EstimateLoopGeometry(views.camera, views.match, views.query, GuidedOptions());
  ASSERT_TRUE(guided.success) << guided.message;
  EXPECT_TRUE(guided.guided);
  EXPECT_GE(guided.matches, 175);
  EXPECT_LT((guided.query_from_match.translation - kRevisit.translation).norm(), 0.01);
  EXPECT_LT(geometry::RotationAngleRad(guided.query_from_match.rotation.conjugate() * kRevisit.rotation), 1e-3);
}

TEST(LoopGeometry, AGivenHypothesisGuidesWhereThePairsOwnMatchesCannotStart) {
  TwoViews views = MakeTwoViews(kRevisit);
  // Every descriptor in a group of siblings: the ratio test keeps nothing, so the pair's own
  // relaxed hypothesis (EstimateLoopGeometry's guided step) has nothing to start from.
  for (int k = 0; k < kUnique; ++k) {
    views.match.sift.descriptors.row(k + kUnique).copyTo(views.match.sift.descriptors.row(k));
    views.query.sift.descriptors.row(k + kUnique).copyTo(views.query.sift.descriptors.row(k));
  }
  const LoopGeometryResult own = EstimateLoopGeometry(views.camera, views.match, views.query, GuidedOptions());
  ASSERT_FALSE(own.success);
  // A neighbour's pose carried over is a few centimetres and a degree off.
  const geometry::Rigid3d near(
      kRevisit.rotation * Eigen::Quaterniond(Eigen::AngleAxisd(1.0 * M_PI / 180, Eigen::Vector3d::UnitY())),
      kRevisit.translation + Eigen::Vector3d(0.05, 0, 0.05));
  const LoopGeometryResult lent = EstimateGuidedLoopGeometry(views.camera, views.match, views.query, near, GuidedOptions());
  ASSERT_TRUE(lent.success) << lent.message;
  EXPECT_TRUE(lent.guided);
  EXPECT_GE(lent.matches, 150);
  EXPECT_LT((lent.query_from_match.translation - kRevisit.translation).norm(), 0.01);
  EXPECT_LT(geometry::RotationAngleRad(lent.query_from_match.rotation.conjugate() * kRevisit.rotation), 1e-3);
  // A hypothesis a metre off pairs features with their look-alike siblings, if any: no geometry.
  const geometry::Rigid3d far(kRevisit.rotation, kRevisit.translation + Eigen::Vector3d(1.0, 0, 0));
  EXPECT_FALSE(EstimateGuidedLoopGeometry(views.camera, views.match, views.query, far, GuidedOptions()).success);
}

TEST(LoopGeometryOptions, GuidedFieldsAreChecked) {
  LoopGeometryOptions options;
  options.guided_radius_px = -1;
  EXPECT_THROW(options.Check(), InputError);
  options = LoopGeometryOptions{};
  options.guided_ratio = 1.5;
  EXPECT_THROW(options.Check(), InputError);
  options = LoopGeometryOptions{};
  options.guided_min_hypothesis_inliers = 4;
  EXPECT_THROW(options.Check(), InputError);
}

}  // namespace
}  // namespace loopbench::loop
