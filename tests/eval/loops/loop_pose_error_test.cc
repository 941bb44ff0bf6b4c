#include "eval/loops/loop_pose_error.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace loopbench::eval {
namespace {

io::StampedTrajectory TwoPoses(const geometry::Rigid3d& world_from_match, const geometry::Rigid3d& world_from_query) {
  io::StampedTrajectory groundtruth(2);
  groundtruth[0].timestamp_ns = 0;
  groundtruth[0].world_from_cam = world_from_match;
  groundtruth[1].timestamp_ns = 1'000'000'000;
  groundtruth[1].world_from_cam = world_from_query;
  return groundtruth;
}

TEST(LoopPoseError, GroundTruthMapsQueryPointsIntoTheMatchCamera) {
  const geometry::Rigid3d world_from_match(Eigen::Quaterniond(Eigen::AngleAxisd(1.1, Eigen::Vector3d::UnitZ())),
                                           Eigen::Vector3d(4, -1, 1.5));
  const geometry::Rigid3d world_from_query(Eigen::Quaterniond(Eigen::AngleAxisd(-0.4, Eigen::Vector3d(0.2, 1, 0.1).normalized())),
                                           Eigen::Vector3d(-2, 3, 1.2));
  const geometry::Rigid3d match_from_query = GroundTruthMatchFromQuery(TwoPoses(world_from_match, world_from_query), 1, 0);
  const Eigen::Vector3d point_in_query(0.3, -0.2, 5.0);
  const Eigen::Vector3d point_in_world = world_from_query * point_in_query;
  const Eigen::Vector3d point_in_match = world_from_match.RotationMatrix().transpose() * (point_in_world - world_from_match.translation);
  EXPECT_LT((match_from_query * point_in_query - point_in_match).norm(), 1e-12);
}

TEST(LoopPoseError, KnownOffsetGivesItsTranslationAndAngle) {
  const geometry::Rigid3d world_from_match(Eigen::Quaterniond(Eigen::AngleAxisd(0.8, Eigen::Vector3d(1, 2, -1).normalized())),
                                           Eigen::Vector3d(1, 2, 1.5));
  const geometry::Rigid3d world_from_query(Eigen::Quaterniond(Eigen::AngleAxisd(2.5, Eigen::Vector3d(0, 0.3, 1).normalized())),
                                           Eigen::Vector3d(-3, 0.5, 1.4));
  const geometry::Rigid3d gt = GroundTruthMatchFromQuery(TwoPoses(world_from_match, world_from_query), 1, 0);
  // The estimate off by 0.3 m and 5 deg about an oblique axis, applied in the query camera.
  const Eigen::Vector3d offset_m = 0.3 * Eigen::Vector3d(2, -1, 2).normalized();
  const geometry::Rigid3d offset(Eigen::Quaterniond(Eigen::AngleAxisd(5.0 * std::numbers::pi / 180, Eigen::Vector3d(1, 1, 0).normalized())),
                                 offset_m);
  const geometry::Rigid3d estimate = gt * offset;
  const LoopPoseError error = ComputeLoopPoseError(gt, estimate);
  EXPECT_NEAR(error.translation_m, 0.3, 1e-9);
  EXPECT_NEAR(error.rotation_deg, 5.0, 1e-9);
  // The translation error is the distance between the estimated and the true query camera centre.
  EXPECT_NEAR((estimate.translation - gt.translation).norm(), error.translation_m, 1e-12);
  // Swapping estimate and ground truth gives the same magnitudes.
  const LoopPoseError swapped = ComputeLoopPoseError(estimate, gt);
  EXPECT_NEAR(swapped.translation_m, 0.3, 1e-9);
  EXPECT_NEAR(swapped.rotation_deg, 5.0, 1e-9);
}

TEST(LoopPoseError, SamePoseAndIdentityEstimateGiveZero) {
  const geometry::Rigid3d pose(Eigen::Quaterniond(Eigen::AngleAxisd(1.9, Eigen::Vector3d(0.5, -1, 0.25).normalized())),
                               Eigen::Vector3d(2, -2, 1.5));
  const geometry::Rigid3d gt = GroundTruthMatchFromQuery(TwoPoses(pose, pose), 1, 0);
  const LoopPoseError error = ComputeLoopPoseError(gt, geometry::Rigid3d::Identity());
  EXPECT_LT(error.translation_m, 1e-12);
  EXPECT_LT(error.rotation_deg, 1e-6);
  // And the identity estimate of a different pose is not zero.
  const geometry::Rigid3d moved(pose.rotation, pose.translation + Eigen::Vector3d(0, 0, 0.5));
  EXPECT_NEAR(ComputeLoopPoseError(GroundTruthMatchFromQuery(TwoPoses(pose, moved), 1, 0), geometry::Rigid3d::Identity())
                  .translation_m,
              0.5, 1e-12);
}

}  // namespace
}  // namespace loopbench::eval
