#include "slam/pipeline/slam_system.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "slam/io/error.h"
#include "slam/io/json_file.h"
#include "slam/loop/overlap_views.h"
#include "slam/pipeline/keyframe_neighbourhood.h"

namespace loopbench::pipeline {
namespace {

double SecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

SlamOptions ReadSlamOptions(const nlohmann::json& config, const std::string& source) {
  SlamOptions options;
  if (config.is_null()) return options;
  io::JsonFields fields(config, "", source);
  const nlohmann::json& features = fields.Child("features");
  const nlohmann::json& odometry = fields.Child("odometry");
  const nlohmann::json& loop = fields.Child("loop");
  const nlohmann::json& closing = fields.Child("closing");
  fields.Finish();
  options.odometry = odometry::ReadOdometryOptions(features, odometry, source);
  options.loop = ReadLoopOptions(loop, source);
  options.closing = closing::ReadClosingOptions(closing, source);
  return options;
}

nlohmann::json ToJson(const SlamOptions& options) {
  nlohmann::json json = odometry::ToJson(options.odometry);
  json["loop"] = ToJson(options.loop);
  json["closing"] = closing::ToJson(options.closing);
  return json;
}

SlamSystem::SlamSystem(const geometry::StereoRig& rig, const SlamOptions& options,
                       const geometry::Rigid3d& world_from_first_cam)
    : rig_(rig),
      options_(options),
      odometry_(rig, options.odometry, world_from_first_cam),
      voter_(options.loop.voting, rig.camera),
      verifier_(options.loop.verify, options.loop.corner, rig.camera),
      localizer_(options.loop.localize, &verifier_),
      consistency_(options.loop.consistency_m, options.loop.consistency_deg,
                   options.loop.consistency_window_frames * options.loop.vote_every_frames) {
  options_.loop.Check();
  options_.closing.Check();
}

AppearancePassResult SlamSystem::RunAppearancePass(const io::Dataset& dataset, const loop::Vocabulary& vocabulary) {
  AppearancePassResult pass =
      pipeline::RunAppearancePass(dataset, vocabulary, options_.loop, options_.closing, &odometry_.mutable_global_map());
  candidates_.insert(candidates_.end(), pass.candidates.begin(), pass.candidates.end());
  if (pass.closed) ++num_closings_;
  return pass;
}

SlamFrameResult SlamSystem::ProcessFrame(int frame_index, std::int64_t timestamp_ns, const cv::Mat& left,
                                         const cv::Mat& right) {
  SlamFrameResult result;
  result.odometry = odometry_.ProcessFrame(frame_index, timestamp_ns, left, right);
  if (previous_world_from_cam_) {
    path_since_closing_m_ += (result.odometry.world_from_cam.translation - previous_world_from_cam_->translation).norm();
  }
  const auto& keyframes = global_map().keyframes();
  // A loss starts a segment in a frame of its own (the odometry restarts at the last pose it
  // knew, which after a kidnap is wrong); its first keyframe is the one made at this frame.
  // A loss right after healthy tracking is a kidnap (or a sudden occlusion): the odometry restarts
  // at a pose that may be anywhere wrong, so a segment in a frame of its own starts at the keyframe
  // made at this frame, and relocalization runs until it succeeds. A gradual loss (a texture-poor
  // stretch) only leaves a gap of a few frames: the odometry goes on from its last pose and loop
  // closing removes the gap's error later; relocalizing there would invite look-alike places.
  const bool abrupt = previous_inliers_ >= options_.odometry.keyframe.min_inliers;
  if (result.odometry.tracking_lost && abrupt && lost_first_keyframe_ < 0 && options_.loop.relocalize_every_frames > 0) {
    lost_first_keyframe_ = static_cast<int>(keyframes.size()) - 1;
    lost_since_frame_ = frame_index;
  }
  previous_inliers_ = result.odometry.num_inliers;

  // A frame either relocalizes or votes: one that relocalized does not also look for a loop.
  const bool lost_before = lost_first_keyframe_ >= 0;
  if (lost_before) {
    if ((frame_index - lost_since_frame_) % options_.loop.relocalize_every_frames == 0) {
      RunRelocalization(frame_index, left, &result);
    }
  }
  // The current frame's grid depth, computed at most once, for the keyframe made here and for
  // every view-overlap estimate of this frame's loop attempts.
  std::optional<loop::GridDepth> grid_depth;
  KeepKeyframeGridDepths(frame_index, left, right, &grid_depth);
  if (!lost_before && options_.loop.vote_enabled && frame_index % options_.loop.vote_every_frames == 0) {
    RunVoting(frame_index, timestamp_ns, left, right, &grid_depth, &result);
  }
  result.lost = lost_first_keyframe_ >= 0;
  result.world_from_cam = odometry_.pose();
  previous_world_from_cam_ = result.world_from_cam;
  anchors_.push_back(closing::AnchorFrame(frame_index, timestamp_ns, result.world_from_cam, keyframes.back()));
  return result;
}

void SlamSystem::KeepKeyframeGridDepths(int frame_index, const cv::Mat& left, const cv::Mat& right,
                                        std::optional<loop::GridDepth>* grid_depth) {
  const auto& keyframes = global_map().keyframes();
  while (keyframe_grid_depths_.size() < keyframes.size()) {
    const odometry::Keyframe& keyframe = keyframes[keyframe_grid_depths_.size()];
    const bool made_here = keyframe.frame_index == frame_index;
    const bool needed = options_.loop.vote_enabled &&
                        ((options_.loop.view_overlap_occlusion &&
                          (options_.loop.min_view_overlap > 0 || options_.loop.min_view_overlap_searched > 0)) ||
                         (options_.loop.overlap_views_occlusion && options_.loop.overlap_views > 0));
    keyframe_grid_depths_.push_back(made_here && needed ? CurrentGridDepth(left, right, grid_depth) : loop::GridDepth{});
  }
}

const loop::GridDepth& SlamSystem::CurrentGridDepth(const cv::Mat& left, const cv::Mat& right,
                                                   std::optional<loop::GridDepth>* grid_depth) const {
  if (!*grid_depth) {
    *grid_depth = loop::EstimateGridDepth(left, right, rig_, options_.odometry.stereo, options_.loop.ViewOverlap());
  }
  return **grid_depth;
}

SlamSystem::LoopAttempt SlamSystem::AttemptLoop(int keyframe_index, int newest_candidate, int frame_index, const cv::Mat& left,
                                                const cv::Mat& right, const geometry::Rigid3d& world_from_cam_vo,
                                                std::optional<loop::GridDepth>* grid_depth) const {
  const double max_jump_m = options_.loop.max_jump_m + options_.loop.max_jump_per_m * path_since_closing_m_;
  const double max_turn_deg = options_.loop.max_turn_deg + options_.loop.max_turn_per_m_deg * path_since_closing_m_;
  LoopAttempt a;
  a.keyframe_index = keyframe_index;
  const odometry::Keyframe& keyframe = global_map().keyframes()[static_cast<size_t>(keyframe_index)];
  // A widened copy only when neighbours are asked for: the keyframe itself otherwise, uncopied.
  std::optional<odometry::Keyframe> widened;
  if (options_.loop.verify_neighbour_keyframes > 0) {
    NeighbourhoodOptions neighbourhood;
    neighbourhood.neighbours = options_.loop.verify_neighbour_keyframes;
    neighbourhood.newest_keyframe = newest_candidate;
    widened = WithNeighbourLandmarks(global_map(), keyframe_index, rig_.camera, neighbourhood);
  }
  a.verified = verifier_.Verify(left, widened ? *widened : keyframe, global_map(), world_from_cam_vo,
                                static_cast<std::uint64_t>(frame_index));
  a.message = a.verified.message;
  if (!a.verified.success) return a;
  if (a.verified.position_jump_m > max_jump_m || a.verified.rotation_jump_deg > max_turn_deg) {
    a.message = "correction " + std::to_string(a.verified.position_jump_m) + " m, " +
                std::to_string(a.verified.rotation_jump_deg) + " deg exceeds the drift bound " +
                std::to_string(max_jump_m) + " m, " + std::to_string(max_turn_deg) + " deg";
    return a;
  }
  const bool weak = a.verified.searched || a.verified.num_inliers < options_.loop.weak_loop_inliers;
  const double min_view_overlap =
      weak ? std::max(options_.loop.min_view_overlap, options_.loop.min_view_overlap_searched) : options_.loop.min_view_overlap;
  if (min_view_overlap > 0) {
    const geometry::Rigid3d keyframe_from_current = keyframe.world_from_cam.Inverse() * a.verified.world_from_cam;
    const loop::GridDepth* keyframe_grid_depth =
        options_.loop.view_overlap_occlusion && static_cast<size_t>(keyframe_index) < keyframe_grid_depths_.size()
            ? &keyframe_grid_depths_[static_cast<size_t>(keyframe_index)]
            : nullptr;
    a.view_overlap = loop::OverlapFromGridDepth(CurrentGridDepth(left, right, grid_depth), rig_.camera,
                                                keyframe_from_current, options_.loop.ViewOverlap(), keyframe_grid_depth)
                         .overlap;
    if (a.view_overlap < min_view_overlap) {
      a.message = "estimated view overlap " + std::to_string(a.view_overlap) + " below " + std::to_string(min_view_overlap) +
                  (a.verified.searched ? " (guided NCC search)" : weak ? " (weak loop)" : "");
      return a;
    }
  }
  a.acceptable = true;
  return a;
}

void SlamSystem::RunVoting(int frame_index, std::int64_t timestamp_ns, const cv::Mat& left, const cv::Mat& right,
                           std::optional<loop::GridDepth>* grid_depth, SlamFrameResult* result) {
  auto start = std::chrono::steady_clock::now();
  const geometry::Rigid3d world_from_cam_vo = odometry_.pose();
  const loop::VoteResult vote = voter_.Vote(global_map(), world_from_cam_vo, timestamp_ns);
  result->loop_times.vote_s = SecondsSince(start);
  // Without a vote, only the overlap views can give a candidate (LoopOptions::overlap_views_without_vote).
  const bool try_without_vote = options_.loop.verify_nearest_view && options_.loop.overlap_views > 0 &&
                                options_.loop.overlap_views_without_vote && vote.newest_candidate >= 0;
  if (!vote.success && !try_without_vote) return;

  start = std::chrono::steady_clock::now();
  std::optional<LoopAttempt> chosen;
  if (vote.success) chosen = AttemptLoop(vote.keyframe_index, vote.newest_candidate, frame_index, left, right, world_from_cam_vo, grid_depth);
  if ((!chosen || !chosen->acceptable) && options_.loop.verify_nearest_view) {
    // The voted keyframe failed a test (or there was none): the nearest views get their chance,
    // and the first that passes every test wins. One that only verifies replaces a voted keyframe
    // that did not even verify, so that the candidate reports how far it got.
    for (int nearest : FallbackKeyframes(vote, world_from_cam_vo, left, right, grid_depth)) {
      LoopAttempt next = AttemptLoop(nearest, vote.newest_candidate, frame_index, left, right, world_from_cam_vo, grid_depth);
      if (!chosen || next.acceptable || (next.verified.success && !chosen->verified.success)) chosen = std::move(next);
      if (chosen->acceptable) break;
    }
  }
  result->loop_times.verify_s = SecondsSince(start);
  if (!chosen) return;  // no vote and no keyframe overlapping enough: no candidate
  const int keyframe_index = chosen->keyframe_index;
  const loop::VerifyResult& verified = chosen->verified;
  const odometry::Keyframe& keyframe = global_map().keyframes()[static_cast<size_t>(keyframe_index)];
  LoopCandidate candidate;
  candidate.query_frame = frame_index;
  candidate.match_frame = keyframe.frame_index;
  candidate.match_keyframe = keyframe_index;
  candidate.votes = vote.votes_per_keyframe[static_cast<size_t>(keyframe_index)];
  candidate.score = verified.num_inliers;
  candidate.inliers = verified.num_inliers;
  candidate.verified = verified.success;
  candidate.message = chosen->message;
  candidate.correspondences = verified.num_correspondences;
  candidate.rms_px = verified.rms_px;
  candidate.position_jump_m = verified.position_jump_m;
  candidate.rotation_jump_deg = verified.rotation_jump_deg;
  candidate.world_from_cam_loop = verified.world_from_cam;
  // The keyframe's pose as the verification saw it: its landmarks are where the loop pose came from.
  if (verified.success) candidate.match_from_query = keyframe.world_from_cam.Inverse() * verified.world_from_cam;
  candidate.view_overlap = chosen->view_overlap;
  if (verified.num_inliers > 0) {
    candidate.verified_by = verified.searched ? "guided_ncc" : verified.guided ? "guided_klt" : "matcher";
  }
  candidate.accepted = chosen->acceptable;
  if (candidate.accepted && options_.loop.require_consistent_pair) {
    const std::vector<int> agreeing = consistency_.Agreeing(frame_index, world_from_cam_vo, verified.world_from_cam);
    // The loops this one agrees with are confirmed by it: accepted too, in loops.json (the
    // closing runs here, at the confirming frame).
    for (int earlier : agreeing) ConfirmWaitingLoop(earlier, &candidates_);
    if (agreeing.empty()) {
      candidate.accepted = false;
      candidate.message = kWaitingMessage;
    }
  }

  const bool due = last_closing_frame_ < 0 || frame_index - last_closing_frame_ >= options_.loop.min_frames_between_closings;
  const bool worth_closing = verified.position_jump_m >= options_.loop.min_closing_m ||
                             verified.rotation_jump_deg >= options_.loop.min_closing_deg;
  const bool strong_enough = verified.num_inliers >= options_.loop.min_closing_inliers;
  if (candidate.accepted && options_.closing.enabled && due && worth_closing && strong_enough) {
    start = std::chrono::steady_clock::now();
    // The odometry made this frame a keyframe: it is the ring's last node itself.
    const bool current_is_keyframe = result->odometry.is_keyframe;
    // The revisited keyframe anchors the loop's pose; the ring may start later (ClosingOptions::ring_start).
    const int ring_start = options_.closing.ResolvedRingStart() == "since_last_closing"
                               ? std::max(keyframe_index, last_closing_keyframe_)
                               : keyframe_index;
    closing::ClosingResult closed = closing::CloseLoop(&odometry_.mutable_global_map(), ring_start,
                                                       world_from_cam_vo, verified.world_from_cam, options_.closing,
                                                       current_is_keyframe);
    if (closed.success) {
      closing::CorrectLandmarks(closed, &odometry_.mutable_local_map().landmarks);
      odometry_.SetPose(closed.world_from_current);
      voter_.Reset();
      last_closing_frame_ = frame_index;
      last_closing_keyframe_ = static_cast<int>(global_map().keyframes().size()) - 1;
      path_since_closing_m_ = 0;
      // The correction is applied: a later loop that agrees asks for none.
      consistency_.ResetAfterClosing(frame_index);
      ++num_closings_;
      result->closed = true;
      result->closing = std::move(closed);
    } else {
      candidate.message = "closing failed: " + closed.message;
    }
    result->loop_times.closing_s = SecondsSince(start);
  }
  candidates_.push_back(candidate);
  result->loop = std::move(candidate);
}

std::vector<int> SlamSystem::FallbackKeyframes(const loop::VoteResult& vote, const geometry::Rigid3d& world_from_cam_vo,
                                              const cv::Mat& left, const cv::Mat& right,
                                              std::optional<loop::GridDepth>* grid_depth) const {
  std::vector<int> views;
  if (vote.success) views = NearestViewKeyframes(vote, world_from_cam_vo, options_.loop.nearest_views);
  if (options_.loop.overlap_views > 0) {
    loop::OverlapViewsOptions overlap_views;
    overlap_views.count = options_.loop.overlap_views;
    overlap_views.min_overlap = options_.loop.min_view_overlap;
    overlap_views.min_landmarks = options_.loop.verify.min_inliers;
    overlap_views.min_separation_ns = static_cast<std::int64_t>(options_.loop.overlap_views_separation_s * 1e9);
    for (int k : loop::LargestOverlapKeyframes(global_map().keyframes(), vote.newest_candidate,
                                               CurrentGridDepth(left, right, grid_depth), rig_.camera,
                                               world_from_cam_vo, overlap_views,
                                               options_.loop.overlap_views_occlusion ? &keyframe_grid_depths_ : nullptr,
                                               options_.loop.ViewOverlap())) {
      if (std::find(views.begin(), views.end(), k) == views.end()) views.push_back(k);
    }
  }
  if (vote.success) std::erase(views, vote.keyframe_index);  // tried first
  return views;
}

std::vector<int> SlamSystem::NearestViewKeyframes(const loop::VoteResult& vote, const geometry::Rigid3d& world_from_cam,
                                                 int count) const {
  const auto& keyframes = global_map().keyframes();
  const auto& voting = options_.loop.voting;
  std::vector<std::pair<double, int>> eligible;  // (viewpoint distance, keyframe)
  for (int k = 0; k <= vote.newest_candidate && k < static_cast<int>(vote.votes_per_keyframe.size()); ++k) {
    const int votes = vote.votes_per_keyframe[static_cast<size_t>(k)];
    const int owned = static_cast<int>(keyframes[static_cast<size_t>(k)].landmark_ids.size());
    if (votes < voting.min_votes || votes < voting.min_vote_fraction * owned) continue;
    const geometry::Rigid3d& pose = keyframes[static_cast<size_t>(k)].world_from_cam;
    const double distance = (pose.translation - world_from_cam.translation).norm() +
                            options_.loop.view_distance_m_per_rad *
                                geometry::RotationAngleRad(pose.rotation.inverse() * world_from_cam.rotation);
    eligible.emplace_back(distance, k);
  }
  // Ties go to the older keyframe: (distance, index) pairs sort by both.
  const size_t kept = std::min(eligible.size(), static_cast<size_t>(std::max(0, count)));
  std::partial_sort(eligible.begin(), eligible.begin() + static_cast<std::ptrdiff_t>(kept), eligible.end());
  std::vector<int> nearest;
  for (size_t i = 0; i < kept; ++i) nearest.push_back(eligible[i].second);
  return nearest;
}

void SlamSystem::RunRelocalization(int frame_index, const cv::Mat& left, SlamFrameResult* result) {
  const auto start = std::chrono::steady_clock::now();
  const loop::LocalizeResult localized =
      localizer_.Localize(left, global_map(), static_cast<std::uint64_t>(frame_index), lost_first_keyframe_);
  if (localized.success) {
    // The segment's frame differs from the map's by one rigid motion: the one that takes the
    // odometry's pose of this frame onto the localized pose.
    const geometry::Rigid3d world_from_segment = localized.verification.world_from_cam * odometry_.pose().Inverse();
    closing::MoveSegment(&odometry_.mutable_global_map(), lost_first_keyframe_, world_from_segment,
                         &odometry_.mutable_local_map().landmarks);
    odometry_.SetPose(localized.verification.world_from_cam);
    voter_.Reset();
    consistency_.Clear();  // the map moved under their corrections
    lost_first_keyframe_ = -1;
    lost_since_frame_ = -1;
    result->relocalized = true;
  }
  result->loop_times.localize_s = SecondsSince(start);
}

}  // namespace loopbench::pipeline
