// Temporal consistency of voting loops (LoopOptions::require_consistent_pair): a verified loop is
// accepted only when a loop of one of the last few voting frames asks for the same correction.
// A look-alike place rarely verifies twice with the same wrong correction; a true revisit does.
#pragma once

#include <vector>

#include "slam/geometry/rigid3.h"

namespace loopbench::pipeline {

class LoopConsistency {
 public:
  // Two loops agree when the pose one predicts for the other's camera (its correction applied to
  // the other's odometry pose) is within tolerance_m and tolerance_deg of the other's loop pose;
  // a loop may agree with those of the last window_frames frames (frame index difference).
  LoopConsistency(double tolerance_m, double tolerance_deg, int window_frames);

  // A loop at frame_index, world_from_cam_loop against the odometry's world_from_cam_odometry,
  // that passed every other acceptance test: returns the frames of the remembered loops within
  // the window that agree with it (empty: it must wait for a later one), then remembers it.
  // The comparison is in the camera frame: a world-frame one would turn a small rotation about a
  // far origin into metres.
  std::vector<int> Agreeing(int frame_index, const geometry::Rigid3d& world_from_cam_odometry,
                            const geometry::Rigid3d& world_from_cam_loop);
  // A closing at frame_index moved the map onto its loop: the loops remembered asked for
  // corrections that are now applied, and a later loop agrees when it asks for (almost) none.
  void ResetAfterClosing(int frame_index);
  // The map moved by something else (a relocalization): nothing remembered holds.
  void Clear() { recent_.clear(); }

 private:
  struct RecentLoop {
    int frame_index = -1;
    geometry::Rigid3d correction;  // world_from_cam_loop * cam_from_world_odometry
  };
  double tolerance_m_;
  double tolerance_deg_;
  int window_frames_;
  std::vector<RecentLoop> recent_;
};

}  // namespace loopbench::pipeline
