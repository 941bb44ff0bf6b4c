// LargestOverlapKeyframes on a fronto-parallel plane 3 m ahead of the current camera: keyframes
// shifted sideways by known fractions of the view overlap it by known amounts, so the ranking,
// the bounds and the suppression of near-simultaneous keyframes can each be checked.
#include "slam/loop/overlap_views.h"

#include <gtest/gtest.h>

namespace loopbench::loop {
namespace {

constexpr double kDepthM = 3.0;

geometry::PinholeCamera Camera() { return geometry::PinholeCamera::FromHorizontalFov(320, 240, 66); }

// Every grid point of the current view on the plane.
GridDepth PlaneGridDepth(const geometry::PinholeCamera& camera) {
  GridDepth grid;
  for (const cv::Point2f& p : OverlapGridPixels(camera, ViewOverlapOptions{})) {
    grid.points_in_cam.push_back(camera.Backproject(Eigen::Vector2d(p.x, p.y), kDepthM));
  }
  grid.with_depth = static_cast<int>(grid.points_in_cam.size());
  return grid;
}

// A keyframe at time `t_s` whose camera sits `fraction` of the view's width (at the plane) to the
// right of the current camera (the current one is at the world origin): overlap 1 - fraction.
odometry::Keyframe Keyframe(int index, double t_s, double fraction, int landmarks = 50) {
  const geometry::PinholeCamera camera = Camera();
  odometry::Keyframe keyframe;
  keyframe.keyframe_index = index;
  keyframe.frame_index = index;
  keyframe.timestamp_ns = static_cast<std::int64_t>(t_s * 1e9);
  const double side_m = fraction * camera.width_px * kDepthM / camera.fx_px;
  keyframe.world_from_cam = geometry::Rigid3d(Eigen::Quaterniond::Identity(), Eigen::Vector3d(side_m, 0, 0));
  keyframe.landmark_ids.resize(static_cast<size_t>(landmarks));
  keyframe.corners_px.resize(static_cast<size_t>(landmarks));
  return keyframe;
}

std::vector<int> Rank(const std::vector<odometry::Keyframe>& keyframes, int newest_candidate,
                      const OverlapViewsOptions& options) {
  const geometry::PinholeCamera camera = Camera();
  return LargestOverlapKeyframes(keyframes, newest_candidate, PlaneGridDepth(camera), camera, geometry::Rigid3d(),
                                 options);
}

TEST(OverlapViews, LargestOverlapFirstAndBelowTheBoundLeftOut) {
  // Overlaps 0.5, 0.9, 0.2, 0.7, at times far apart.
  const std::vector<odometry::Keyframe> keyframes = {Keyframe(0, 0, 0.5), Keyframe(1, 10, 0.1), Keyframe(2, 20, 0.8),
                                                     Keyframe(3, 30, 0.3)};
  OverlapViewsOptions options;
  options.min_overlap = 0.32;
  EXPECT_EQ(Rank(keyframes, 3, options), (std::vector<int>{1, 3, 0}));
  options.count = 2;
  EXPECT_EQ(Rank(keyframes, 3, options), (std::vector<int>{1, 3}));
  options.min_overlap = 0;
  options.count = 8;
  EXPECT_EQ(Rank(keyframes, 3, options), (std::vector<int>{1, 3, 0, 2}));
}

TEST(OverlapViews, OnlyCandidatesWithEnoughLandmarks) {
  const std::vector<odometry::Keyframe> keyframes = {Keyframe(0, 0, 0.5), Keyframe(1, 10, 0.1, /*landmarks=*/5),
                                                     Keyframe(2, 20, 0.0)};
  OverlapViewsOptions options;
  options.min_landmarks = 20;
  // Keyframe 1 has too few landmarks; keyframe 2 (overlap 1.0) is newer than the newest candidate.
  EXPECT_EQ(Rank(keyframes, 1, options), (std::vector<int>{0}));
  EXPECT_EQ(Rank(keyframes, 2, options), (std::vector<int>{2, 0}));
}

TEST(OverlapViews, NeighboursInTimeOfAChosenViewAreSkipped) {
  // Keyframes 0-2 a tenth of a second apart (one pass), keyframe 3 from a later pass.
  const std::vector<odometry::Keyframe> keyframes = {Keyframe(0, 0.0, 0.10), Keyframe(1, 0.1, 0.05),
                                                     Keyframe(2, 0.2, 0.15), Keyframe(3, 30.0, 0.40)};
  OverlapViewsOptions options;
  options.min_separation_ns = 500'000'000;
  EXPECT_EQ(Rank(keyframes, 3, options), (std::vector<int>{1, 3}));
  options.min_separation_ns = 0;
  EXPECT_EQ(Rank(keyframes, 3, options), (std::vector<int>{1, 0, 2, 3}));
}

TEST(OverlapViews, EqualOverlapsGoToTheOlderKeyframe) {
  const std::vector<odometry::Keyframe> keyframes = {Keyframe(0, 0, 0.25), Keyframe(1, 10, 0.25)};
  EXPECT_EQ(Rank(keyframes, 1, OverlapViewsOptions{}), (std::vector<int>{0, 1}));
}

}  // namespace
}  // namespace loopbench::loop
