#include "slam/pipeline/loop_consistency.h"

#include <cmath>

namespace loopbench::pipeline {

LoopConsistency::LoopConsistency(double tolerance_m, double tolerance_deg, int window_frames)
    : tolerance_m_(tolerance_m), tolerance_deg_(tolerance_deg), window_frames_(window_frames) {}

std::vector<int> LoopConsistency::Agreeing(int frame_index, const geometry::Rigid3d& world_from_cam_odometry,
                                           const geometry::Rigid3d& world_from_cam_loop) {
  std::erase_if(recent_, [&](const RecentLoop& r) { return frame_index - r.frame_index > window_frames_; });
  std::vector<int> agreeing;
  for (const RecentLoop& recent : recent_) {
    const geometry::Rigid3d delta = (recent.correction * world_from_cam_odometry).Inverse() * world_from_cam_loop;
    if (delta.translation.norm() <= tolerance_m_ &&
        geometry::RotationAngleRad(delta.rotation) * 180 / M_PI <= tolerance_deg_) {
      agreeing.push_back(recent.frame_index);
    }
  }
  recent_.push_back({frame_index, world_from_cam_loop * world_from_cam_odometry.Inverse()});
  return agreeing;
}

void LoopConsistency::ResetAfterClosing(int frame_index) {
  recent_.assign(1, RecentLoop{frame_index, geometry::Rigid3d::Identity()});
}

}  // namespace loopbench::pipeline
