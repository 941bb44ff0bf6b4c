#include "eval/oracle/correspondence_oracle.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <limits>

#include "eval/oracle/overlap.h"

namespace loopbench::eval {
namespace {

const geometry::PinholeCamera kCamera = geometry::PinholeCamera::FromHorizontalFov(64, 48, 90.0);
constexpr double kPlaneZ = 5.0;  // the world plane z = 5

// Exact z-depth of the plane z = kPlaneZ seen from `world_from_cam`, optionally with an occluding
// region (pixels in `occluder`) at 2 m.
cv::Mat PlaneDepth(const geometry::Rigid3d& world_from_cam, cv::Rect occluder = {}) {
  cv::Mat depth(kCamera.height_px, kCamera.width_px, CV_32FC1);
  for (int y = 0; y < depth.rows; ++y) {
    for (int x = 0; x < depth.cols; ++x) {
      const Eigen::Vector3d ray_in_world = world_from_cam.rotation * kCamera.RayDirection(Eigen::Vector2d(x, y));
      const double t = (kPlaneZ - world_from_cam.translation.z()) / ray_in_world.z();  // z-depth: ray has z = 1
      depth.at<float>(y, x) = t > 0 ? static_cast<float>(t) : std::numeric_limits<float>::infinity();
      if (occluder.contains(cv::Point(x, y))) depth.at<float>(y, x) = 2.0f;
    }
  }
  return depth;
}

const geometry::Rigid3d kPoseJ(Eigen::Quaterniond(Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitY())),
                               Eigen::Vector3d(0.5, -0.2, 0.3));

// Analytic projection of pixel u of frame i (identity pose, depth 5) into frame j.
std::optional<Eigen::Vector2d> Expected(const Eigen::Vector2d& u) {
  const Eigen::Vector3d x = kCamera.Backproject(u, kPlaneZ);
  return kCamera.Project(kPoseJ.Inverse() * x);
}

TEST(CorrespondenceOracle, ReproducesExactCorrespondencesOfAPlanePair) {
  const CorrespondenceOracle oracle(kCamera, {});
  const OracleFrame i{PlaneDepth(geometry::Rigid3d()), geometry::Rigid3d()};
  const OracleFrame j{PlaneDepth(kPoseJ), kPoseJ};
  int visible = 0, outside = 0;
  for (int y = 0; y < 48; y += 3) {
    for (int x = 0; x < 64; x += 3) {
      const Eigen::Vector2d u(x, y);
      const Transfer t = oracle.TransferPixel(i, j, u);
      ASSERT_TRUE(t.source_valid);
      const std::optional<Eigen::Vector2d> e = Expected(u);
      ASSERT_TRUE(e.has_value());
      EXPECT_NEAR((t.pixel_in_j - *e).norm(), 0.0, 1e-9);
      EXPECT_EQ(t.visible, kCamera.Contains(*e));
      visible += t.visible;
      outside += !kCamera.Contains(*e);
      if (t.visible) {
        EXPECT_TRUE(oracle.IsCorrect(i, j, u, *e + Eigen::Vector2d(1.5, 0), 2.0));
        EXPECT_FALSE(oracle.IsCorrect(i, j, u, *e + Eigen::Vector2d(1.5, 1.5), 2.0));
      }
    }
  }
  EXPECT_GT(visible, 100);
  EXPECT_GT(outside, 10);  // the pair's views only partly overlap
}

// Exact z-depth of the wall x = 1 seen from `world_from_cam` (inf where a ray misses it).
cv::Mat WallDepth(const geometry::Rigid3d& world_from_cam) {
  cv::Mat depth(kCamera.height_px, kCamera.width_px, CV_32FC1);
  for (int y = 0; y < depth.rows; ++y) {
    for (int x = 0; x < depth.cols; ++x) {
      const Eigen::Vector3d ray_in_world = world_from_cam.rotation * kCamera.RayDirection(Eigen::Vector2d(x, y));
      const double t = (1.0 - world_from_cam.translation.x()) / ray_in_world.x();
      depth.at<float>(y, x) = t > 0 ? static_cast<float>(t) : std::numeric_limits<float>::infinity();
    }
  }
  return depth;
}

TEST(CorrespondenceOracle, AnObliqueWallStaysVisibleWherePixelsStepByMoreThanTheTolerance) {
  // A wall seen almost edge-on: near the image centre one pixel spans metres of depth, far more
  // than 0.01 z + 0.01 m, so the nearest pixel's depth alone would call visible points occluded.
  const CorrespondenceOracle oracle(kCamera, {});
  const geometry::Rigid3d pose_j(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0.0, 0.1, 0.7));
  const OracleFrame i{WallDepth(geometry::Rigid3d()), geometry::Rigid3d()};
  const OracleFrame j{WallDepth(pose_j), pose_j};
  int tested = 0, steep = 0;
  for (int y = 4; y < 44; y += 2) {
    for (int x = 36; x < 60; ++x) {
      // At pixel centres of i (where corners are), so the source depth is exact; its sub-pixel
      // position lands in j between pixels.
      const Eigen::Vector2d u(x, y);
      const Transfer t = oracle.TransferPixel(i, j, u);
      ASSERT_TRUE(t.source_valid);
      const Eigen::Vector3d on_wall = kCamera.Backproject(u, 1.0 / kCamera.RayDirection(u).x());
      const std::optional<Eigen::Vector2d> e = kCamera.Project(pose_j.Inverse() * on_wall);
      if (!e || !kCamera.Contains(*e) || !t.in_image) continue;
      ++tested;
      const int ex = static_cast<int>(e->x()), ey = static_cast<int>(e->y());
      const double step_m = std::abs(j.depth_m.at<float>(ey, ex + 1) - j.depth_m.at<float>(ey, ex));
      steep += step_m > 0.01 * t.depth_in_j_m + 0.01;
      EXPECT_TRUE(t.visible) << x << "," << y;
    }
  }
  EXPECT_GT(tested, 100);
  EXPECT_GT(steep, 20);  // the case the neighbourhood test is for does occur
}

