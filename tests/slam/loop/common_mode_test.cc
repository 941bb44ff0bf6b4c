#include "slam/loop/common_mode.h"

#include <gtest/gtest.h>

#include <cmath>

#include "slam/io/error.h"

namespace loopbench::loop {
namespace {

// Rank-1 "background similarity" c u u^T (every image a little alike, as with bricks or leaves)
// plus a loop streak: images 40..59 revisit 5..24, similarity 0.6 (symmetric).
Eigen::MatrixXd RankOnePlusStreak(int n, Eigen::MatrixXd* streak) {
  // The streak's cells reach row 59 (Eigen does not check bounds in a release build).
  LB_CHECK(n >= 60, "a matrix that holds the streak");
  Eigen::VectorXd u(n);
  for (int i = 0; i < n; ++i) u(i) = 0.5 + 0.3 * std::sin(0.1 * i);
  *streak = Eigen::MatrixXd::Zero(n, n);
  for (int t = 0; t < 20; ++t) (*streak)(40 + t, 5 + t) = (*streak)(5 + t, 40 + t) = 0.6;
  return 0.8 * u * u.transpose() + *streak;
}

TEST(CommonMode, RemovesTheRankOneBackgroundAndKeepsTheStreak) {
  Eigen::MatrixXd streak;
  const Eigen::MatrixXd m = RankOnePlusStreak(80, &streak);
  const CommonModeResult result = RemoveCommonMode(m, CommonModeOptions{});
  EXPECT_EQ(result.removed, 1);
  ASSERT_EQ(result.entropies.size(), 11u);
  EXPECT_GT(result.entropies[1], result.entropies[0] + 0.5);
  // What remains is the streak: its cells stay high, the background is gone.
  double worst_streak = 1, worst_background = 0;
  for (int i = 0; i < 80; ++i) {
    for (int j = 0; j < 80; ++j) {
      if (streak(i, j) > 0) worst_streak = std::min(worst_streak, result.cleaned(i, j));
      else worst_background = std::max(worst_background, std::abs(result.cleaned(i, j)));
    }
  }
  EXPECT_GT(worst_streak, 0.45);
  EXPECT_LT(worst_background, 0.15);
  // Before: the background alone exceeds the streak's contrast in places.
  EXPECT_GT(m.maxCoeff() - 0.6, 0.0);
}

// Five laps of 40 images: images of nearby places in different laps are alike (0.5 at the same
// place, falling off over about 3 images), plus a background every image shares (0.3). The lap
// structure is a sum of mixed-sign components (Fourier modes over the lap: a place is positive in
// one part of the lap and negative in another); only the background is one-signed. Noise of
// +-0.05 on every cell.
Eigen::MatrixXd FiveLapsWithBackground(int lap, int laps, Eigen::MatrixXd* places) {
  const int n = lap * laps;
  *places = Eigen::MatrixXd::Zero(n, n);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      const int d = std::min(std::abs(i % lap - j % lap), lap - std::abs(i % lap - j % lap));
      (*places)(i, j) = 0.5 * std::exp(-0.5 * d * d / 9.0);
    }
  }
  // Image noise (a flat spectrum under the structure, as real matrices have), symmetric.
  Eigen::MatrixXd noise(n, n);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j <= i; ++j) noise(i, j) = noise(j, i) = 0.1 * (std::fmod(std::abs(std::sin(i * 12.9898 + j * 78.233)) * 43758.5453, 1.0) - 0.5);
  }
  return 0.3 * Eigen::MatrixXd::Ones(n, n) + *places + noise;
}

// Revisit contrast: the least similar revisit (same place, another image) against the most
// similar pair of places at least 10 images apart.
double RevisitContrast(const Eigen::MatrixXd& m, int lap) {
  double worst_revisit = 1e9, worst_other = -1e9;
  for (int i = 0; i < m.rows(); ++i) {
    for (int j = 0; j < m.cols(); ++j) {
      const int d = std::min(std::abs(i % lap - j % lap), lap - std::abs(i % lap - j % lap));
      if (i != j && d == 0) worst_revisit = std::min(worst_revisit, m(i, j));
      if (d >= 10) worst_other = std::max(worst_other, m(i, j));
    }
  }
  return worst_revisit - worst_other;
}

TEST(CommonMode, RemovesOnlyOneSignedComponentsAndKeepsTheLapStructure) {
  Eigen::MatrixXd places;
  const Eigen::MatrixXd m = FiveLapsWithBackground(40, 5, &places);
  CommonModeOptions options;
  const CommonModeResult kept = RemoveCommonMode(m, options);
  EXPECT_EQ(kept.removed, 1);
  EXPECT_GE(kept.skipped, 1);  // the entropy rule picked lap modes too; they stay
  ASSERT_FALSE(kept.coherences.empty());
  EXPECT_NEAR(kept.coherences[0], 1.0, 1e-9);
  EXPECT_GT(RevisitContrast(kept.cleaned, 40), 0.35);  // 0.5 less the noise
  // Every component the entropy rule picks, one-signed or not: the lap structure goes with them.
  options.min_sign_coherence = 0;
  const CommonModeResult all = RemoveCommonMode(m, options);
  EXPECT_GT(all.removed, kept.removed);
  EXPECT_LT(RevisitContrast(all.cleaned, 40), 0.5 * RevisitContrast(kept.cleaned, 40));
}

TEST(CommonMode, SignCoherenceOutOfRangeIsAnError) {
  EXPECT_THROW(ReadCommonModeOptions({{"min_sign_coherence", 1.5}}, "loop.appearance.common_mode", "cfg.json"), InputError);
  EXPECT_EQ(ReadCommonModeOptions({{"min_sign_coherence", 0.25}}, "loop.appearance.common_mode", "cfg.json").min_sign_coherence, 0.25);
}

TEST(CommonMode, DisabledPassesThrough) {
  Eigen::MatrixXd streak;
  const Eigen::MatrixXd m = RankOnePlusStreak(80, &streak);
  CommonModeOptions options;
  options.enabled = false;
  const CommonModeResult result = RemoveCommonMode(m, options);
  EXPECT_EQ(result.removed, 0);
  EXPECT_EQ(result.cleaned, m);
}

}  // namespace
}  // namespace loopbench::loop
