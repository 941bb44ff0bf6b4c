#include "slam/pipeline/keyframe_neighbourhood.h"

#include <algorithm>
#include <unordered_set>

#include "slam/loop/loop_verifier.h"

namespace loopbench::pipeline {

odometry::Keyframe WithNeighbourLandmarks(const odometry::GlobalMap& map, int keyframe_index,
                                          const geometry::PinholeCamera& camera, const NeighbourhoodOptions& options) {
  const auto& keyframes = map.keyframes();
  odometry::Keyframe result = keyframes[static_cast<size_t>(keyframe_index)];
  if (options.neighbours <= 0) return result;
  std::unordered_set<std::int64_t> present(result.landmark_ids.begin(), result.landmark_ids.end());
  const geometry::Rigid3d cam_from_world = result.world_from_cam.Inverse();
  const int newest = options.newest_keyframe < 0 ? static_cast<int>(keyframes.size()) - 1
                                                 : std::min(options.newest_keyframe, static_cast<int>(keyframes.size()) - 1);
  const double u_max = camera.width_px - 1 - options.border_px, v_max = camera.height_px - 1 - options.border_px;
  for (int step = 1; step <= options.neighbours; ++step) {
    for (int neighbour : {keyframe_index - step, keyframe_index + step}) {
      if (neighbour < 0 || neighbour > newest) continue;
      for (std::int64_t id : keyframes[static_cast<size_t>(neighbour)].landmark_ids) {
        if (present.count(id)) continue;
        const odometry::Landmark* landmark = loop::FindLandmark(map, id);
        if (landmark == nullptr) continue;
        const Eigen::Vector3d point_in_cam = cam_from_world * landmark->point_in_world;
        if (!(point_in_cam.z() >= options.min_depth_m)) continue;
        const std::optional<Eigen::Vector2d> pixel_px = camera.Project(point_in_cam);
        if (!pixel_px || !(pixel_px->x() >= options.border_px && pixel_px->x() <= u_max &&
                           pixel_px->y() >= options.border_px && pixel_px->y() <= v_max)) {
          continue;
        }
        present.insert(id);
        result.landmark_ids.push_back(id);
        result.corners_px.emplace_back(static_cast<float>(pixel_px->x()), static_cast<float>(pixel_px->y()));
      }
    }
  }
  return result;
}

}  // namespace loopbench::pipeline
