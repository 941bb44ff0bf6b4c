#include "slam/loop/circle_corroboration.h"

#include <gtest/gtest.h>

#include <cmath>

#include "slam/loop/corner_matcher.h"

namespace loopbench::loop {
namespace {

// Image 2 = s R(angle) image 1 + t, the view change every true circle pair follows.
constexpr double kScale = 0.8, kAngleRad = 10 * M_PI / 180;
const cv::Point2d kShift(-40, 12);

cv::Point2d Map(const cv::Point2d& p) {
  const double c = kScale * std::cos(kAngleRad), s = kScale * std::sin(kAngleRad);
  return cv::Point2d(c * p.x - s * p.y, s * p.x + c * p.y) + kShift;
}

// A circle pair at `centre_a` that follows the view change, its image-2 centre moved by `off_px`.
CirclePair Pair(const cv::Point2d& centre_a, double radius_px, int matches, const cv::Point2d& off_px = {0, 0}) {
  CirclePair pair;
  pair.a = {centre_a, radius_px};
  pair.b = {Map(centre_a) + off_px, kScale * radius_px};
  pair.rotation_rad = kAngleRad;
  pair.num_matches = matches;
  return pair;
}

TEST(CircleCorroboration, PredictionOfAConsistentPairIsExact) {
  const CirclePair p = Pair({100, 80}, 20, 5), q = Pair({220, 150}, 30, 5);
  EXPECT_NEAR(PredictionMissPx(p, q), 0.0, 1e-9);
  EXPECT_NEAR(PredictionMissPx(q, p), 0.0, 1e-9);
  const CirclePair off = Pair({220, 150}, 30, 5, {0, 24});
  EXPECT_NEAR(PredictionMissPx(p, off), 24.0, 1e-9);
}

TEST(CircleCorroboration, APairOnePeriodOffIsDroppedEvenWithTheMostMatches) {
  // Four true pairs, and one shifted by a shelf's height that made more matches than any of them.
  const std::vector<CirclePair> pairs = {Pair({60, 60}, 20, 10), Pair({150, 70}, 25, 12),
                                         Pair({190, 120}, 40, 30, {0, -24}), Pair({120, 170}, 18, 9),
                                         Pair({240, 150}, 30, 8)};
  EXPECT_EQ(CorroboratedCircles(pairs, {}), (std::vector<int>{0, 1, 3, 4}));
}

TEST(CircleCorroboration, MatchesOutweighPairsThatOnlyAgreeWithEachOther) {
  // Two wrong pairs that agree with each other (the same period off) but tracked nothing, and one
  // true pair with many tracks.
  const std::vector<CirclePair> pairs = {Pair({100, 100}, 30, 0, {0, 26}), Pair({130, 110}, 25, 0, {0, 26}),
                                         Pair({180, 100}, 35, 40)};
  EXPECT_EQ(CorroboratedCircles(pairs, {}), (std::vector<int>{2}));
}

TEST(CircleCorroboration, ToleranceGrowsWithDistanceAndSinglePairsStay) {
  const std::vector<CirclePair> near_pairs = {Pair({100, 100}, 20, 5), Pair({300, 100}, 20, 4, {0, 20})};
  // 200 px apart: 3 + 0.1 * 200 = 23 px tolerance admits a 20 px miss ...
  EXPECT_EQ(CorroboratedCircles(near_pairs, {}).size(), 2u);
  // ... 5% does not (13 px), and the pair with more matches stays.
  EXPECT_EQ(CorroboratedCircles(near_pairs, {3, 0.05}), (std::vector<int>{0}));
  EXPECT_EQ(CorroboratedCircles({Pair({10, 10}, 9, 0)}, {}), (std::vector<int>{0}));
  EXPECT_TRUE(CorroboratedCircles({}, {}).empty());
}

}  // namespace
}  // namespace loopbench::loop
