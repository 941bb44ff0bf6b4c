// SlamSystem: frames in, poses / keyframes / loops / map out. The front end of seed 000 §II
// (stereo odometry), then per frame the loop stage of §IV: keyframe voting (eq. 8-9) with the
// current pose, verification of the candidate by the corner matcher + P3P, closing of every
// accepted loop (cycle distribution or pose graph, "closing"), and relocalization against the
// keyframe database after a tracking loss (§II-D).
#pragma once

#include <cstdint>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "slam/closing/closed_trajectory.h"
#include "slam/closing/closing_options.h"
#include "slam/closing/loop_closer.h"
#include "slam/loop/keyframe_voting.h"
#include "slam/loop/localizer.h"
#include "slam/loop/loop_verifier.h"
#include "slam/loop/view_overlap.h"
#include "slam/odometry/stereo_odometry.h"
#include "slam/pipeline/appearance_pass.h"
#include "slam/pipeline/loop_candidate.h"
#include "slam/pipeline/loop_consistency.h"
#include "slam/pipeline/loop_options.h"

namespace loopbench::pipeline {

struct SlamOptions {
  odometry::OdometryOptions odometry;  // config keys "features" and "odometry"
  LoopOptions loop;                    // "loop"
  closing::ClosingOptions closing;     // "closing"
};

// The whole config object: {"features": {...}, "odometry": {...}, "loop": {...}, "closing": {...}};
// an unknown key at any level is an InputError naming `source` and the key.
SlamOptions ReadSlamOptions(const nlohmann::json& config, const std::string& source);
nlohmann::json ToJson(const SlamOptions& options);

struct LoopStageTimes {
  double vote_s = 0;
  double verify_s = 0;
  double closing_s = 0;
  double localize_s = 0;
};

struct SlamFrameResult {
  odometry::FrameResult odometry;       // the odometry's view (its pose before this frame's closing)
  geometry::Rigid3d world_from_cam;     // the online estimate after this frame's loop stage
  std::optional<LoopCandidate> loop;    // the voting's candidate, when there was one
  bool closed = false;                  // a loop was closed at this frame
  closing::ClosingResult closing;       // valid when closed
  bool relocalized = false;             // the lost segment was moved onto the map at this frame
  bool lost = false;                    // tracking was lost and not yet relocalized
  LoopStageTimes loop_times;
};

class SlamSystem {
 public:
  SlamSystem(const geometry::StereoRig& rig, const SlamOptions& options, const geometry::Rigid3d& world_from_first_cam);

  SlamFrameResult ProcessFrame(int frame_index, std::int64_t timestamp_ns, const cv::Mat& left, const cv::Mat& right);

  const odometry::GlobalMap& global_map() const { return odometry_.global_map(); }
  // Every frame's pose as the map holds it now (frames follow their keyframes through closings).
  io::StampedTrajectory ClosedTrajectory() const { return closing::ClosedTrajectory(anchors_, global_map()); }
  const std::vector<LoopCandidate>& loop_candidates() const { return candidates_; }
  // After the last frame: seed 001's appearance detector over the keyframes and one pose graph
  // with its loops (LoopOptions::appearance_enabled; slam/pipeline/appearance_pass.h). Its
  // candidates join loop_candidates(); a closing moves the map, so ClosedTrajectory() follows.
  AppearancePassResult RunAppearancePass(const io::Dataset& dataset, const loop::Vocabulary& vocabulary);
  int num_closings() const { return num_closings_; }

 private:
  // One verification of one candidate keyframe, with the acceptance tests that need no earlier
  // loop: the drift bound and the view overlap. `message` says which failed.
  struct LoopAttempt {
    int keyframe_index = -1;
    loop::VerifyResult verified;
    bool acceptable = false;
    double view_overlap = -1;  // -1 when not estimated
    std::string message;
  };
  // The current frame's side of the view-overlap estimate (it does not depend on the keyframe):
  // computed into `grid_depth` by the first caller that needs it, then reused.
  const loop::GridDepth& CurrentGridDepth(const cv::Mat& left, const cv::Mat& right,
                                          std::optional<loop::GridDepth>* grid_depth) const;
  // `grid_depth` as for CurrentGridDepth.
  // `newest_candidate`: the newest keyframe old enough to be revisited (loop::VoteResult).
  LoopAttempt AttemptLoop(int keyframe_index, int newest_candidate, int frame_index, const cv::Mat& left, const cv::Mat& right,
                          const geometry::Rigid3d& world_from_cam_vo, std::optional<loop::GridDepth>* grid_depth) const;
  void RunVoting(int frame_index, std::int64_t timestamp_ns, const cv::Mat& left, const cv::Mat& right,
                 std::optional<loop::GridDepth>* grid_depth, SlamFrameResult* result);
  // Keeps the grid depth of every keyframe made since the last call (the occlusion test of the
  // view overlap, LoopOptions::view_overlap_occlusion): a keyframe is made at the current frame,
  // whose grid depth it takes.
  void KeepKeyframeGridDepths(int frame_index, const cv::Mat& left, const cv::Mat& right,
                              std::optional<loop::GridDepth>* grid_depth);
  void RunRelocalization(int frame_index, const cv::Mat& left, SlamFrameResult* result);
  // The keyframes tried when the voted one fails or there is none (LoopOptions::verify_nearest_view),
  // in order: the nearest views (with a vote), then those with the largest predicted overlap;
  // the voted keyframe itself left out. `grid_depth` as for CurrentGridDepth.
  std::vector<int> FallbackKeyframes(const loop::VoteResult& vote, const geometry::Rigid3d& world_from_cam_vo,
                                     const cv::Mat& left, const cv::Mat& right,
                                     std::optional<loop::GridDepth>* grid_depth) const;
  // The `count` eligible keyframes (LoopOptions::verify_nearest_view) nearest the pose, nearest first.
  std::vector<int> NearestViewKeyframes(const loop::VoteResult& vote, const geometry::Rigid3d& world_from_cam,
                                        int count) const;

  geometry::StereoRig rig_;
  SlamOptions options_;
  odometry::StereoOdometry odometry_;
  loop::KeyframeVoter voter_;
  loop::LoopVerifier verifier_;
  loop::Localizer localizer_;
  std::vector<closing::FrameAnchor> anchors_;
  std::vector<LoopCandidate> candidates_;
  // Parallel to global_map().keyframes(): each keyframe's own grid depth, in its camera frame
  // (empty when the occlusion test is off, or for a keyframe not made at a frame of its own).
  std::vector<loop::GridDepth> keyframe_grid_depths_;
  int num_closings_ = 0;
  int last_closing_frame_ = -1;
  int last_closing_keyframe_ = -1;  // the newest keyframe when the last closing was made
  // Distance travelled (odometry) since the last closing, for the drift bound of LoopOptions.
  double path_since_closing_m_ = 0;
  std::optional<geometry::Rigid3d> previous_world_from_cam_;
  // The recent loops a new one must agree with (LoopOptions::require_consistent_pair): those that
  // passed every other acceptance test, never one the drift bound or the view overlap rejected.
  LoopConsistency consistency_;
  // First keyframe of the segment tracked since a tracking loss, -1 while on the map.
  int lost_first_keyframe_ = -1;
  int lost_since_frame_ = -1;
  int previous_inliers_ = 0;  // RANSAC inliers of the previous frame: was tracking healthy?
};

}  // namespace loopbench::pipeline
