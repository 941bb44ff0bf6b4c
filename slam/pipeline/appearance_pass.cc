#include "slam/pipeline/appearance_pass.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstdio>
#include <map>

#include "slam/closing/loop_closer.h"
#include "slam/io/error.h"

namespace loopbench::pipeline {
namespace {

constexpr double kDegToRad = M_PI / 180.0;

std::string RejectionMessage(const loop::AppearanceCandidate& candidate) {
  if (!candidate.significant) {
    char text[96];
    std::snprintf(text, sizeof(text), "sequence not significant (p = %.3g)", candidate.p_value);
    return text;
  }
  if (!candidate.verified) return "loop geometry failed (5-point + stereo alignment)";
  if (candidate.look_alike) return "look-alike of a stronger verified sequence with the same query frames";
  if (!candidate.accepted) return "too few pairs of its sequence verified (min_verified_pairs, min_verified_fraction)";
  return "";
}

// The middle value (the mean of the two middle ones for an even count); 0 for none.
double Median(std::vector<double> values) {
  if (values.empty()) return 0;
  std::sort(values.begin(), values.end());
  const size_t half = values.size() / 2;
  return values.size() % 2 == 1 ? values[half] : 0.5 * (values[half - 1] + values[half]);
}

}  // namespace

AppearancePassResult RunAppearancePass(const io::Dataset& dataset, const loop::Vocabulary& vocabulary,
                                       const LoopOptions& loop_options, const closing::ClosingOptions& closing_options,
                                       odometry::GlobalMap* map) {
  LB_CHECK(map != nullptr, "no map");
  AppearancePassResult result;
  const auto& keyframes = map->keyframes();
  if (keyframes.size() < 2) return result;
  std::vector<int> frames;
  std::map<int, int> keyframe_of_frame;
  // Rows about frame_step frames apart, as for the detector on a dataset (its sequence and
  // significance settings are tuned to that spacing): the keyframe nearest each frame_step-th
  // frame. Over all keyframes, which come every frame or two on texture-poor stretches,
  // twin_corridors gave 32 false loops of 326; with keyframes at least frame_step apart the
  // office run's rows were too sparse (171) for any sequence to be significant.
  const int step = loop_options.appearance.frame_step;
  size_t next = 0;
  for (int target = keyframes.front().frame_index; target <= keyframes.back().frame_index; target += step) {
    while (next + 1 < keyframes.size() &&
           std::abs(keyframes[next + 1].frame_index - target) <= std::abs(keyframes[next].frame_index - target)) {
      ++next;
    }
    const auto& keyframe = keyframes[next];
    if (!frames.empty() && frames.back() == keyframe.frame_index) continue;
    frames.push_back(keyframe.frame_index);
    keyframe_of_frame[keyframe.frame_index] = keyframe.keyframe_index;
  }
  if (frames.size() < 2) return result;
  result.detection = loop::DetectAppearanceLoops(dataset, vocabulary, loop_options.appearance, frames);

  std::vector<geometry::Rigid3d> before;
  for (const auto& keyframe : keyframes) before.push_back(keyframe.world_from_cam);
  std::vector<closing::PoseGraphEdge> edges = closing::ChainEdges(
      before, closing::DiagonalInformation(closing_options.odometry_sigma_m, closing_options.odometry_sigma_deg * kDegToRad));
  const auto loop_information = closing::DiagonalInformation(loop_options.appearance_loop_sigma_m,
                                                             loop_options.appearance_loop_sigma_deg * kDegToRad);
  std::vector<double> corrections_m, corrections_deg;  // of the accepted loops
  for (const loop::AppearanceCandidate& c : result.detection.candidates) {
    const int query_keyframe = keyframe_of_frame.at(c.query_frame);
    const int match_keyframe = keyframe_of_frame.at(c.match_frame);
    LoopCandidate candidate;
    candidate.query_frame = c.query_frame;
    candidate.match_frame = c.match_frame;
    candidate.match_keyframe = match_keyframe;
    candidate.detector = loop_options.appearance.detector_name;
    candidate.score = c.score;
    candidate.verified = c.verified;
    candidate.accepted = c.accepted;
    candidate.inliers = c.inliers;
    candidate.message = RejectionMessage(c);
    if (c.verified) {
      // The query keyframe's pose the loop asks for: the match keyframe's, then match_from_query.
      const geometry::Rigid3d match_from_query = c.query_from_match.Inverse();
      candidate.match_from_query = match_from_query;
      candidate.world_from_cam_loop = before[static_cast<size_t>(match_keyframe)] * match_from_query;
      const geometry::Rigid3d& query_now = before[static_cast<size_t>(query_keyframe)];
      candidate.position_jump_m = (candidate.world_from_cam_loop.translation - query_now.translation).norm();
      candidate.rotation_jump_deg =
          geometry::RotationAngleRad(query_now.rotation.inverse() * candidate.world_from_cam_loop.rotation) / kDegToRad;
      // Only pairs with the geometry's own counts become edges: the pairs a confirmed sequence
      // accepts from lower counts are right loops with looser poses, which pulled the closed
      // map of the office with 1 deg/m drift from 0.068 to 0.085 m ATE (as voting accepts weak
      // loops without closing on them, loop.min_closing_inliers).
      if (c.accepted && c.confirms) {
        edges.push_back({match_keyframe, query_keyframe, match_from_query, loop_information});
        ++result.loop_edges;
        corrections_m.push_back(candidate.position_jump_m);
        corrections_deg.push_back(candidate.rotation_jump_deg);
      }
    }
    result.candidates.push_back(candidate);
  }
  if (result.loop_edges == 0 || !closing_options.enabled) return result;
  result.median_correction_m = Median(corrections_m);
  result.median_correction_deg = Median(corrections_deg);
  const double k = loop_options.appearance_min_correction_sigmas;
  if (result.median_correction_m <= k * loop_options.appearance_loop_sigma_m &&
      result.median_correction_deg <= k * loop_options.appearance_loop_sigma_deg) {
    result.map_already_agrees = true;
    return result;
  }

  closing::PoseGraphSolverOptions solver;
  solver.max_iterations = closing_options.max_iterations;
  result.graph = closing::OptimizePoseGraph(before, edges, {0}, solver);
  if (!result.graph.success) return result;

  // Keyframes move and their landmarks follow: the whole map is one ring for ApplyClosing.
  closing::ClosingResult moved;
  moved.success = true;
  moved.method = "pose_graph";
  for (size_t k = 0; k < keyframes.size(); ++k) moved.ring_keyframes.push_back(static_cast<int>(k));
  moved.world_from_keyframe_before = before;
  moved.world_from_keyframe_after = result.graph.world_from_cam;
  moved.world_from_current = result.graph.world_from_cam.back();
  result.landmarks_moved = closing::ApplyClosing(moved, map);
  result.closed = true;
  return result;
}

}  // namespace loopbench::pipeline