TEST(CorrespondenceOracle, DepthTestRejectsOccludedPixels) {
  const CorrespondenceOracle oracle(kCamera, {});
  const cv::Rect occluder(20, 10, 16, 16);
  const OracleFrame i{PlaneDepth(geometry::Rigid3d()), geometry::Rigid3d()};
  const OracleFrame j{PlaneDepth(kPoseJ, occluder), kPoseJ};
  int occluded = 0;
  for (int y = 0; y < 48; ++y) {
    for (int x = 0; x < 64; ++x) {
      const std::optional<Eigen::Vector2d> e = Expected(Eigen::Vector2d(x, y));
      if (!e || !kCamera.Contains(*e)) continue;
      // Fully inside the occluder (all 4 bilinear neighbours at 2 m) -> not visible.
      const cv::Rect inner(occluder.x, occluder.y, occluder.width - 1, occluder.height - 1);
      const bool hidden = inner.contains(cv::Point(static_cast<int>(e->x()), static_cast<int>(e->y()))) &&
                          e->x() < occluder.x + occluder.width - 1 && e->y() < occluder.y + occluder.height - 1;
      const Transfer t = oracle.TransferPixel(i, j, Eigen::Vector2d(x, y));
      if (hidden) {
        EXPECT_FALSE(t.visible) << x << "," << y;
        ++occluded;
      }
    }
  }
  EXPECT_GT(occluded, 50);
}

TEST(CorrespondenceOracle, LookupNeverBlendsAcrossAnEdge) {
  const CorrespondenceOracle oracle(kCamera, {});
  cv::Mat depth(4, 4, CV_32FC1, cv::Scalar(5.0f));
  depth.col(2).setTo(1.0f);
  depth.col(3).setTo(1.0f);
  EXPECT_DOUBLE_EQ(*oracle.LookupDepth(depth, {0.5, 1.0}), 5.0);  // smooth: bilinear
  EXPECT_DOUBLE_EQ(*oracle.LookupDepth(depth, {1.4, 1.0}), 5.0);  // edge: nearest, not 3.4
  EXPECT_DOUBLE_EQ(*oracle.LookupDepth(depth, {1.6, 1.0}), 1.0);
  depth.at<float>(0, 0) = std::numeric_limits<float>::infinity();
  EXPECT_FALSE(oracle.LookupDepth(depth, {0.2, 0.2}).has_value());
  EXPECT_FALSE(oracle.LookupDepth(depth, {-0.1, 1.0}).has_value());
  EXPECT_FALSE(oracle.LookupDepth(depth, {3.01, 1.0}).has_value());
}

TEST(Overlap, EqualsTheAnalyticFractionAndTheMatrixAgrees) {
  const CorrespondenceOracle oracle(kCamera, {});
  const OracleFrame i{PlaneDepth(geometry::Rigid3d()), geometry::Rigid3d()};
  const OracleFrame j{PlaneDepth(kPoseJ), kPoseJ};
  const OverlapOptions options;
  const std::vector<Eigen::Vector2d> grid = OverlapGrid(kCamera, options);
  ASSERT_EQ(grid.size(), 32u * 24u);
  int inside = 0;
  for (const Eigen::Vector2d& u : grid) inside += kCamera.Contains(*Expected(u));
  const double expected = inside / 768.0;
  EXPECT_DOUBLE_EQ(Overlap(oracle, i, j, options), expected);
  // A frame looking away sees none of it; the pruned matrix agrees with the pairwise value.
  const geometry::Rigid3d away(Eigen::Quaterniond(Eigen::AngleAxisd(3.0, Eigen::Vector3d::UnitY())), Eigen::Vector3d::Zero());
  const OracleFrame k{PlaneDepth(away), away};
  const cv::Mat m = OverlapMatrix(oracle, {i, j, k}, options);
  EXPECT_FLOAT_EQ(m.at<float>(0, 1), static_cast<float>(expected));
  EXPECT_FLOAT_EQ(m.at<float>(0, 0), 1.0f);
  EXPECT_FLOAT_EQ(m.at<float>(0, 2), 0.0f);
  EXPECT_FLOAT_EQ(m.at<float>(1, 0), static_cast<float>(Overlap(oracle, j, i, options)));
}

}  // namespace
}  // namespace loopbench::eval
