// Closing one accepted loop in the global map: the ring runs from the revisited keyframe through
// every later keyframe to the current frame; its poses are corrected by the configured method
// (cycle distribution or pose graph), the keyframes get their new poses and every landmark is
// re-anchored to its keyframe (seed 000 §IV: "we finally reconstruct the global map").
#pragma once

#include <string>
#include <vector>

#include "slam/closing/closing_options.h"
#include "slam/geometry/rigid3.h"
#include "slam/odometry/map.h"

namespace loopbench::closing {

struct ClosingResult {
  bool success = false;
  std::string message;
  std::string method;
  // Keyframe indices of the ring (revisited first); the current frame is the ring's last node.
  std::vector<int> ring_keyframes;
  std::vector<geometry::Rigid3d> world_from_keyframe_before;  // parallel to ring_keyframes
  std::vector<geometry::Rigid3d> world_from_keyframe_after;
  geometry::Rigid3d world_from_current;  // the current frame after closing
  double rotation_error_deg = 0;         // loop error before closing: angle of R_b R_f^-1 ...
  double translation_error_m = 0;        // ... and |t_b - t_f|
  double initial_cost = 0;               // pose graph only
  double final_cost = 0;
  int landmarks_moved = 0;
};

// `revisited_keyframe`: the keyframe the loop was verified against; `world_from_current_vo`:
// (R_f, t_f); `world_from_current_loop`: (R_b, t_b) from LoopVerifier. `current_is_last_keyframe`:
// the current frame is the map's newest keyframe (the ring then ends at that keyframe, which
// moves to (R_b, t_b)), else the current frame is one more node after it. On success the map's
// ring keyframes and their landmarks are moved in place; on failure the map is untouched.
ClosingResult CloseLoop(odometry::GlobalMap* map, int revisited_keyframe, const geometry::Rigid3d& world_from_current_vo,
                        const geometry::Rigid3d& world_from_current_loop, const ClosingOptions& options,
                        bool current_is_last_keyframe = false);

// Moves the ring's keyframes of `map` to world_from_keyframe_after and re-anchors the map's
// landmarks with them (CorrectLandmarks); returns how many landmarks moved.
int ApplyClosing(const ClosingResult& closing, odometry::GlobalMap* map);

// Re-anchors landmarks whose keyframe is in the ring: the point keeps its coordinates in its
// keyframe's camera frame. Use it on the local map's landmarks too. Returns how many moved.
int CorrectLandmarks(const ClosingResult& closing, std::vector<odometry::Landmark>* landmarks);

// MoveLandmark lives with the landmark (slam/odometry/map.h); closing is its main user.
using odometry::MoveLandmark;

// Relocalization after a tracking loss: the keyframes from `first_keyframe` on (the lost segment,
// estimated in a frame of its own) and their landmarks are moved by `world_from_segment`, and so
// are `local_landmarks` whose keyframe is in the segment. Returns how many landmarks moved.
int MoveSegment(odometry::GlobalMap* map, int first_keyframe, const geometry::Rigid3d& world_from_segment,
                std::vector<odometry::Landmark>* local_landmarks);

}  // namespace loopbench::closing
