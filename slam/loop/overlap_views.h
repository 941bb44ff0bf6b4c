// The keyframes whose views overlap the current one most, by the overlap eval uses for its
// ground-truth loops (slam/loop/view_overlap.h) predicted from the current pose estimate: the
// fallback candidates of loop verification when the voted keyframe fails (pipeline
// LoopOptions::overlap_views).
#pragma once

#include <cstdint>
#include <vector>

#include "slam/geometry/pinhole_camera.h"
#include "slam/geometry/rigid3.h"
#include "slam/loop/view_overlap.h"
#include "slam/odometry/map.h"

namespace loopbench::loop {

struct OverlapViewsOptions {
  int count = 8;                   // at most this many keyframes
  double min_overlap = 0.32;       // predicted overlap a keyframe needs (0 = any above 0)
  int min_landmarks = 20;          // landmarks a keyframe must have observed (verification needs as many inliers)
  // A keyframe less than this far in time from one already chosen is skipped (ns; 0 = none):
  // neighbours in time see nearly the same view and fail for the same reason.
  std::int64_t min_separation_ns = 500'000'000;
};

// Keyframes [0, newest_candidate] of `keyframes` ranked by predicted Overlap(current, keyframe)
// (the current frame's `grid_depth` moved by keyframe_from_world * world_from_cam), largest
// first, ties to the older keyframe; each chosen keyframe suppresses those within
// min_separation_ns of it. With `keyframe_grid_depths` (parallel to `keyframes`), the overlap
// has the occlusion test of OverlapFromGridDepth, with `overlap_options`' tolerances.
std::vector<int> LargestOverlapKeyframes(const std::vector<odometry::Keyframe>& keyframes, int newest_candidate,
                                         const GridDepth& grid_depth, const geometry::PinholeCamera& camera,
                                         const geometry::Rigid3d& world_from_cam, const OverlapViewsOptions& options,
                                         const std::vector<GridDepth>* keyframe_grid_depths = nullptr,
                                         const ViewOverlapOptions& overlap_options = ViewOverlapOptions{});

}  // namespace loopbench::loop
