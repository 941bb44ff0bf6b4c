#include "slam/odometry/pose_ransac.h"

#include <gtest/gtest.h>

#include <cstdio>

#include "slam/io/error.h"
#include "slam/odometry/robust_pose_refinement.h"
#include "tests/testing/uniform_lcg.h"

namespace loopbench::odometry {
namespace {

geometry::PinholeCamera Camera() { return geometry::PinholeCamera::FromHorizontalFov(320, 240, 70); }

struct Problem {
  geometry::Rigid3d cam_from_world;
  std::vector<cv::Point3d> points;
  std::vector<cv::Point2d> pixels;
  std::vector<bool> is_outlier;
};

// Correspondences of points in front of the camera, exact or with uniform noise of up to
// +-noise_px per axis; a fraction replaced by a random pixel (outliers). Fixed LCG so the data is
// the same everywhere.
Problem MakeProblem(int count, double outlier_fraction, double noise_px = 0) {
  Problem problem;
  problem.cam_from_world = geometry::Rigid3d(
      Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d(0.2, 1, -0.1).normalized())), Eigen::Vector3d(0.4, -0.2, 1.1));
  const geometry::Rigid3d world_from_cam = problem.cam_from_world.Inverse();
  const auto camera = Camera();
  loopbench::testing::UniformLcg uniform(12345);
  for (int i = 0; i < count; ++i) {
    const Eigen::Vector2d pixel(5 + 310 * uniform(), 5 + 230 * uniform());
    const double depth = 1 + 7 * uniform();
    const Eigen::Vector3d point_in_world = world_from_cam * camera.Backproject(pixel, depth);
    problem.points.emplace_back(point_in_world.x(), point_in_world.y(), point_in_world.z());
    const bool outlier = uniform() < outlier_fraction;
    problem.is_outlier.push_back(outlier);
    const double nx = noise_px * (2 * uniform() - 1), ny = noise_px * (2 * uniform() - 1);
    problem.pixels.emplace_back(outlier ? cv::Point2d(320 * uniform(), 240 * uniform())
                                        : cv::Point2d(pixel.x() + nx, pixel.y() + ny));
  }
  return problem;
}

void ExpectPoseNear(const geometry::Rigid3d& a, const geometry::Rigid3d& b, double tolerance) {
  EXPECT_LT((a.translation - b.translation).norm(), tolerance);
  EXPECT_LT(geometry::RotationAngleRad(a.rotation.inverse() * b.rotation), tolerance);
}

TEST(PoseRansac, RecoversKnownPoseWithHalfOutliers) {
  for (const char* solver : {"ap3p", "p3p"}) {
    const Problem problem = MakeProblem(200, 0.5);
    PoseRansacOptions options;
    options.minimal_solver = solver;
    const PoseRansacResult result = EstimatePoseRansac(problem.points, problem.pixels, Camera(), options, 7);
    ASSERT_TRUE(result.success) << solver << ": " << result.message;
    ExpectPoseNear(result.cam_from_world, problem.cam_from_world, 1e-6);
    // Every true inlier is found; an outlier is accepted only if it happens to reproject close.
    int outliers_taken = 0;
    for (size_t i = 0; i < problem.points.size(); ++i) {
      if (!problem.is_outlier[i]) {
        EXPECT_TRUE(result.inliers[i]) << i;
      }
      outliers_taken += problem.is_outlier[i] && result.inliers[i];
    }
    EXPECT_LE(outliers_taken, 2);
    EXPECT_LT(result.rms_reprojection_px, 1e-6);
  }
}

TEST(PoseRansac, IsDeterministicPerStream) {
  const Problem problem = MakeProblem(100, 0.5);
  PoseRansacOptions options;
  options.refine = false;
  const auto a = EstimatePoseRansac(problem.points, problem.pixels, Camera(), options, 3);
  const auto b = EstimatePoseRansac(problem.points, problem.pixels, Camera(), options, 3);
  EXPECT_EQ(a.num_iterations, b.num_iterations);
  EXPECT_EQ(a.inliers, b.inliers);
  EXPECT_EQ(a.cam_from_world.translation, b.cam_from_world.translation);
}

TEST(PoseRansac, ReportsNoConsensusInsteadOfThrowing) {
  Problem problem = MakeProblem(60, 1.0);  // all outliers
  const auto result = EstimatePoseRansac(problem.points, problem.pixels, Camera(), PoseRansacOptions{}, 1);
  EXPECT_FALSE(result.success);
  EXPECT_FALSE(result.message.empty());
  const auto few = EstimatePoseRansac({}, {}, Camera(), PoseRansacOptions{}, 1);
  EXPECT_FALSE(few.success);
}

