#include "slam/odometry/drift_injection.h"

#include <gtest/gtest.h>

#include <cmath>

#include "slam/io/error.h"

namespace loopbench::odometry {
namespace {

// A step turns about the vertical through the camera: the camera centre stays, the heading
// turns by rate x distance, and a point 1 m in front of the camera moves on a circle around it.
TEST(DriftInjection, StepTurnsAboutTheCameraCentre) {
  DriftInjectionOptions options;
  options.yaw_deg_per_m = 2.0;
  ASSERT_TRUE(options.active());
  const geometry::Rigid3d world_from_cam(Eigen::Quaterniond(Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitZ())),
                                         Eigen::Vector3d(3, -1, 1.2));
  const geometry::Rigid3d step = DriftStep(options, world_from_cam, 0.5);  // 1 degree
  EXPECT_LT((step * world_from_cam.translation - world_from_cam.translation).norm(), 1e-12);
  EXPECT_NEAR(geometry::RotationAngleRad(step.rotation), M_PI / 180.0, 1e-12);
  EXPECT_LT((step.rotation * Eigen::Vector3d::UnitZ() - Eigen::Vector3d::UnitZ()).norm(), 1e-12);
  const Eigen::Vector3d point = world_from_cam.translation + Eigen::Vector3d(1, 0, 0);
  EXPECT_NEAR((step * point - world_from_cam.translation).norm(), 1.0, 1e-12);
  EXPECT_NEAR((step * point - point).norm(), 2 * std::sin(M_PI / 360.0), 1e-12);
}

TEST(DriftInjection, OffByDefaultAndChecked) {
  EXPECT_FALSE(DriftInjectionOptions{}.active());
  const DriftInjectionOptions back =
      ReadDriftInjectionOptions(ToJson(DriftInjectionOptions{.yaw_deg_per_m = 1.5}), "t.json");
  EXPECT_EQ(back.yaw_deg_per_m, 1.5);
  EXPECT_THROW(ReadDriftInjectionOptions(nlohmann::json{{"yaw", 1}}, "t.json"), InputError);
  EXPECT_THROW(ReadDriftInjectionOptions(nlohmann::json{{"yaw_deg_per_m", 100}}, "t.json"), InputError);
  EXPECT_THROW(ReadDriftInjectionOptions(nlohmann::json{{"axis_x", 0}, {"axis_y", 0}, {"axis_z", 0}}, "t.json"),
               InputError);
}

}  // namespace
}  // namespace loopbench::odometry
