// The error of a loop candidate's relative pose (loops.json "match_from_query") against the
// ground truth: whether closing the loop on it would pull the query camera to where it was.
#pragma once

#include "slam/geometry/rigid3.h"
#include "slam/io/trajectory_io.h"

namespace loopbench::eval {

// inverse(world_from_cam[match]) * world_from_cam[query], from the dataset's ground truth (one
// world_from_left_cam per frame); both frames must be in `groundtruth`.
geometry::Rigid3d GroundTruthMatchFromQuery(const io::StampedTrajectory& groundtruth, int query_frame, int match_frame);

// E = inverse(match_from_query_gt) * match_from_query_estimate, as evo's RPE E = Q_rel^-1 P_rel.
struct LoopPoseError {
  double translation_m = 0;  // |t(E)| = distance between the estimated and the true query camera centre
  double rotation_deg = 0;   // rotation angle of E
};
LoopPoseError ComputeLoopPoseError(const geometry::Rigid3d& match_from_query_gt,
                                   const geometry::Rigid3d& match_from_query_estimate);

}  // namespace loopbench::eval