TEST(PoseRansac, OptionsRoundTripAndRejectBadValues) {
  PoseRansacOptions options;
  options.minimal_solver = "p3p";
  options.seed = 99;
  EXPECT_EQ(ToJson(ReadPoseRansacOptions(ToJson(options), "t.json")), ToJson(options));
  EXPECT_THROW(ReadPoseRansacOptions(nlohmann::json{{"minimal_solver", "epnp"}}, "t.json"), InputError);
  EXPECT_THROW(ReadPoseRansacOptions(nlohmann::json{{"threshold", 1}}, "t.json"), InputError);
}

double TranslationError(const geometry::Rigid3d& a, const geometry::Rigid3d& b) {
  return (a.translation - b.translation).norm();
}

TEST(PoseRansac, LocalOptimizationFindsMoreInliersAndABetterPoseUnderNoise) {
  // Noisy tracks (up to 0.6 px per axis) under a 1 px threshold, 40 % outliers: a minimal
  // sample's pose is off by its points' noise, so scoring it unrefined undercounts.
  const Problem problem = MakeProblem(120, 0.4, 0.6);
  PoseRansacOptions options;
  options.max_reprojection_px = 1.0;
  options.refine = false;
  options.robust_refine = false;
  options.min_iterations = 5;
  int inliers_plain = 0, inliers_lo = 0;
  double error_plain = 0, error_lo = 0;
  for (std::uint64_t stream = 0; stream < 20; ++stream) {
    options.local_optimization = false;
    const auto plain = EstimatePoseRansac(problem.points, problem.pixels, Camera(), options, stream);
    options.local_optimization = true;
    const auto lo = EstimatePoseRansac(problem.points, problem.pixels, Camera(), options, stream);
    ASSERT_TRUE(plain.success && lo.success);
    inliers_plain += plain.num_inliers;
    inliers_lo += lo.num_inliers;
    error_plain += TranslationError(plain.cam_from_world, problem.cam_from_world);
    error_lo += TranslationError(lo.cam_from_world, problem.cam_from_world);
  }
  std::printf("inliers %d vs %d, error %.5f vs %.5f\n", inliers_lo, inliers_plain, error_lo, error_plain);
  EXPECT_GT(inliers_lo, inliers_plain);
  EXPECT_LT(error_lo, 0.7 * error_plain);
}

TEST(RobustPoseRefinement, RecoversThePoseFromAPerturbedStartDespiteGrossOutliers) {
  const Problem problem = MakeProblem(100, 0.3);
  const geometry::Rigid3d start(
      Eigen::Quaterniond(Eigen::AngleAxisd(0.01, Eigen::Vector3d::UnitY())) * problem.cam_from_world.rotation,
      problem.cam_from_world.translation + Eigen::Vector3d(0.01, -0.005, 0.01));
  // Random-pixel outliers that land within max_residual_px of their point would pull; with
  // these data none does (checked by the exact result).
  const geometry::Rigid3d refined = RefinePoseRobust(start, problem.points, problem.pixels, Camera(), {0.3, 4.0, 20});
  ExpectPoseNear(refined, problem.cam_from_world, 1e-7);
}

TEST(RobustPoseRefinement, HuberWeightsResistBiasedTracksThatLeastSquaresFollows) {
  // 70 exact tracks and 30 biased by 2 px to the right: least squares splits the difference,
  // Huber weights (0.3 px) stay with the majority.
  Problem problem = MakeProblem(100, 0.0);
  for (size_t i = 0; i < 30; ++i) problem.pixels[i].x += 2.0;
  const geometry::Rigid3d robust =
      RefinePoseRobust(problem.cam_from_world, problem.points, problem.pixels, Camera(), {0.3, 4.0, 30});
  const geometry::Rigid3d least_squares =
      RefinePoseRobust(problem.cam_from_world, problem.points, problem.pixels, Camera(), {1e9, 4.0, 30});
  const auto error_deg = [&](const geometry::Rigid3d& pose) {
    return geometry::RotationAngleRad(pose.rotation.inverse() * problem.cam_from_world.rotation) * 180 / M_PI;
  };
  const double robust_deg = error_deg(robust), ls_deg = error_deg(least_squares);
  std::printf("robust %.4f deg, least squares %.4f deg\n", robust_deg, ls_deg);
  EXPECT_GT(ls_deg, 0.05);
  EXPECT_LT(robust_deg, 0.5 * ls_deg);
}

}  // namespace
}  // namespace loopbench::odometry
