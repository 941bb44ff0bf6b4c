#include "slam/odometry/stereo_odometry.h"

#include <gtest/gtest.h>

#include "slam/io/error.h"
#include "tests/slam/features/stereo_texture.h"

namespace loopbench::odometry {
namespace {

using testing::RenderWall;

geometry::StereoRig Rig() {
  geometry::StereoRig rig;
  rig.camera = geometry::PinholeCamera::FromHorizontalFov(160, 120, 60);
  rig.baseline_m = 0.12;
  return rig;
}

// Frame i of a rig moving along x in front of the textured wall at z = 1.5 m, step_m per frame.
FrameResult WallFrame(StereoOdometry& odometry, const std::vector<testing::Wave>& waves,
                      const geometry::StereoRig& rig, double step_m, int i) {
  return odometry.ProcessFrame(i, i, RenderWall(waves, rig.camera, step_m * i, 1.5),
                               RenderWall(waves, rig.camera, step_m * i + rig.baseline_m, 1.5));
}

TEST(StereoOdometry, TriangulatedLandmarksLieOnTheWall) {
  const auto rig = Rig();
  const auto waves = testing::TextureWaves(21);
  const double wall_z_m = 1.5;
  StereoOdometry odometry(rig, OdometryOptions{});
  const auto result = odometry.ProcessFrame(0, 0, RenderWall(waves, rig.camera, 0, wall_z_m),
                                            RenderWall(waves, rig.camera, rig.baseline_m, wall_z_m));
  EXPECT_TRUE(result.is_keyframe);
  ASSERT_GT(odometry.global_map().landmarks().size(), 40u);
  for (const auto& landmark : odometry.global_map().landmarks()) {
    // 0.05 px of disparity at d = 11 px is 0.5 % of depth.
    EXPECT_NEAR(landmark.point_in_world.z(), wall_z_m, 0.01 * wall_z_m);
    // Round trip: the landmark projects back onto the corner it came from.
    const auto pixel = rig.camera.Project(landmark.point_in_world);
    ASSERT_TRUE(pixel);
    EXPECT_NEAR(pixel->x(), landmark.keyframe_px.x, 1e-6);
    EXPECT_NEAR(pixel->y(), landmark.keyframe_px.y, 1e-6);
  }
  ASSERT_EQ(odometry.global_map().keyframes().size(), 1u);
}

TEST(StereoOdometry, FollowsASidewaysMotionAndMakesKeyframes) {
  const auto rig = Rig();
  const auto waves = testing::TextureWaves(22);
  const double wall_z_m = 1.5, step_m = 0.04;
  OdometryOptions options;
  options.harris.max_corners = 200;
  StereoOdometry odometry(rig, options);
  FrameResult last;
  int keyframes = 0;
  const int frames = 40;
  for (int i = 0; i < frames; ++i) {
    const double x = i * step_m;
    last = odometry.ProcessFrame(i, i * 100'000'000LL, RenderWall(waves, rig.camera, x, wall_z_m),
                                 RenderWall(waves, rig.camera, x + rig.baseline_m, wall_z_m));
    EXPECT_FALSE(last.tracking_lost) << i << ": " << last.message;
    keyframes += last.is_keyframe;
    EXPECT_NEAR(last.world_from_cam.translation.x(), x, 0.01 + 0.01 * x) << i;
  }
  // 1.56 m sideways at 1.5 m, about the width of the view: keyframes must follow.
  EXPECT_GE(keyframes, 3);
  EXPECT_NEAR(last.world_from_cam.translation.x(), (frames - 1) * step_m, 0.03);
  EXPECT_LT(std::abs(last.world_from_cam.translation.z()), 0.03);
  EXPECT_LT(geometry::RotationAngleRad(last.world_from_cam.rotation), 0.01);
}

TEST(StereoOdometry, RefinementAveragesStereoAndKeepsLandmarksOnTheWall) {
  const auto rig = Rig();
  const auto waves = testing::TextureWaves(24);
  const double wall_z_m = 1.5, step_m = 0.01;
  OdometryOptions options;
  options.harris.max_corners = 200;
  ASSERT_TRUE(options.refine.enabled);
  StereoOdometry odometry(rig, options);
  int refined = 0;
  for (int i = 0; i < 6; ++i) {
    const double x = i * step_m;
    const auto result = odometry.ProcessFrame(i, i, RenderWall(waves, rig.camera, x, wall_z_m),
                                              RenderWall(waves, rig.camera, x + rig.baseline_m, wall_z_m));
    ASSERT_FALSE(result.tracking_lost) << result.message;
    if (i > 0) {
      EXPECT_GT(result.num_refined, result.num_inliers / 2) << i;
    }
    refined += result.num_refined;
  }
  EXPECT_GT(refined, 0);
  int multi = 0;
  for (const auto& landmark : odometry.local_map().landmarks) {
    EXPECT_NEAR(landmark.point_in_world.z(), wall_z_m, 0.01 * wall_z_m);
    multi += landmark.num_stereo_observations > 1;
    // The global map holds the refined point too.
    const auto& global = odometry.global_map().landmarks()[static_cast<size_t>(landmark.id)];
    EXPECT_EQ(global.point_in_world, landmark.point_in_world);
  }
  EXPECT_GT(multi, 20);
}

// Injected drift is consistent: the map turns with the pose, so the next frames track on and the
// heading error is what was injected (rate x distance), not undone by the old landmarks.
TEST(StereoOdometry, InjectedDriftAccumulatesAsInjected) {
  const auto rig = Rig();
  const auto waves = testing::TextureWaves(26);
  OdometryOptions options;
  options.harris.max_corners = 200;
  options.drift.yaw_deg_per_m = 20.0;
  StereoOdometry odometry(rig, options);
  const double step_m = 0.01;
  FrameResult last;
  for (int i = 0; i < 8; ++i) {
    last = WallFrame(odometry, waves, rig, step_m, i);
    ASSERT_FALSE(last.tracking_lost) << i << ": " << last.message;
  }
  const double injected_deg = 20.0 * 7 * step_m;  // 1.4 degrees over 7 steps
  EXPECT_NEAR(geometry::RotationAngleRad(last.world_from_cam.rotation) * 180 / M_PI, injected_deg, 0.2 * injected_deg);
}

// The sliding-window bundle adjustment inside the odometry: it runs every frame after the first
// and keeps the pose on the truth.
TEST(StereoOdometry, WindowBundleAdjustmentTracksTheWall) {
  const auto rig = Rig();
  const auto waves = testing::TextureWaves(27);
  OdometryOptions options;
  options.harris.max_corners = 200;
  options.window.enabled = true;
  StereoOdometry odometry(rig, options);
  const double step_m = 0.02;
  FrameResult last;
  for (int i = 0; i < 8; ++i) {
    last = WallFrame(odometry, waves, rig, step_m, i);
    ASSERT_FALSE(last.tracking_lost) << i << ": " << last.message;
    if (i > 0) {
      EXPECT_TRUE(last.window_optimized) << i;
    }
  }
  EXPECT_NEAR(last.world_from_cam.translation.x(), 7 * step_m, 0.01);
  EXPECT_LT(geometry::RotationAngleRad(last.world_from_cam.rotation), 0.01);
}

TEST(StereoOdometry, RunsAreBitIdentical) {
  const auto rig = Rig();
  const auto waves = testing::TextureWaves(25);
  std::vector<geometry::Rigid3d> poses[2];
  for (auto& run : poses) {
    OdometryOptions options;
    options.harris.max_corners = 200;
    StereoOdometry odometry(rig, options);
    for (int i = 0; i < 8; ++i) {
      run.push_back(odometry
                        .ProcessFrame(i, i, RenderWall(waves, rig.camera, 0.02 * i, 1.5),
                                      RenderWall(waves, rig.camera, 0.02 * i + rig.baseline_m, 1.5))
                        .world_from_cam);
    }
  }
  for (size_t i = 0; i < poses[0].size(); ++i) {
    EXPECT_EQ(poses[0][i].translation, poses[1][i].translation) << i;
    EXPECT_EQ(poses[0][i].rotation.coeffs(), poses[1][i].rotation.coeffs()) << i;
  }
}

TEST(StereoOdometry, ReportsLossOnABlankImageAndRecovers) {
  const auto rig = Rig();
  const auto waves = testing::TextureWaves(23);
  StereoOdometry odometry(rig, OdometryOptions{});
  const cv::Mat left = RenderWall(waves, rig.camera, 0, 1.5), right = RenderWall(waves, rig.camera, 0.12, 1.5);
  odometry.ProcessFrame(0, 0, left, right);
  const cv::Mat blank(left.size(), CV_8UC1, cv::Scalar(100));
  const auto lost = odometry.ProcessFrame(1, 1, blank, blank);
  EXPECT_TRUE(lost.tracking_lost);
  EXPECT_FALSE(lost.message.empty());
  odometry.ProcessFrame(2, 2, left, right);  // new local map from the textured frame
  const auto back = odometry.ProcessFrame(3, 3, left, right);
  EXPECT_FALSE(back.tracking_lost) << back.message;
}

TEST(StereoOdometry, OptionsRoundTripAndRejectUnknownKeys) {
  OdometryOptions options;
  options.keyframe.min_inliers = 33;
  options.keyframe.max_keep_reprojection_px = 1.5;
  options.refine.enabled = false;
  options.refine.pyramid_levels = 3;
  options.stereo.method = "klt2d";
  const auto json = ToJson(options);
  const auto back = ReadOdometryOptions(json["features"], json["odometry"], "t.json");
  EXPECT_EQ(ToJson(back), json);
  EXPECT_THROW(ReadOdometryOptions(nlohmann::json{{"harris", {{"k", 1}}}}, nullptr, "t.json"), InputError);
  EXPECT_THROW(ReadOdometryOptions(nullptr, nlohmann::json{{"keyframes", nlohmann::json::object()}}, "t.json"), InputError);
  EXPECT_THROW(ReadOdometryOptions(nullptr, nlohmann::json{{"refine", {{"levels", 2}}}}, "t.json"), InputError);
  EXPECT_THROW(ReadOdometryOptions(nullptr, nlohmann::json{{"refine", {{"max_disparity_change_px", 0}}}}, "t.json"),
               InputError);
  EXPECT_THROW(ReadOdometryOptions(nullptr, nlohmann::json{{"keyframe", {{"max_keep_reprojection_px", -1}}}}, "t.json"),
               InputError);
}

TEST(SpatialSpread, IsZeroForAClumpAndLargeForSpreadPoints) {
  EXPECT_EQ(SpatialSpread({{5, 5}, {5, 5}}, {100, 100}), 0.0);
  EXPECT_NEAR(SpatialSpread({{0, 0}, {100, 0}}, {100, 100}), 50 / std::hypot(100, 100), 1e-12);
}

}  // namespace
}  // namespace loopbench::odometry
