#include "slam/loop/corner_matcher.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "slam/io/error.h"
#include "tests/slam/loop/synthetic_images.h"

namespace loopbench::loop {
namespace {

struct Score {
  int matches = 0;
  int correct = 0;
};

Score ScoreAgainstWarp(const std::vector<PointMatch>& matches, const cv::Matx33d& b_from_a, double epsilon_px) {
  Score score;
  for (const PointMatch& m : matches) {
    ++score.matches;
    if (cv::norm(testing::Apply(b_from_a, m.a) - m.b) <= epsilon_px) ++score.correct;
  }
  return score;
}

TEST(CornerMatcher, MatchesUnderAKnownViewChange) {
  const cv::Mat a = testing::TexturedImage(320, 240, 7);
  const struct {
    double rotation_deg, scale, tilt;
  } views[] = {{0, 1.0, 0}, {10, 1.0, 0}, {0, 1.3, 0}, {5, 0.8, 0.0008}, {-15, 1.2, -0.0008}};
  for (const auto& view : views) {
    const cv::Matx33d h = testing::ViewChange(a.cols, a.rows, view.rotation_deg, view.scale, view.tilt);
    const cv::Mat b = testing::Warp(a, h);
    const CornerMatchResult result = CornerMatcher(CornerMatcherOptions{}).Match(a, b);
    const Score score = ScoreAgainstWarp(result.matches, h, 2.0);
    SCOPED_TRACE(testing::Apply(h, {0, 0}));
    std::printf("view rot %.0f scale %.2f tilt %.4f: %d/%d correct, %zu circles, %d trials, %d descriptors, %zu initial\n",
                view.rotation_deg, view.scale, view.tilt, score.correct, score.matches, result.circles.size(),
                result.trials, result.descriptor_pairs, result.initial_matches.size());
    EXPECT_TRUE(result.success) << result.message;
    EXPECT_GE(score.matches, 60);
    EXPECT_GE(score.correct, 0.95 * score.matches);
  }
}

// A yawed camera sees a wall foreshortened: squeezed along x, not scaled alike in x and y. The
// affine warp (klt_warp "affine") follows that; eq. (7)'s similarity cannot, so its KLT windows and
// NCC checks see a distorted patch.
TEST(CornerMatcher, AffineWarpMatchesMoreUnderForeshortening) {
  const cv::Mat a = testing::TexturedImage(320, 240, 11);
  const cv::Matx33d to_centre(1, 0, -160, 0, 1, -120, 0, 0, 1), back(1, 0, 160, 0, 1, 120, 0, 0, 1);
  const cv::Matx33d squeeze(0.75, 0, 0, 0, 1.0, 0, 0, 0, 1);
  const cv::Matx33d h = back * testing::ViewChange(0, 0, 5, 1.0, 0.0006) * squeeze * to_centre;
  const cv::Mat b = testing::Warp(a, h);
  CornerMatcherOptions similarity_options;
  similarity_options.klt_warp = "similarity";
  CornerMatcherOptions affine_options;
  affine_options.klt_warp = "affine";
  const Score similarity = ScoreAgainstWarp(CornerMatcher(similarity_options).Match(a, b).matches, h, 2.0);
  const CornerMatchResult affine_result = CornerMatcher(affine_options).Match(a, b);
  const Score affine = ScoreAgainstWarp(affine_result.matches, h, 2.0);
  std::printf("foreshortened 0.75x: similarity %d/%d correct, affine %d/%d correct\n", similarity.correct,
              similarity.matches, affine.correct, affine.matches);
  EXPECT_TRUE(affine_result.success) << affine_result.message;
  EXPECT_GE(affine.correct, 0.95 * affine.matches);
  EXPECT_GE(affine.correct, similarity.correct + 20);
}

TEST(CornerMatcher, IsDeterministicForASeed) {
  const cv::Mat a = testing::TexturedImage(200, 150, 3);
  const cv::Mat b = testing::Warp(a, testing::ViewChange(200, 150, 8, 1.1, 0));
  const CornerMatcher matcher{CornerMatcherOptions{}};
  const CornerMatchResult first = matcher.Match(a, b), second = matcher.Match(a, b);
  ASSERT_EQ(first.matches.size(), second.matches.size());
  for (size_t i = 0; i < first.matches.size(); ++i) {
    EXPECT_EQ(first.matches[i].a, second.matches[i].a);
    EXPECT_EQ(first.matches[i].b, second.matches[i].b);
  }
}

TEST(CornerMatcher, IdenticalImagesMatchInPlace) {
  const cv::Mat a = testing::TexturedImage(160, 120, 5);
  const CornerMatchResult result = CornerMatcher(CornerMatcherOptions{}).Match(a, a);
  ASSERT_TRUE(result.success);
  EXPECT_GE(result.matches.size(), 30u);
  for (const PointMatch& m : result.matches) EXPECT_LT(cv::norm(m.a - m.b), 0.1);
}

TEST(CornerMatcher, FewerMatchesThanMinMatchesAreAFailureWithoutMatches) {
  const cv::Mat a = testing::TexturedImage(160, 120, 5);
  CornerMatcherOptions options;
  options.min_matches = 0;
  const CornerMatchResult all = CornerMatcher(options).Match(a, a);
  ASSERT_TRUE(all.success);
  ASSERT_GE(all.matches.size(), 30u);
  options.min_matches = static_cast<int>(all.matches.size()) + 1;
  const CornerMatchResult too_few = CornerMatcher(options).Match(a, a);
  EXPECT_FALSE(too_few.success);
  EXPECT_TRUE(too_few.matches.empty());
  EXPECT_NE(too_few.message.find("min_matches"), std::string::npos) << too_few.message;
  options.min_matches = static_cast<int>(all.matches.size());
  EXPECT_TRUE(CornerMatcher(options).Match(a, a).success);
}

TEST(CornerMatcher, ALoneCirclePairGetsTheExtraDescriptorBudget) {
  const cv::Mat a = testing::TexturedImage(320, 240, 7);
  const cv::Mat b = testing::Warp(a, testing::ViewChange(320, 240, 10, 1.1, 0));
  CornerMatcherOptions options;
  // One descriptor pair: on this easy pair it is accepted, and the budget is spent.
  options.max_descriptor_pairs = 1;
  options.single_circle_extra_descriptor_pairs = 0;
  const CornerMatchResult lone = CornerMatcher(options).Match(a, b);
  ASSERT_EQ(lone.descriptor_pairs, 1);
  ASSERT_EQ(lone.circles.size() + static_cast<size_t>(lone.uncorroborated_circles), 1u);
  // With an extra budget the search goes on while the pair is alone, and stops at the second.
  options.single_circle_extra_descriptor_pairs = 10;
  const CornerMatchResult more = CornerMatcher(options).Match(a, b);
  EXPECT_GT(more.descriptor_pairs, 1);
  EXPECT_LE(more.descriptor_pairs, 11);
  EXPECT_EQ(more.circles.size() + static_cast<size_t>(more.uncorroborated_circles), 2u);
  // Two agreeing circle pairs: both kept.
  EXPECT_EQ(more.circles.size(), 2u);
  EXPECT_THROW(ReadCornerMatcherOptions({{"single_circle_extra_descriptor_pairs", -1}}, "x"), InputError);
}

// hypotheses = H runs the searches of seeds HypothesisSeed(seed, 0..H-1) and keeps the one with the
// most final correspondences (the first of equals). On a budget of 25 trials the single searches
// differ, and some fail.
TEST(CornerMatcher, KeepsTheLargestOfIndependentSearches) {
  const cv::Mat a = testing::TexturedImage(320, 240, 7);
  const cv::Mat b = testing::Warp(a, testing::ViewChange(320, 240, 15, 1.2, 0.0005));
  CornerMatcherOptions options;
  options.max_trials = 25;
  options.seed = 3;
  constexpr int kSearches = 6;
  std::vector<CornerMatchResult> single;
  size_t largest = 0;
  int largest_at = 0, failures = 0;
  for (int h = 0; h < kSearches; ++h) {
    CornerMatcherOptions one = options;
    one.seed = HypothesisSeed(options.seed, h);
    single.push_back(CornerMatcher(one).Match(a, b));
    failures += !single.back().success;
    if (single.back().matches.size() > largest) {
      largest = single.back().matches.size();
      largest_at = h;
    }
  }
  EXPECT_EQ(HypothesisSeed(options.seed, 0), options.seed);
  ASSERT_GT(largest, 0u);
  // The fixture's point: some searches fail and the largest is not the first (measured: searches
  // 0 and 4 succeed, with 239 and 292 correspondences).
  ASSERT_GT(failures, 0) << "every single search succeeded: the budget no longer makes them differ";
  ASSERT_NE(largest_at, 0) << "the first search is the largest: the test would not see the choice";
  options.hypotheses = kSearches;
  const CornerMatchResult kept = CornerMatcher(options).Match(a, b);
  EXPECT_TRUE(kept.success);
  EXPECT_EQ(kept.hypothesis, largest_at);
  ASSERT_EQ(kept.matches.size(), largest);
  for (size_t i = 0; i < largest; ++i) {
    EXPECT_EQ(kept.matches[i].a, single[static_cast<size_t>(largest_at)].matches[i].a);
    EXPECT_EQ(kept.matches[i].b, single[static_cast<size_t>(largest_at)].matches[i].b);
  }
  EXPECT_EQ(kept.trials, single[static_cast<size_t>(largest_at)].trials);
  // One search is the single matcher, bit for bit.
  options.hypotheses = 1;
  const CornerMatchResult first = CornerMatcher(options).Match(a, b);
  EXPECT_EQ(first.hypothesis, 0);
  EXPECT_EQ(first.matches.size(), single[0].matches.size());
  EXPECT_EQ(first.success, single[0].success);
  EXPECT_THROW(ReadCornerMatcherOptions({{"hypotheses", 0}}, "x"), InputError);
  EXPECT_EQ(ReadCornerMatcherOptions({{"hypotheses", 3}}, "x").hypotheses, 3);
}

TEST(CornerMatcher, NeverFailsOnDegenerateImages) {
  const CornerMatcher matcher{CornerMatcherOptions{}};
  const cv::Mat flat(240, 320, CV_8UC1, cv::Scalar(128));
  const cv::Mat textured = testing::TexturedImage(320, 240, 1);
  CornerMatchResult result = matcher.Match(flat, flat);
  EXPECT_FALSE(result.success);
  EXPECT_TRUE(result.matches.empty());
  EXPECT_FALSE(result.message.empty());
  EXPECT_FALSE(matcher.Match(textured, flat).success);
  for (const cv::Size size : {cv::Size(1, 1), cv::Size(5, 3), cv::Size(20, 20), cv::Size(40, 12)}) {
    const cv::Mat tiny = testing::TexturedImage(size.width, size.height, 2);
    EXPECT_NO_THROW(result = matcher.Match(tiny, tiny));
    EXPECT_NO_THROW(result = matcher.Match(tiny, textured));
  }
  EXPECT_FALSE(matcher.Match(cv::Mat(), textured).success);
  // Unrelated images: whatever is found, nothing crashes.
  EXPECT_NO_THROW(result = matcher.Match(textured, testing::TexturedImage(320, 240, 99)));
}

TEST(CornerMatcher, AcceptsColourAndLargeImages) {
  const cv::Mat grey = testing::TexturedImage(640, 480, 11);
  cv::Mat colour;
  cv::cvtColor(grey, colour, cv::COLOR_GRAY2BGR);
  const cv::Matx33d h = testing::ViewChange(640, 480, 6, 1.15, 0);
  cv::Mat colour_b;
  cv::cvtColor(testing::Warp(grey, h), colour_b, cv::COLOR_GRAY2BGR);
  const CornerMatchResult result = CornerMatcher(CornerMatcherOptions{}).Match(colour, colour_b);
  ASSERT_TRUE(result.success);
  const Score score = ScoreAgainstWarp(result.matches, h, 2.0);
  EXPECT_GE(score.correct, 0.95 * score.matches);
}

TEST(CornerMatcherOptions, ReadsKnownKeysAndRejectsUnknownOnes) {
  const nlohmann::json json = {{"theta_deg", 12}, {"orientation", "sift"}, {"harris", {{"max_corners", 300}}}};
  const CornerMatcherOptions options = ReadCornerMatcherOptions(json, "config.json");
  EXPECT_EQ(options.theta_deg, 12);
  EXPECT_EQ(options.orientation, "sift");
  EXPECT_EQ(options.harris.max_corners, 300);
  // Keys not given keep the matcher's Harris defaults, not the odometry's.
  EXPECT_EQ(options.harris.quality_level, MatcherHarrisDefaults().quality_level);
  EXPECT_EQ(options.harris.min_distance_px, MatcherHarrisDefaults().min_distance_px);
  EXPECT_THROW(ReadCornerMatcherOptions({{"harris", {{"corners", 3}}}}, "config.json"), InputError);
  EXPECT_THROW(ReadCornerMatcherOptions({{"grow_rounds", -1}}, "config.json"), InputError);
  EXPECT_THROW(ReadCornerMatcherOptions({{"ncc_candidates", 0}}, "config.json"), InputError);
  EXPECT_THROW(ReadCornerMatcherOptions({{"theta", 12}}, "config.json"), InputError);
  EXPECT_THROW(ReadCornerMatcherOptions({{"klt_warp", "homography"}}, "config.json"), InputError);
  EXPECT_THROW(ReadCornerMatcherOptions({{"max_affine_anisotropy", 0.5}}, "config.json"), InputError);
  EXPECT_THROW(ReadCornerMatcherOptions({{"fundamental_max_iterations", 0}}, "config.json"), InputError);
  EXPECT_EQ(ReadCornerMatcherOptions({{"fundamental_max_iterations", 1000}}, "config.json").fundamental_max_iterations, 1000);
  EXPECT_EQ(ReadCornerMatcherOptions({{"klt_warp", "affine"}}, "config.json").klt_warp, "affine");
  try {
    ReadCornerMatcherOptions({{"orientation", "north"}}, "config.json");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "config.json");
    EXPECT_EQ(e.place(), "loop.corner.orientation");
  }
  EXPECT_THROW(ReadCornerMatcherOptions({{"ncc_window_px", 6}}, "x"), InputError);
  // ToJson reads back to the same options.
  const CornerMatcherOptions round_trip = ReadCornerMatcherOptions(ToJson(options), "x");
  EXPECT_EQ(ToJson(round_trip), ToJson(options));
}

}  // namespace
}  // namespace loopbench::loop
