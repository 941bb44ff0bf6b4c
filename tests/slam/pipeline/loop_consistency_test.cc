#include "slam/pipeline/loop_consistency.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

namespace loopbench::pipeline {
namespace {

using geometry::Rigid3d;

// The odometry's pose at a frame: walking along x, turning slowly, 10 m from the origin so that a
// world-frame comparison would inflate rotation errors.
Rigid3d OdometryPose(int frame) {
  const double yaw = 0.01 * frame;
  return Rigid3d(Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitY())),
                 Eigen::Vector3d(10 + 0.05 * frame, 0, 3));
}

// The drift every true loop corrects: 20 cm and 2 deg, the same at every frame.
const Rigid3d kTrueCorrection(Eigen::Quaterniond(Eigen::AngleAxisd(2 * M_PI / 180, Eigen::Vector3d::UnitZ())),
                              Eigen::Vector3d(0.2, -0.1, 0.05));

// A loop pose: the true correction applied to the odometry, then an error in the camera frame.
Rigid3d LoopPose(int frame, const Eigen::Vector3d& error_m = Eigen::Vector3d::Zero(), double error_deg = 0) {
  const Rigid3d error(Eigen::Quaterniond(Eigen::AngleAxisd(error_deg * M_PI / 180, Eigen::Vector3d::UnitX())),
                      error_m);
  return kTrueCorrection * OdometryPose(frame) * error;
}

TEST(LoopConsistency, TheFirstLoopWaitsAndTheNextThatAgreesConfirmsIt) {
  LoopConsistency consistency(0.08, 1.5, 3);
  EXPECT_TRUE(consistency.Agreeing(10, OdometryPose(10), LoopPose(10)).empty());
  EXPECT_EQ(consistency.Agreeing(11, OdometryPose(11), LoopPose(11, {0.05, 0, 0}, 1.0)), std::vector<int>{10});
}

TEST(LoopConsistency, AWrongPoseInARowDoesNotKeepItsSuccessorWaiting) {
  LoopConsistency consistency(0.08, 1.5, 3);
  consistency.Agreeing(20, OdometryPose(20), LoopPose(20));
  // 30 cm off: it agrees with nothing ...
  EXPECT_TRUE(consistency.Agreeing(21, OdometryPose(21), LoopPose(21, {0.3, 0, 0})).empty());
  // ... and the good loop after it agrees with the one before it.
  EXPECT_EQ(consistency.Agreeing(22, OdometryPose(22), LoopPose(22, {0, 0.03, 0})), std::vector<int>{20});
}

TEST(LoopConsistency, EveryRecentLoopThatAgreesIsReported) {
  LoopConsistency consistency(0.08, 1.5, 3);
  consistency.Agreeing(30, OdometryPose(30), LoopPose(30));
  consistency.Agreeing(31, OdometryPose(31), LoopPose(31, {0, 0, 0.02}));
  EXPECT_EQ(consistency.Agreeing(32, OdometryPose(32), LoopPose(32)), (std::vector<int>{30, 31}));
}

TEST(LoopConsistency, LoopsOlderThanTheWindowAreForgotten) {
  LoopConsistency consistency(0.08, 1.5, 3);
  consistency.Agreeing(40, OdometryPose(40), LoopPose(40));
  EXPECT_TRUE(consistency.Agreeing(44, OdometryPose(44), LoopPose(44)).empty());
  EXPECT_EQ(consistency.Agreeing(47, OdometryPose(47), LoopPose(47)), std::vector<int>{44});
}

TEST(LoopConsistency, ToleranceHoldsInTranslationAndRotation) {
  LoopConsistency consistency(0.08, 1.5, 3);
  consistency.Agreeing(50, OdometryPose(50), LoopPose(50));
  EXPECT_TRUE(consistency.Agreeing(51, OdometryPose(51), LoopPose(51, {0.09, 0, 0})).empty());
  EXPECT_TRUE(consistency.Agreeing(52, OdometryPose(52), LoopPose(52, {}, 1.6)).empty());
  EXPECT_EQ(consistency.Agreeing(53, OdometryPose(53), LoopPose(53, {-0.07, 0, 0}, -1.4)), std::vector<int>{50});
}

TEST(LoopConsistency, AfterAClosingALoopAskingForNoCorrectionAgrees) {
  LoopConsistency consistency(0.08, 1.5, 3);
  consistency.Agreeing(60, OdometryPose(60), LoopPose(60));
  consistency.ResetAfterClosing(61);
  // The odometry now sits on the corrected map: a right loop asks for no correction.
  EXPECT_EQ(consistency.Agreeing(62, OdometryPose(62), OdometryPose(62)), std::vector<int>{61});
  // The loop of frame 60 asked for a correction that is now applied: it was forgotten.
  LoopConsistency other(0.08, 1.5, 3);
  other.Agreeing(60, OdometryPose(60), LoopPose(60));
  other.ResetAfterClosing(61);
  EXPECT_TRUE(other.Agreeing(62, OdometryPose(62), LoopPose(62)).empty());
}

TEST(LoopConsistency, ClearForgetsEverything) {
  LoopConsistency consistency(0.08, 1.5, 3);
  consistency.Agreeing(70, OdometryPose(70), LoopPose(70));
  consistency.Clear();
  EXPECT_TRUE(consistency.Agreeing(71, OdometryPose(71), LoopPose(71)).empty());
}

}  // namespace
}  // namespace loopbench::pipeline
