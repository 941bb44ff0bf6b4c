// EstimateViewOverlap on a fronto-parallel textured plane whose stereo pair is an exact shift:
// the true overlap follows from the plane's depth, and a bare half of the image shows whether
// grid points without stereo depth are accounted for.
#include "slam/loop/view_overlap.h"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>

#include "slam/io/error.h"
#include "synthetic_images.h"

namespace loopbench::loop {
namespace {

constexpr double kDepthM = 3.0;
constexpr int kDisparityPx = 12;  // integer, so the right image is an exact shift of the left

geometry::StereoRig PlaneRig() {
  geometry::StereoRig rig;
  rig.camera = geometry::PinholeCamera::FromHorizontalFov(320, 240, 66);
  rig.baseline_m = kDisparityPx * kDepthM / rig.camera.fx_px;  // disparity fx B / Z = kDisparityPx
  return rig;
}

// Left image of the plane (bare, i.e. one grey level, left of `bare_until_x_px`) and its right
// image: a point at x on the left appears at x - kDisparityPx on the right.
std::pair<cv::Mat, cv::Mat> PlanePair(int bare_until_x_px) {
  cv::Mat left = testing::TexturedImage(320, 240, 11);
  if (bare_until_x_px > 0) left(cv::Rect(0, 0, bare_until_x_px, left.rows)).setTo(128);
  cv::Mat right;
  const cv::Matx23d shift(1, 0, -kDisparityPx, 0, 1, 0);
  cv::warpAffine(left, right, shift, left.size(), cv::INTER_NEAREST, cv::BORDER_REPLICATE);
  return {left, right};
}

// The overlap with exact depth: grid points of the current view that land in the other view.
double TrueOverlap(const geometry::StereoRig& rig, const geometry::Rigid3d& other_from_current) {
  int in_view = 0;
  const std::vector<cv::Point2f> grid = OverlapGridPixels(rig.camera, ViewOverlapOptions{});
  for (const cv::Point2f& p : grid) {
    const auto pixel = rig.camera.Project(other_from_current * rig.camera.Backproject(Eigen::Vector2d(p.x, p.y), kDepthM));
    if (pixel && pixel->x() >= -0.5 && pixel->y() >= -0.5 && pixel->x() <= rig.camera.width_px - 0.5 &&
        pixel->y() <= rig.camera.height_px - 0.5) {
      ++in_view;
    }
  }
  return static_cast<double>(in_view) / static_cast<double>(grid.size());
}

// The other camera 40 % of the image width to the right of the current one (at the plane's depth):
// the current view's right 60 % is in it.
geometry::Rigid3d OtherFromCurrentSideways(const geometry::StereoRig& rig) {
  const double side_m = 0.4 * rig.camera.width_px * kDepthM / rig.camera.fx_px;
  return geometry::Rigid3d(Eigen::Quaterniond::Identity(), Eigen::Vector3d(-side_m, 0, 0));
}

TEST(ViewOverlap, GridIsEvalsGrid) {
  const std::vector<cv::Point2f> grid = OverlapGridPixels(PlaneRig().camera, ViewOverlapOptions{});
  ASSERT_EQ(grid.size(), 32u * 24u);
  // eval/oracle/overlap.cc: std::round((k + 0.5) * width / cols - 0.5), halves away from zero.
  EXPECT_FLOAT_EQ(grid.front().x, 5.0f);  // round(0.5 * 10 - 0.5) = round(4.5)
  EXPECT_FLOAT_EQ(grid.front().y, 5.0f);
  EXPECT_FLOAT_EQ(grid.back().x, 315.0f);  // round(31.5 * 10 - 0.5) = round(314.5)
  EXPECT_FLOAT_EQ(grid.back().y, 235.0f);
}

TEST(ViewOverlap, SameViewOverlapsFullyAndSidewaysViewByItsSharedPart) {
  const geometry::StereoRig rig = PlaneRig();
  const auto [left, right] = PlanePair(0);
  const features::StereoMatchOptions stereo;
  const ViewOverlapEstimate same =
      EstimateViewOverlap(left, right, rig, geometry::Rigid3d::Identity(), stereo, ViewOverlapOptions{});
  EXPECT_GT(same.with_depth, same.grid_points / 2);
  EXPECT_DOUBLE_EQ(same.overlap, 1.0);

  const geometry::Rigid3d other_from_current = OtherFromCurrentSideways(rig);
  const double truth = TrueOverlap(rig, other_from_current);
  ASSERT_NEAR(truth, 0.6, 0.03);
  const ViewOverlapEstimate sideways = EstimateViewOverlap(left, right, rig, other_from_current, stereo, ViewOverlapOptions{});
  EXPECT_NEAR(sideways.overlap, truth, 0.03);
}

TEST(ViewOverlap, BareRegionsCountWithTheirNeighboursDepth) {
  // The current view's left half is bare paint: stereo finds no depth there, and that half is
  // exactly the part the other camera does not see. Counting matched points alone would call the
  // overlap 1; the grid points of the bare half take their textured neighbours' depth instead.
  const geometry::StereoRig rig = PlaneRig();
  const auto [left, right] = PlanePair(rig.camera.width_px / 2);
  const geometry::Rigid3d other_from_current = OtherFromCurrentSideways(rig);
  const ViewOverlapEstimate estimate =
      EstimateViewOverlap(left, right, rig, other_from_current, features::StereoMatchOptions{}, ViewOverlapOptions{});
  EXPECT_LT(estimate.with_depth, estimate.grid_points / 2 + 16);
  EXPECT_GT(estimate.with_depth, 0);
  EXPECT_NEAR(estimate.overlap, TrueOverlap(rig, other_from_current), 0.03);
}

TEST(ViewOverlap, NoDepthAnywhereIsNoOverlap) {
  const geometry::StereoRig rig = PlaneRig();
  const cv::Mat bare(240, 320, CV_8UC1, cv::Scalar(128));
  const ViewOverlapEstimate estimate = EstimateViewOverlap(bare, bare, rig, geometry::Rigid3d::Identity(),
                                                           features::StereoMatchOptions{}, ViewOverlapOptions{});
  EXPECT_EQ(estimate.with_depth, 0);
  EXPECT_EQ(estimate.in_view, 0);
  EXPECT_DOUBLE_EQ(estimate.overlap, 0.0);
}

// A view's grid depth with depth_m(column, row) at each grid point, as EstimateGridDepth returns it.
template <typename DepthOfCell>
GridDepth SyntheticGridDepth(const geometry::PinholeCamera& camera, DepthOfCell depth_m) {
  const ViewOverlapOptions options;
  const std::vector<cv::Point2f> grid = OverlapGridPixels(camera, options);
  GridDepth out;
  for (size_t k = 0; k < grid.size(); ++k) {
    const int c = static_cast<int>(k) % options.grid_cols, r = static_cast<int>(k) / options.grid_cols;
    out.points_in_cam.push_back(camera.Backproject(Eigen::Vector2d(grid[k].x, grid[k].y), depth_m(c, r)));
  }
  out.with_depth = static_cast<int>(grid.size());
  return out;
}

TEST(ViewOverlap, OcclusionTestHidesWhatLiesBehindTheOtherViewsSurface) {
  const geometry::PinholeCamera camera = PlaneRig().camera;
  const GridDepth current = SyntheticGridDepth(camera, [](int, int) { return kDepthM; });
  const geometry::Rigid3d same = geometry::Rigid3d::Identity();
  // Without the other view's depth every point is in view; a wall nearer than the plane by more
  // than the tolerance (10 % + 5 cm) hides all of it, a surface within the tolerance hides none.
  EXPECT_DOUBLE_EQ(OverlapFromGridDepth(current, camera, same, ViewOverlapOptions{}).overlap, 1.0);
  const GridDepth wall = SyntheticGridDepth(camera, [](int, int) { return 2.0; });
  const ViewOverlapEstimate hidden = OverlapFromGridDepth(current, camera, same, ViewOverlapOptions{}, &wall);
  EXPECT_EQ(hidden.in_view, hidden.grid_points);
  EXPECT_EQ(hidden.occluded, hidden.grid_points);
  EXPECT_DOUBLE_EQ(hidden.overlap, 0.0);
  const GridDepth near_plane = SyntheticGridDepth(camera, [](int, int) { return kDepthM - 0.25; });
  EXPECT_DOUBLE_EQ(OverlapFromGridDepth(current, camera, same, ViewOverlapOptions{}, &near_plane).overlap, 1.0);
  // A point in front of the other view's surface is never hidden.
  const GridDepth far_wall = SyntheticGridDepth(camera, [](int, int) { return 10.0; });
  EXPECT_DOUBLE_EQ(OverlapFromGridDepth(current, camera, same, ViewOverlapOptions{}, &far_wall).overlap, 1.0);
  // An empty grid depth (a keyframe without one) means no occlusion test.
  const GridDepth none;
  EXPECT_DOUBLE_EQ(OverlapFromGridDepth(current, camera, same, ViewOverlapOptions{}, &none).overlap, 1.0);
}

TEST(ViewOverlap, PillarHidesItsHalfAndItsEdgeGoesToTheFartherSurface) {
  // The other view sees a pillar at 1.5 m over its left 16 grid columns and the plane beyond it:
  // the current view's left half is hidden, except the column just left of the edge, whose
  // pixels lie between a pillar and a plane grid point and take the farther.
  const geometry::PinholeCamera camera = PlaneRig().camera;
  const GridDepth current = SyntheticGridDepth(camera, [](int, int) { return kDepthM; });
  const GridDepth pillar = SyntheticGridDepth(camera, [](int c, int) { return c < 16 ? 1.5 : kDepthM; });
  const ViewOverlapEstimate estimate =
      OverlapFromGridDepth(current, camera, geometry::Rigid3d::Identity(), ViewOverlapOptions{}, &pillar);
  EXPECT_EQ(estimate.occluded, 15 * 24);
  EXPECT_NEAR(estimate.overlap, 17.0 / 32.0, 1e-12);
}

TEST(ViewOverlap, SurfaceDepthIsTheFarthestOfTheFourGridPointsAround) {
  const geometry::PinholeCamera camera = PlaneRig().camera;
  const GridDepth steps = SyntheticGridDepth(camera, [](int c, int r) { return 1.0 + c + 100.0 * r; });
  const ViewOverlapOptions options;
  // Grid points sit at x = 5, 15, ... and y = 5, 15, ...: (10, 10) lies between columns 0-1 and
  // rows 0-1, whose farthest is column 1, row 1; the image corner (0, 0), before the first grid
  // point, takes columns and rows 0-1 too (the bracket is clamped to the grid).
  EXPECT_NEAR(*SurfaceDepthNearM(steps, camera, Eigen::Vector2d(10, 10), options), 102.0, 1e-9);
  EXPECT_NEAR(*SurfaceDepthNearM(steps, camera, Eigen::Vector2d(315, 235), options), 1.0 + 31 + 2300, 1e-9);
  EXPECT_NEAR(*SurfaceDepthNearM(steps, camera, Eigen::Vector2d(0, 0), options), 102.0, 1e-9);
  EXPECT_FALSE(SurfaceDepthNearM(steps, camera, Eigen::Vector2d(-1, 10), options));
  EXPECT_FALSE(SurfaceDepthNearM(steps, camera, Eigen::Vector2d(10, 240), options));
  EXPECT_FALSE(SurfaceDepthNearM(GridDepth{}, camera, Eigen::Vector2d(10, 10), options));
}

TEST(ViewOverlap, RejectsNegativeOcclusionTolerances) {
  ViewOverlapOptions options;
  options.occlusion_tolerance_rel = -0.1;
  EXPECT_THROW(options.Check(), InputError);
  options = ViewOverlapOptions{};
  options.occlusion_tolerance_abs_m = std::nan("");
  EXPECT_THROW(options.Check(), InputError);
}

TEST(ViewOverlap, RejectsAnEmptyGrid) {
  ViewOverlapOptions options;
  options.grid_cols = 0;
  EXPECT_THROW(options.Check(), InputError);
}

}  // namespace
}  // namespace loopbench::loop
