#include "slam/loop/overlap_views.h"

#include <algorithm>
#include <cstdlib>
#include <utility>

namespace loopbench::loop {

std::vector<int> LargestOverlapKeyframes(const std::vector<odometry::Keyframe>& keyframes, int newest_candidate,
                                         const GridDepth& grid_depth, const geometry::PinholeCamera& camera,
                                         const geometry::Rigid3d& world_from_cam, const OverlapViewsOptions& options,
                                         const std::vector<GridDepth>* keyframe_grid_depths,
                                         const ViewOverlapOptions& overlap_options) {
  std::vector<std::pair<double, int>> ranked;  // (-overlap, keyframe): sorting puts ties to the older one
  for (int k = 0; k <= newest_candidate && k < static_cast<int>(keyframes.size()); ++k) {
    const odometry::Keyframe& keyframe = keyframes[static_cast<size_t>(k)];
    if (static_cast<int>(keyframe.landmark_ids.size()) < options.min_landmarks) continue;
    const geometry::Rigid3d keyframe_from_current = keyframe.world_from_cam.Inverse() * world_from_cam;
    const GridDepth* keyframe_grid_depth =
        keyframe_grid_depths != nullptr && static_cast<size_t>(k) < keyframe_grid_depths->size()
            ? &(*keyframe_grid_depths)[static_cast<size_t>(k)]
            : nullptr;
    const double overlap =
        OverlapFromGridDepth(grid_depth, camera, keyframe_from_current, overlap_options, keyframe_grid_depth).overlap;
    if (overlap > 0 && overlap >= options.min_overlap) ranked.emplace_back(-overlap, k);
  }
  std::sort(ranked.begin(), ranked.end());
  std::vector<int> chosen;
  for (const auto& [negative_overlap, k] : ranked) {
    if (static_cast<int>(chosen.size()) >= options.count) break;
    const std::int64_t t = keyframes[static_cast<size_t>(k)].timestamp_ns;
    const bool near_chosen = std::any_of(chosen.begin(), chosen.end(), [&](int c) {
      return std::llabs(keyframes[static_cast<size_t>(c)].timestamp_ns - t) < options.min_separation_ns;
    });
    if (!near_chosen) chosen.push_back(k);
  }
  return chosen;
}

}  // namespace loopbench::loop
