#include "eval/loops/loop_pose_error.h"

#include <cmath>
#include <numbers>

#include "slam/io/error.h"

namespace loopbench::eval {

geometry::Rigid3d GroundTruthMatchFromQuery(const io::StampedTrajectory& groundtruth, int query_frame, int match_frame) {
  LB_CHECK(query_frame >= 0 && match_frame >= 0 && static_cast<std::size_t>(query_frame) < groundtruth.size() &&
               static_cast<std::size_t>(match_frame) < groundtruth.size(),
           "a ground-truth pose for both frames of a loop candidate");
  const geometry::Rigid3d& world_from_query = groundtruth[static_cast<std::size_t>(query_frame)].world_from_cam;
  const geometry::Rigid3d& world_from_match = groundtruth[static_cast<std::size_t>(match_frame)].world_from_cam;
  return world_from_match.Inverse() * world_from_query;
}

LoopPoseError ComputeLoopPoseError(const geometry::Rigid3d& match_from_query_gt,
                                   const geometry::Rigid3d& match_from_query_estimate) {
  const geometry::Rigid3d error = match_from_query_gt.Inverse() * match_from_query_estimate;
  return {error.translation.norm(), geometry::RotationAngleRad(error.rotation) * 180.0 / std::numbers::pi};
}

}  // namespace loopbench::eval
