// EstimateViewOverlap on a fronto-parallel textured plane whose stereo pair is an exact shift:
// the true overlap follows from the plane's depth, and a bare half of the image shows whether
// grid points without stereo depth are accounted for.
#include "slam/loop/view_overlap.h"

#include <gtest/gtest.h>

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

TEST(ViewOverlap, RejectsAnEmptyGrid) {
  ViewOverlapOptions options;
  options.grid_cols = 0;
  EXPECT_THROW(options.Check(), InputError);
}

}  // namespace
}  // namespace loopbench::loop
