#include "slam/odometry/window_bundle.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "slam/io/error.h"
#include "tests/testing/uniform_lcg.h"

namespace loopbench::odometry {
namespace {

geometry::StereoRig Rig() {
  geometry::StereoRig rig;
  rig.camera = geometry::PinholeCamera::FromHorizontalFov(320, 240, 66);
  rig.baseline_m = 0.12;
  return rig;
}

// Fixed LCG so the data is the same everywhere.
struct Uniform : loopbench::testing::UniformLcg {
  Uniform() : UniformLcg(99) {}
};

// The exact stereo observation of `point_in_world` from `world_from_cam`.
WindowObservation Observe(const geometry::StereoRig& rig, const geometry::Rigid3d& world_from_cam,
                          std::int64_t id, const Eigen::Vector3d& point_in_world) {
  const Eigen::Vector3d p = world_from_cam.Inverse() * point_in_world;
  const auto px = rig.camera.Project(p);
  EXPECT_TRUE(px.has_value());
  WindowObservation observation;
  observation.landmark_id = id;
  observation.left_px = cv::Point2f(static_cast<float>(px->x()), static_cast<float>(px->y()));
  observation.disparity_px = rig.DisparityPx(p.z());
  return observation;
}

double PositionError(const geometry::Rigid3d& a, const geometry::Rigid3d& b) {
  return (a.translation - b.translation).norm();
}

// Five frames moving forward through 200 points; the oldest pose is exact (the gauge), the
// others and the points start perturbed. Exact observations: the window must recover the truth.
TEST(WindowBundle, RecoversPosesAndPointsFromExactObservations) {
  const geometry::StereoRig rig = Rig();
  WindowBundleOptions options;
  options.enabled = true;
  options.num_frames = 5;
  options.max_iterations = 20;
  WindowBundle window(rig, options);
  Uniform uniform;
  LocalMap local;
  GlobalMap global;
  std::vector<Eigen::Vector3d> truth;
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector3d point((uniform() - 0.5) * 4, (uniform() - 0.5) * 3, 2 + 4 * uniform());
    truth.push_back(point);
    Landmark landmark;
    landmark.id = i;
    landmark.point_in_world = point + 0.03 * Eigen::Vector3d(uniform() - 0.5, uniform() - 0.5, uniform() - 0.5);
    local.landmarks.push_back(landmark);
    local.last_px.emplace_back(0, 0);
  }
  global.AddLandmarks(local.landmarks);
  std::vector<geometry::Rigid3d> true_poses;
  for (int f = 0; f < 5; ++f) {
    const geometry::Rigid3d world_from_cam(Eigen::Quaterniond(Eigen::AngleAxisd(0.02 * f, Eigen::Vector3d::UnitY())),
                                           Eigen::Vector3d(0.01 * f, 0, 0.04 * f));
    true_poses.push_back(world_from_cam);
    WindowFrame frame;
    frame.frame_index = f;
    frame.world_from_cam = world_from_cam;
    if (f > 0) frame.world_from_cam.translation += Eigen::Vector3d(0.01, -0.008, 0.012);
    for (int i = 0; i < 200; ++i) frame.observations.push_back(Observe(rig, world_from_cam, i, truth[i]));
    // Every fourth observation has no right-image match: the left-only residual.
    for (int i = 0; i < 200; i += 4) frame.observations[i].disparity_px = std::numeric_limits<double>::quiet_NaN();
    window.AddFrame(frame, &local);
  }
  const WindowBundleResult result = window.Optimize(&local, &global);
  ASSERT_TRUE(result.optimized);
  EXPECT_EQ(result.num_frames, 5);
  EXPECT_EQ(result.num_landmarks, 200);
  EXPECT_EQ(result.num_observations, 1000);
  EXPECT_LT(result.final_cost, 1e-6 * result.initial_cost);
  EXPECT_LT(PositionError(window.newest_world_from_cam(), true_poses.back()), 1e-4);
  for (int i = 0; i < 200; ++i) {
    EXPECT_LT((local.landmarks[i].point_in_world - truth[i]).norm(), 1e-3) << i;
    EXPECT_EQ(global.landmarks()[i].point_in_world, local.landmarks[i].point_in_world);
  }
}

// A stereo observation's prior has full rank and its mean is the triangulated point; a
// left-only one constrains only the two directions across the ray.
TEST(WindowBundle, PriorOfOneObservation) {
  const geometry::StereoRig rig = Rig();
  const geometry::Rigid3d world_from_cam(Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitY())),
                                         Eigen::Vector3d(0.5, 0.1, -1));
  const Eigen::Vector3d point(1.0, 0.4, 3.0);
  Landmark landmark;
  landmark.point_in_world = point + Eigen::Vector3d(0.02, -0.01, 0.05);  // linearised away from the truth
  const WindowObservation stereo = Observe(rig, world_from_cam, 0, point);
  AddObservationToPrior(rig, world_from_cam.Inverse(), stereo, &landmark);
  const Eigen::Vector3d mean = landmark.prior_information.ldlt().solve(landmark.prior_information_vector);
  // One Gauss-Newton step from 5 cm off: within a few mm of the point.
  EXPECT_LT((mean - point).norm(), 5e-3);

  Landmark left_only;
  left_only.point_in_world = point;
  WindowObservation mono = stereo;
  mono.disparity_px = std::numeric_limits<double>::quiet_NaN();
  AddObservationToPrior(rig, world_from_cam.Inverse(), mono, &left_only);
  const Eigen::Vector3d ray = (point - world_from_cam.translation).normalized();
  EXPECT_LT((left_only.prior_information * ray).norm(), 1e-9 * left_only.prior_information.norm());
  EXPECT_GT(left_only.prior_information.trace(), 0);
}

