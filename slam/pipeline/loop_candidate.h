// One candidate loop as run writes it to loops.json and loop_candidates.json.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "slam/geometry/rigid3.h"

namespace loopbench::pipeline {

// One entry of loops.json (eval/README.md): a candidate loop: one the voting scored at
// a frame (detector "vote"), or a pair of keyframes of an appearance sequence ("sequence").
struct LoopCandidate {
  int query_frame = 0;
  int match_frame = 0;     // the candidate keyframe's frame
  int match_keyframe = 0;
  std::string detector = "vote";
  // The PR curve's order: vote = verification inliers (0 when it failed before RANSAC);
  // sequence = 1 - the sequence's p-value.
  double score = 0;
  int votes = 0;
  bool verified = false;   // passed the verification's thresholds
  bool accepted = false;   // verified and consistent: used for closing
  int inliers = 0;
  std::string message;     // why it was rejected
  int correspondences = 0; // 2-D/3-D pairs the verification had
  double rms_px = 0;
  double position_jump_m = 0;    // |t_b - t_f|: how far the loop moves the current camera
  double rotation_jump_deg = 0;  // angle of R_f^-1 R_b
  // Overlap(query, keyframe) estimated from the query's stereo and the loop pose (LoopOptions::
  // min_view_overlap); -1 when not estimated (verification failed, or the test is off).
  double view_overlap = -1;
  // Which stage of the verifier gave the loop pose: "matcher", "guided_klt" or "guided_ncc"
  // (empty when no stage reached a pose).
  std::string verified_by;
  geometry::Rigid3d world_from_cam_loop;  // (R_b, t_b), valid when RANSAC found consensus
  // The query camera in the matched keyframe's camera by the loop's own geometry, for eval to
  // score (loops.json's match_from_query): set when the candidate verified.
  std::optional<geometry::Rigid3d> match_from_query;
};

// The reason given to a verified voting loop that no earlier loop agrees with (yet).
inline constexpr const char* kWaitingMessage = "verified, waiting for a consistent loop at the next voting frames";

// A later voting loop agreed with the one at `query_frame`: if that one (the last voting
// candidate of that frame) is verified and still waiting, it is accepted, and its message cleared.
// Returns whether it was. Other detectors' candidates and loops rejected for another reason
// (e.g. the drift bound) stay as they are.
bool ConfirmWaitingLoop(int query_frame, std::vector<LoopCandidate>* candidates);

}  // namespace loopbench::pipeline
