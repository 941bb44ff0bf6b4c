#include "slam/loop/smith_waterman.h"

#include <gtest/gtest.h>

#include <set>

namespace loopbench::loop {
namespace {

// Background 0, a streak of similarity 0.8: rows 60..69 match columns 10..19 one to one, then
// row 70 has no match (a gap: an occluded image), then rows 71..80 match columns 21..40 every
// second column (the second traversal twice as fast).
Eigen::MatrixXd PlantedStreak(std::set<std::pair<int, int>>* cells) {
  const int n = 100;
  Eigen::MatrixXd m = Eigen::MatrixXd::Zero(n, n);
  auto put = [&](int i, int j) {
    m(i, j) = m(j, i) = 0.8;
    cells->insert({i, j});
  };
  for (int t = 0; t < 10; ++t) put(60 + t, 10 + t);
  for (int t = 0; t < 10; ++t) put(71 + t, 21 + 2 * t);
  return m;
}

TEST(SmithWaterman, FindsAPlantedStreakWithAGapAndASpeedChange) {
  std::set<std::pair<int, int>> cells;
  const Eigen::MatrixXd m = PlantedStreak(&cells);
  SequenceOptions options;
  const std::vector<Sequence> sequences = FindSequences(m, options);
  ASSERT_FALSE(sequences.empty());
  const Sequence& best = sequences.front();
  EXPECT_FALSE(best.reversed);
  EXPECT_EQ(best.pairs.front(), std::make_pair(60, 10));
  EXPECT_EQ(best.pairs.back(), std::make_pair(80, 39));
  int on_streak = 0;
  for (const auto& p : best.pairs) on_streak += cells.count(p);
  EXPECT_EQ(on_streak, 20);                 // every planted cell, through the gap
  EXPECT_EQ(best.pairs.size(), 21u);        // plus the one gap cell (70, 20)
  // eta = 20 (0.8 - offset) - alpha (the gap) - 9 speed penalties.
  const double expected = 20 * (0.8 - options.match_offset) - options.gap_penalty - 9 * options.speed_penalty;
  EXPECT_NEAR(best.eta, expected, 1e-12);
  EXPECT_NEAR(BestSequenceScore(m, options), expected, 1e-12);
  // Nothing else in the matrix: later sequences (if any) are short remnants far below.
  for (size_t s = 1; s < sequences.size(); ++s) EXPECT_LT(sequences[s].eta, 0.5 * best.eta);
}

TEST(SmithWaterman, ReverseTraversalAndBoxes) {
  const int n = 120;
  Eigen::MatrixXd m = Eigen::MatrixXd::Zero(n, n);
  // Rows 80..94 revisit columns 40..26 in the opposite direction.
  for (int t = 0; t < 15; ++t) m(80 + t, 40 - t) = m(40 - t, 80 + t) = 0.7;
  // A box: rows 100..109 x columns 0..9 all similar (0.3), e.g. a stopped vehicle / repeated texture.
  for (int i = 100; i < 110; ++i) {
    for (int j = 0; j < 10; ++j) m(i, j) = m(j, i) = 0.3;
  }
  // The seed's model: a one-to-many step earns nothing.
  SequenceOptions options;
  options.stop_scores = false;
  const std::vector<Sequence> sequences = FindSequences(m, options);
  ASSERT_GE(sequences.size(), 2u);
  EXPECT_TRUE(sequences[0].reversed);
  EXPECT_EQ(sequences[0].pairs.front(), std::make_pair(80, 40));
  EXPECT_EQ(sequences[0].pairs.back(), std::make_pair(94, 26));
  // The box scores no more than its diagonal: 10 (0.3 - offset).
  EXPECT_NEAR(sequences[1].eta, 10 * (0.3 - options.match_offset), 1e-12);
  options.reverse = false;
  EXPECT_NEAR(BestSequenceScore(m, options), 10 * (0.3 - options.match_offset), 1e-12);
}

// A streak with a vertical run, as the office's reversed lap makes them: rows 60..67 match
// columns 10..17, rows 68..75 all match column 17 (the earlier traversal's view that best matches
// eight positions of the later one), rows 76..83 match 18..25.
Eigen::MatrixXd StreakWithVerticalRun() {
  Eigen::MatrixXd m = Eigen::MatrixXd::Zero(100, 100);
  auto put = [&](int i, int j) { m(i, j) = m(j, i) = 0.8; };
  for (int t = 0; t < 8; ++t) put(60 + t, 10 + t);
  for (int t = 0; t < 8; ++t) put(68 + t, 17);
  for (int t = 0; t < 8; ++t) put(76 + t, 18 + t);
  return m;
}

TEST(SmithWaterman, OneToManyStepsThatScoreKeepAStreakWithAVerticalRunWhole) {
  const Eigen::MatrixXd m = StreakWithVerticalRun();
  SequenceOptions options;  // stop_scores on (the default)
  ASSERT_TRUE(options.stop_scores);
  const std::vector<Sequence> sequences = FindSequences(m, options);
  ASSERT_FALSE(sequences.empty());
  const Sequence& whole = sequences[0];
  EXPECT_EQ(whole.pairs.front(), std::make_pair(60, 10));
  EXPECT_EQ(whole.pairs.back(), std::make_pair(83, 25));
  EXPECT_EQ(whole.pairs.size(), 24u);  // every cell of the streak, the vertical run included
  EXPECT_NEAR(whole.eta, 24 * (0.8 - options.match_offset) - 8 * options.stop_penalty, 1e-12);
  // Without: a stop step only pays, and more than max_gap of them in a row end the path, so the
  // best path skirts the run (through gaps and speed steps) and leaves half of it out.
  options.stop_scores = false;
  const std::vector<Sequence> skirting = FindSequences(m, options);
  ASSERT_FALSE(skirting.empty());
  int on_run = 0;
  for (const auto& [i, j] : skirting[0].pairs) on_run += (j == 17 && i >= 68 && i <= 75);
  EXPECT_LE(on_run, 4);
  EXPECT_LT(skirting[0].eta, 0.7 * whole.eta);
}

TEST(SmithWaterman, ABoxScoresAtMostItsCellsOnAStaircase) {
  // A 10 x 10 box of 0.3: with scoring stop steps a path may zig-zag through it, but it earns at
  // most 2 * 10 - 1 cells, each paying stop_penalty on a one-to-many step.
  Eigen::MatrixXd m = Eigen::MatrixXd::Zero(120, 120);
  for (int i = 100; i < 110; ++i) {
    for (int j = 0; j < 10; ++j) m(i, j) = m(j, i) = 0.3;
  }
  SequenceOptions options;
  options.reverse = false;
  const double per_cell = 0.3 - options.match_offset;
  const double eta = BestSequenceScore(m, options);
  EXPECT_GE(eta, 10 * per_cell - 1e-12);
  EXPECT_LE(eta, 19 * per_cell - 9 * options.stop_penalty + 1e-12);
}

TEST(SmithWaterman, IgnoresTheDiagonalBand) {
  Eigen::MatrixXd m = Eigen::MatrixXd::Identity(50, 50);
  for (int i = 1; i < 50; ++i) m(i, i - 1) = m(i - 1, i) = 0.9;  // neighbours look alike
  SequenceOptions options;
  EXPECT_EQ(BestSequenceScore(m, options), 0.0);
  EXPECT_TRUE(FindSequences(m, options).empty());
}

}  // namespace
}  // namespace loopbench::loop