// Leaving the window turns observations into priors: with a 2-frame window and 3 frames added,
// the first frame's stereo observation is the landmark's whole prior, centred on the point.
TEST(WindowBundle, DroppedFramesBecomePriors) {
  const geometry::StereoRig rig = Rig();
  WindowBundleOptions options;
  options.enabled = true;
  options.num_frames = 2;
  WindowBundle window(rig, options);
  LocalMap local;
  Landmark landmark;
  landmark.id = 0;
  landmark.point_in_world = Eigen::Vector3d(0.2, 0.1, 3);
  local.landmarks.push_back(landmark);
  local.last_px.emplace_back(0, 0);
  for (int f = 0; f < 3; ++f) {
    WindowFrame frame;
    frame.frame_index = f;
    frame.world_from_cam.translation = Eigen::Vector3d(0, 0, 0.05 * f);
    frame.observations.push_back(Observe(rig, frame.world_from_cam, 0, landmark.point_in_world));
    window.AddFrame(frame, &local);
  }
  // Frame 0 left the window: exactly one stereo observation in the prior.
  EXPECT_GT(local.landmarks[0].prior_information.determinant(), 0);
  const Eigen::Vector3d mean =
      local.landmarks[0].prior_information.ldlt().solve(local.landmarks[0].prior_information_vector);
  EXPECT_LT((mean - landmark.point_in_world).norm(), 1e-6);  // pixels are stored as float
}

TEST(WindowBundle, OptionsRoundTripAndErrors) {
  WindowBundleOptions options;
  options.enabled = true;
  options.num_frames = 7;
  options.huber_px = 2;
  const WindowBundleOptions back = ReadWindowBundleOptions(ToJson(options), "t.json");
  EXPECT_TRUE(back.enabled);
  EXPECT_EQ(back.num_frames, 7);
  EXPECT_EQ(back.huber_px, 2);
  EXPECT_THROW(ReadWindowBundleOptions(nlohmann::json{{"frames", 3}}, "t.json"), InputError);
  EXPECT_THROW(ReadWindowBundleOptions(nlohmann::json{{"num_frames", 1}}, "t.json"), InputError);
  EXPECT_THROW(ReadWindowBundleOptions(nlohmann::json{{"huber_px", 0}}, "t.json"), InputError);
}

}  // namespace
}  // namespace loopbench::odometry
