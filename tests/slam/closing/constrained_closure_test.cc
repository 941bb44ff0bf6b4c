#include "slam/closing/constrained_closure.h"

#include <gtest/gtest.h>

#include "ring.h"
#include "slam/closing/cycle_distribution.h"
#include "slam/io/error.h"

namespace loopbench::closing {
namespace {

// Composes the corrected ring; returns its translation norm and rotation angle.
std::pair<double, double> CycleError(const std::vector<geometry::Rigid3d>& relative) {
  geometry::Rigid3d product;
  for (const auto& t : relative) product = product * t;
  return {product.translation.norm(), geometry::RotationAngleRad(product.rotation)};
}

// A ring of pure translations (no rotation anywhere) whose steps sum to `error` instead of zero.
std::vector<geometry::Rigid3d> StraightRing(int m, const Eigen::Vector3d& error) {
  std::vector<geometry::Rigid3d> ring;
  for (int k = 0; k + 1 < m; ++k) ring.emplace_back(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0.5, 0.1 * (k % 2), 0));
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (const auto& t : ring) sum += t.translation;
  ring.emplace_back(Eigen::Quaterniond::Identity(), -sum + error);
  return ring;
}

TEST(ConstrainedClosure, DriftedRingComposesToIdentity) {
  constexpr int n = 20;
  const auto truth = testing::TrueRing(n);
  const auto vo = testing::DriftedRing(truth, 0.004, Eigen::Vector3d(0.01, -0.005, 0.02));
  const std::vector<Covariance6d> odometry(n, DiagonalCovariance(0.01, 0.002));
  const ConstrainedClosureResult result =
      ConstrainedClosure(vo, truth[n], odometry, DiagonalCovariance(0.001, 0.0002), ConstrainedClosureOptions());
  ASSERT_TRUE(result.success) << result.message;
  EXPECT_GT(result.initial_rotation_error_rad, 0.05);
  EXPECT_GT(result.initial_translation_error_m, 0.1);
  const auto [t_error, r_error] = CycleError(result.relative);
  EXPECT_LT(t_error, 1e-9);
  EXPECT_LT(r_error, 1e-9);
  ASSERT_EQ(result.world_from_cam.size(), vo.size());
  // v_0 fixed; v_n moves to the measurement up to the loop edge's small share of the change.
  EXPECT_LT((result.world_from_cam[0].translation - vo[0].translation).norm(), 1e-15);
  EXPECT_LT((result.world_from_cam[n].translation - truth[n].translation).norm(),
            0.05 * (vo[n].translation - truth[n].translation).norm());
  // Equal odometry covariances: every odometry edge changes by about the same amount.
  double smallest = 1e9, largest = 0;
  for (int k = 0; k < n; ++k) {
    smallest = std::min(smallest, result.delta[k].norm());
    largest = std::max(largest, result.delta[k].norm());
  }
  EXPECT_LT(largest, 2.0 * smallest);
  EXPECT_LE(result.iterations, 10);
}

TEST(ConstrainedClosure, EqualCovariancesSpreadTheChangeEqually) {
  constexpr int m = 8;
  const Eigen::Vector3d error(0.08, -0.04, 0.02);
  // Rotation held almost fixed (tiny rotation covariance): the optimum is then the linear one,
  // every translation changing by -error / m.
  const std::vector<Covariance6d> covariance(m, DiagonalCovariance(0.01, 1e-8));
  const ConstrainedClosureResult result = EnforceLoopConstraint(StraightRing(m, error), covariance, ConstrainedClosureOptions());
  ASSERT_TRUE(result.success) << result.message;
  EXPECT_LT(CycleError(result.relative).first, 1e-9);
  for (int k = 0; k < m; ++k) {
    EXPECT_LT((result.delta[k].head<3>() + error / m).norm(), 1e-7) << k;
    EXPECT_LT(result.delta[k].tail<3>().norm(), 1e-9) << k;
  }
}

TEST(ConstrainedClosure, LowCovarianceEdgeMovesLess) {
  constexpr int m = 6;
  const Eigen::Vector3d error(0.05, 0.03, -0.01);
  std::vector<Covariance6d> covariance(m, DiagonalCovariance(0.01, 1e-8));
  covariance[2] = DiagonalCovariance(0.001, 1e-8);  // 100x smaller variance
  const ConstrainedClosureResult result = EnforceLoopConstraint(StraightRing(m, error), covariance, ConstrainedClosureOptions());
  ASSERT_TRUE(result.success) << result.message;
  EXPECT_LT(CycleError(result.relative).first, 1e-9);
  // Linear optimum: delta_k = -sigma_k^2 / sum_j sigma_j^2 * error.
  const double sum = 5 * 1e-4 + 1e-6;
  for (int k = 0; k < m; ++k) {
    const double share = (k == 2 ? 1e-6 : 1e-4) / sum;
    EXPECT_LT((result.delta[k].head<3>() + share * error).norm(), 1e-7) << k;
  }
  EXPECT_NEAR(result.delta[2].head<3>().norm() * 100, result.delta[0].head<3>().norm(), 1e-7);
}

TEST(ConstrainedClosure, ConsistentRingIsUnchanged) {
  const auto truth = testing::TrueRing(10);
  const std::vector<Covariance6d> odometry(10, DiagonalCovariance(0.01, 0.002));
  const ConstrainedClosureResult result =
      ConstrainedClosure(truth, truth[10], odometry, DiagonalCovariance(0.001, 0.0002), ConstrainedClosureOptions());
  ASSERT_TRUE(result.success);
  for (const auto& d : result.delta) EXPECT_LT(d.norm(), 1e-9);
  EXPECT_LT(result.cost, 1e-12);
}

TEST(ConstrainedClosure, RejectsBadInput) {
  const std::vector<geometry::Rigid3d> ring(3);
  EXPECT_FALSE(EnforceLoopConstraint(ring, std::vector<Covariance6d>(2, Covariance6d::Identity()), {}).success);
  EXPECT_FALSE(EnforceLoopConstraint(ring, std::vector<Covariance6d>(3, Covariance6d::Zero()), {}).success);
  EXPECT_FALSE(EnforceLoopConstraint({geometry::Rigid3d()}, {Covariance6d::Identity()}, {}).success);
  ConstrainedClosureOptions bad;
  bad.max_iterations = 0;
  EXPECT_THROW(bad.Check(), InputError);
}

}  // namespace
}  // namespace loopbench::closing
