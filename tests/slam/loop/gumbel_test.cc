#include "slam/loop/gumbel.h"

#include <gtest/gtest.h>

#include <cstdlib>

#include <cmath>

#include "slam/loop/significance.h"

namespace loopbench::loop {
namespace {

TEST(Gumbel, FitRecoversKnownParameters) {
  const GumbelFit truth{true, 3.5, 0.7};
  // 2000 samples at the quantiles (k + 0.5) / n, reordered: an exact sample of the distribution.
  std::vector<double> samples;
  const int n = 2000;
  for (int k = 0; k < n; ++k) samples.push_back(GumbelQuantile(truth, (((k * 7919) % n) + 0.5) / n));
  const GumbelFit fit = FitGumbel(samples);
  ASSERT_TRUE(fit.success);
  EXPECT_NEAR(fit.location, 3.5, 0.01);
  EXPECT_NEAR(fit.scale, 0.7, 0.01);
  EXPECT_NEAR(GumbelSurvival(fit, GumbelQuantile(fit, 0.995)), 0.005, 1e-9);
  EXPECT_GT(GumbelSurvival(truth, 100.0), 0.0);  // no cancellation in the far tail
  EXPECT_LT(GumbelSurvival(truth, 100.0), 1e-50);
}

TEST(Gumbel, DegenerateSamplesFail) {
  EXPECT_FALSE(FitGumbel({1.0}).success);
  EXPECT_FALSE(FitGumbel({2.0, 2.0, 2.0}).success);
}

TEST(Significance, StreakIsSignificantNoiseIsNot) {
  const int n = 120;
  Eigen::MatrixXd noise(n, n);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j <= i; ++j) noise(i, j) = noise(j, i) = 0.1 * std::fmod(std::sin(i * 12.9898 + j * 78.233) * 43758.5453, 1.0);
  }
  Eigen::MatrixXd loop = noise;
  for (int t = 0; t < 25; ++t) loop(80 + t, 10 + t) = loop(10 + t, 80 + t) = 0.5;
  SequenceOptions sequence;
  SignificanceOptions options;
  const NullDistribution null = ShuffleNull(loop, sequence, options);
  ASSERT_TRUE(null.fit.success);
  EXPECT_EQ(null.maxima.size(), 100u);
  const std::vector<Sequence> found = FindSequences(loop, sequence);
  ASSERT_FALSE(found.empty());
  EXPECT_LT(null.PValue(found[0].eta), options.max_p_value);
  // The noise matrix's own best alignment is typical of its shuffles.
  const NullDistribution noise_null = ShuffleNull(noise, sequence, options);
  EXPECT_GT(noise_null.PValue(BestSequenceScore(noise, sequence)), options.max_p_value);
  // Deterministic: same seed, same maxima.
  EXPECT_EQ(ShuffleNull(loop, sequence, options).maxima, null.maxima);
}

// The sequence search never scores cells of images close in time (|i - j| < min_separation);
// they are the matrix's highest (neighbours look alike), so a shuffle that scattered them over
// the matrix would raise the null with values no real sequence can use.
TEST(Significance, ShufflesDoNotDrawCellsTheSearchNeverScores) {
  const int n = 80, separation = 10;
  Eigen::MatrixXd m(n, n);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) m(i, j) = std::abs(i - j) < separation ? 100.0 : 0.01 * ((i * 7 + j * 3) % 11);
  }
  for (int shuffle = 0; shuffle < 5; ++shuffle) {
    const Eigen::MatrixXd drawn = ShuffleRowsAndColumns(m, 1, shuffle, separation);
    EXPECT_LT(drawn.maxCoeff(), 1.0) << shuffle;
    // Without the exclusion the near-diagonal values are scattered everywhere.
    EXPECT_EQ(ShuffleRowsAndColumns(m, 1, shuffle).maxCoeff(), 100.0) << shuffle;
  }
  SequenceOptions sequence;
  sequence.min_separation = separation;
  SignificanceOptions options;
  options.num_shuffles = 20;
  const NullDistribution null = ShuffleNull(m, sequence, options);
  for (double eta : null.maxima) EXPECT_LT(eta, 1.0);
}

}  // namespace
}  // namespace loopbench::loop
