#include "slam/pipeline/loop_options.h"

#include "slam/io/error.h"
#include "slam/io/json_file.h"

namespace loopbench::pipeline {
namespace {

constexpr const char* kPath = "loop";

}  // namespace

void LoopOptions::Check() const {
  auto fail = [](const char* field, const std::string& expected) {
    throw InputError("options", std::string(kPath) + "." + field, "expected " + expected);
  };
  if (vote_every_frames < 1) fail("vote_every_frames", "at least 1");
  if (!(view_distance_m_per_rad >= 0)) fail("view_distance_m_per_rad", "a length per radian >= 0");
  if (nearest_views < 1 || nearest_views > 20) fail("nearest_views", "a keyframe count in [1, 20]");
  if (verify_neighbour_keyframes < 0 || verify_neighbour_keyframes > 20) {
    fail("verify_neighbour_keyframes", "a keyframe count in [0, 20]");
  }
  if (overlap_views < 0 || overlap_views > 50) fail("overlap_views", "a keyframe count in [0, 50]");
  if (!(overlap_views_separation_s >= 0)) fail("overlap_views_separation_s", "a time >= 0");
  if (min_frames_between_closings < 1) fail("min_frames_between_closings", "at least 1");
  if (!(max_jump_m >= 0)) fail("max_jump_m", "a distance >= 0");
  if (!(min_view_overlap >= 0 && min_view_overlap <= 1)) fail("min_view_overlap", "a fraction in [0, 1]");
  if (!(min_view_overlap_searched >= 0 && min_view_overlap_searched <= 1)) {
    fail("min_view_overlap_searched", "a fraction in [0, 1]");
  }
  if (!(view_overlap_occlusion_tolerance_rel >= 0 && view_overlap_occlusion_tolerance_rel <= 10)) {
    fail("view_overlap_occlusion_tolerance_rel", "a fraction of the depth in [0, 10]");
  }
  if (!(view_overlap_occlusion_tolerance_m >= 0 && view_overlap_occlusion_tolerance_m <= 100)) {
    fail("view_overlap_occlusion_tolerance_m", "metres in [0, 100]");
  }
  if (!(max_jump_per_m >= 0)) fail("max_jump_per_m", "a ratio >= 0");
  if (!(max_turn_deg >= 0)) fail("max_turn_deg", "an angle >= 0");
  if (!(max_turn_per_m_deg >= 0)) fail("max_turn_per_m_deg", "an angle per metre >= 0");
  if (!(consistency_m > 0)) fail("consistency_m", "a distance > 0");
  if (!(consistency_deg > 0)) fail("consistency_deg", "an angle > 0");
  if (consistency_window_frames < 1) fail("consistency_window_frames", "at least 1");
  if (!(min_closing_m >= 0)) fail("min_closing_m", "a distance >= 0");
  if (!(min_closing_deg >= 0)) fail("min_closing_deg", "an angle >= 0");
  if (weak_loop_inliers < 0) fail("weak_loop_inliers", "an inlier count >= 0");
  if (min_closing_inliers < 0) fail("min_closing_inliers", "an inlier count >= 0");
  if (relocalize_every_frames < 0) fail("relocalize_every_frames", "0 (never) or more");
  if (appearance_enabled && appearance_vocabulary.empty()) {
    fail("appearance_vocabulary", "a vocabulary file when appearance_enabled is true (or run --vocab FILE)");
  }
  if (!(appearance_loop_sigma_m > 0)) fail("appearance_loop_sigma_m", "a standard deviation > 0");
  if (!(appearance_loop_sigma_deg > 0)) fail("appearance_loop_sigma_deg", "a standard deviation > 0");
  if (!(appearance_min_correction_sigmas >= 0)) fail("appearance_min_correction_sigmas", "a number of sigmas >= 0");
  appearance.Check();
  voting.Check();
  verify.Check();
  corner.Check();
  localize.Check();
}

loop::ViewOverlapOptions LoopOptions::ViewOverlap() const {
  loop::ViewOverlapOptions options;
  options.occlusion_tolerance_rel = view_overlap_occlusion_tolerance_rel;
  options.occlusion_tolerance_abs_m = view_overlap_occlusion_tolerance_m;
  return options;
}

loop::VerifyOptions LoopVerifyDefaults() {
  loop::VerifyOptions options;
  options.min_inliers = 12;
  options.guided_ncc_min_inliers = 12;
  return options;
}

loop::CornerMatcherOptions VerifierMatcherDefaults() {
  loop::CornerMatcherOptions options;
  options.corroborate_circles = false;
  options.klt_warp = "similarity";
  options.klt_max_forward_backward_px = 0.5;
  // Its figures (voting and closing on the office 5 laps) were measured before the lone circle
  // pair's extra budget; P3P + RANSAC checks its matches anyway.
  options.single_circle_extra_descriptor_pairs = 0;
  return options;
}

LoopOptions ReadLoopOptions(const nlohmann::json& object, const std::string& source) {
  LoopOptions options;
  if (object.is_null()) return options;
  io::JsonFields fields(object, kPath, source);
  fields.Read("vote_enabled", &options.vote_enabled);
  fields.Read("vote_every_frames", &options.vote_every_frames);
  fields.Read("verify_nearest_view", &options.verify_nearest_view);
  fields.Read("nearest_views", &options.nearest_views);
  fields.Read("verify_neighbour_keyframes", &options.verify_neighbour_keyframes);
  fields.Read("overlap_views", &options.overlap_views);
  fields.Read("overlap_views_separation_s", &options.overlap_views_separation_s);
  fields.Read("overlap_views_occlusion", &options.overlap_views_occlusion);
  fields.Read("overlap_views_without_vote", &options.overlap_views_without_vote);
  fields.Read("view_distance_m_per_rad", &options.view_distance_m_per_rad);
  fields.Read("min_frames_between_closings", &options.min_frames_between_closings);
  fields.Read("max_jump_m", &options.max_jump_m);
  fields.Read("max_jump_per_m", &options.max_jump_per_m);
  fields.Read("max_turn_deg", &options.max_turn_deg);
  fields.Read("max_turn_per_m_deg", &options.max_turn_per_m_deg);
  fields.Read("require_consistent_pair", &options.require_consistent_pair);
  fields.Read("min_view_overlap", &options.min_view_overlap);
  fields.Read("min_view_overlap_searched", &options.min_view_overlap_searched);
  fields.Read("weak_loop_inliers", &options.weak_loop_inliers);
  fields.Read("view_overlap_occlusion", &options.view_overlap_occlusion);
  fields.Read("view_overlap_occlusion_tolerance_rel", &options.view_overlap_occlusion_tolerance_rel);
  fields.Read("view_overlap_occlusion_tolerance_m", &options.view_overlap_occlusion_tolerance_m);
  fields.Read("consistency_m", &options.consistency_m);
  fields.Read("consistency_deg", &options.consistency_deg);
  fields.Read("consistency_window_frames", &options.consistency_window_frames);
  fields.Read("min_closing_m", &options.min_closing_m);
  fields.Read("min_closing_deg", &options.min_closing_deg);
  fields.Read("min_closing_inliers", &options.min_closing_inliers);
  fields.Read("relocalize_every_frames", &options.relocalize_every_frames);
  fields.Read("appearance_enabled", &options.appearance_enabled);
  fields.Read("appearance_vocabulary", &options.appearance_vocabulary);
  fields.Read("appearance_loop_sigma_m", &options.appearance_loop_sigma_m);
  fields.Read("appearance_loop_sigma_deg", &options.appearance_loop_sigma_deg);
  fields.Read("appearance_min_correction_sigmas", &options.appearance_min_correction_sigmas);
  options.appearance = loop::ReadSequenceDetectorOptions(fields.Child("appearance"), source);
  options.voting = loop::ReadVoteOptions(fields.Child("vote"), source);
  options.verify = loop::ReadVerifyOptions(fields.Child("verify"), source, LoopVerifyDefaults());
  options.corner = loop::ReadCornerMatcherOptions(fields.Child("corner"), source, VerifierMatcherDefaults());
  options.localize = loop::ReadLocalizeOptions(fields.Child("localize"), source);
  fields.Finish();
  io::CheckOptionsFrom(options, source);
  return options;
}

nlohmann::json ToJson(const LoopOptions& o) {
  return {{"vote_enabled", o.vote_enabled},
          {"vote_every_frames", o.vote_every_frames},
          {"verify_nearest_view", o.verify_nearest_view},
          {"nearest_views", o.nearest_views},
          {"verify_neighbour_keyframes", o.verify_neighbour_keyframes},
          {"overlap_views", o.overlap_views},
          {"overlap_views_separation_s", o.overlap_views_separation_s},
          {"overlap_views_occlusion", o.overlap_views_occlusion},
          {"overlap_views_without_vote", o.overlap_views_without_vote},
          {"view_distance_m_per_rad", o.view_distance_m_per_rad},
          {"min_frames_between_closings", o.min_frames_between_closings},
          {"max_jump_m", o.max_jump_m},
          {"max_jump_per_m", o.max_jump_per_m},
          {"max_turn_deg", o.max_turn_deg},
          {"max_turn_per_m_deg", o.max_turn_per_m_deg},
          {"require_consistent_pair", o.require_consistent_pair},
          {"min_view_overlap", o.min_view_overlap},
          {"min_view_overlap_searched", o.min_view_overlap_searched},
          {"weak_loop_inliers", o.weak_loop_inliers},
          {"view_overlap_occlusion", o.view_overlap_occlusion},
          {"view_overlap_occlusion_tolerance_rel", o.view_overlap_occlusion_tolerance_rel},
          {"view_overlap_occlusion_tolerance_m", o.view_overlap_occlusion_tolerance_m},
          {"consistency_m", o.consistency_m},
          {"consistency_deg", o.consistency_deg},
          {"consistency_window_frames", o.consistency_window_frames},
          {"min_closing_m", o.min_closing_m},
          {"min_closing_deg", o.min_closing_deg},
          {"min_closing_inliers", o.min_closing_inliers},
          {"relocalize_every_frames", o.relocalize_every_frames},
          {"appearance_enabled", o.appearance_enabled},
          {"appearance_vocabulary", o.appearance_vocabulary},
          {"appearance_loop_sigma_m", o.appearance_loop_sigma_m},
          {"appearance_loop_sigma_deg", o.appearance_loop_sigma_deg},
          {"appearance_min_correction_sigmas", o.appearance_min_correction_sigmas},
          {"appearance", loop::ToJson(o.appearance)},
          {"vote", loop::ToJson(o.voting)},
          {"verify", loop::ToJson(o.verify)},
          {"corner", loop::ToJson(o.corner)},
          {"localize", loop::ToJson(o.localize)}};
}

}  // namespace loopbench::pipeline
