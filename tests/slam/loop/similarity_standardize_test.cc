#include "slam/loop/similarity_standardize.h"

#include <gtest/gtest.h>

#include <cmath>

#include "slam/io/error.h"

namespace loopbench::loop {
namespace {

// 60 images: image 20 has many words and is similar to everything (0.5), the others to each
// other at 0.1; a revisit streak, rows 40..49 against columns 5..14, at 0.3.
Eigen::MatrixXd TexturedRowAndStreak() {
  const int n = 60;
  Eigen::MatrixXd m = Eigen::MatrixXd::Constant(n, n, 0.1);
  for (int j = 0; j < n; ++j) m(20, j) = m(j, 20) = 0.5;
  for (int t = 0; t < 10; ++t) m(40 + t, 5 + t) = m(5 + t, 40 + t) = 0.3;
  for (int i = 0; i < n; ++i) m(i, i) = 1;
  return m;
}

TEST(StandardizeSimilarity, ARowSimilarToEverythingNoLongerOutscoresARevisit) {
  const Eigen::MatrixXd m = TexturedRowAndStreak();
  // Before: image 20's cells are above the streak's.
  EXPECT_GT(m(20, 50), m(45, 10));
  const Eigen::MatrixXd s = StandardizeSimilarity(m, 3, StandardizeOptions{});
  for (int t = 0; t < 10; ++t) {
    EXPECT_GT(s(40 + t, 5 + t), s(20, 50) + 0.1) << t;
    EXPECT_GT(s(40 + t, 5 + t), s(45, 30) + 0.1) << t;
  }
  EXPECT_NEAR(s(20, 50), s(50, 20), 1e-12);  // still symmetric
  // The band is left at zero and does not enter the statistics.
  EXPECT_EQ(s(10, 10), 0.0);
  EXPECT_EQ(s(10, 12), 0.0);
  EXPECT_NE(s(10, 13), 0.0);
}

TEST(StandardizeSimilarity, DisabledPassesThroughAndConstantRowsStayFinite) {
  const Eigen::MatrixXd m = TexturedRowAndStreak();
  StandardizeOptions off;
  off.enabled = false;
  EXPECT_EQ(StandardizeSimilarity(m, 3, off), m);
  const Eigen::MatrixXd flat = Eigen::MatrixXd::Constant(20, 20, 0.2);
  const Eigen::MatrixXd s = StandardizeSimilarity(flat, 3, StandardizeOptions{});
  EXPECT_TRUE(s.allFinite());
  EXPECT_LT(s.cwiseAbs().maxCoeff(), 1e-12);  // no spread anywhere: nothing stands out
}

TEST(StandardizeSimilarity, QuantileRanksEachCellInItsRowAndColumn) {
  Eigen::MatrixXd m = TexturedRowAndStreak();
  StandardizeOptions options;
  options.method = "quantile";
  const Eigen::MatrixXd q = StandardizeSimilarity(m, 3, options);
  EXPECT_GE(q.minCoeff(), 0.0);
  EXPECT_LE(q.maxCoeff(), 1.0);
  // A streak cell is at the top of its row (only image 20 is higher there) and of its column.
  EXPECT_GT(q(45, 10), 0.95);
}

TEST(StandardizeSimilarity, OptionsAreChecked) {
  EXPECT_THROW(ReadStandardizeOptions({{"bogus", 1}}, "loop.appearance.standardize", "cfg.json"), InputError);
  EXPECT_THROW(ReadStandardizeOptions({{"min_spread_fraction", 0}}, "loop.appearance.standardize", "cfg.json"), InputError);
  EXPECT_THROW(ReadStandardizeOptions({{"method", "median"}}, "loop.appearance.standardize", "cfg.json"), InputError);
  EXPECT_EQ(ReadStandardizeOptions({{"method", "quantile"}}, "loop.appearance.standardize", "cfg.json").method, "quantile");
}

}  // namespace
}  // namespace loopbench::loop
