// SequenceDetectorOptions: the checks, the JSON reader and writer of "loop.appearance".
#include <string>

#include "slam/io/error.h"
#include "slam/io/json_file.h"
#include "slam/loop/sequence_detector.h"

namespace loopbench::loop {
namespace {
constexpr const char* kPath = "loop.appearance";
}  // namespace

void SequenceDetectorOptions::Check() const {
  auto fail = [](const char* field, const char* expected) { throw InputError("options", std::string(kPath) + "." + field, expected); };
  if (frame_step < 1) fail("frame_step", "expected an integer >= 1");
  if (idf != "vocabulary" && idf != "sequence") fail("idf", "expected \"vocabulary\" or \"sequence\"");
  if (diagonal_band < 0) fail("diagonal_band", "expected an integer >= 0");
  if (verify_step < 1) fail("verify_step", "expected an integer >= 1");
  if (threads < 0) fail("threads", "expected an integer >= 0 (0 = all cores)");
  if (max_image_width_px != 0 && max_image_width_px < 32) fail("max_image_width_px", "expected 0 (full size) or a width >= 32");
  if (min_verified_pairs < 1) fail("min_verified_pairs", "expected an integer >= 1");
  if (!(min_verified_fraction >= 0 && min_verified_fraction <= 1)) fail("min_verified_fraction", "expected a fraction in [0, 1]");
  if (!(look_alike_ratio >= 0 && look_alike_ratio <= 1)) fail("look_alike_ratio", "expected a ratio in [0, 1]");
  if (!(look_alike_overlap > 0 && look_alike_overlap <= 1)) fail("look_alike_overlap", "expected a fraction in (0, 1]");
  if (look_alike_transitive_rows < 0) fail("look_alike_transitive_rows", "expected an integer >= 0 (0 = off)");
  if (!(min_view_overlap >= 0 && min_view_overlap <= 1)) fail("min_view_overlap", "expected a fraction in [0, 1]");
  view_overlap.Check();
  if (confirmed_min_essential_inliers < 5) fail("confirmed_min_essential_inliers", "expected an integer >= 5");
  if (confirmed_min_aligned_inliers < 3) fail("confirmed_min_aligned_inliers", "expected an integer >= 3");
  if (neighbour_pairs < 0) fail("neighbour_pairs", "expected an integer >= 0");
  if (!(neighbour_agreement_m > 0)) fail("neighbour_agreement_m", "expected a distance > 0");
  if (!(neighbour_agreement_deg > 0)) fail("neighbour_agreement_deg", "expected an angle > 0");
  if (extend_pairs < 0) fail("extend_pairs", "expected an integer >= 0");
  if (neighbour_guided_pairs < 0) fail("neighbour_guided_pairs", "expected an integer >= 0");
  if (!(neighbour_guided_radius_px > 0)) fail("neighbour_guided_radius_px", "expected a distance > 0");
  if (extend_max_gap < 0) fail("extend_max_gap", "expected an integer >= 0");
  if (triangle_min_pairs < 0) fail("triangle_min_pairs", "expected an integer >= 0");
  if (triangle_rows < 0) fail("triangle_rows", "expected an integer >= 0");
  if (!(triangle_agreement_m > 0)) fail("triangle_agreement_m", "expected a distance > 0");
  if (!(triangle_agreement_deg > 0)) fail("triangle_agreement_deg", "expected an angle > 0");
  if (pose_jump_rows < 0) fail("pose_jump_rows", "expected an integer >= 0");
  if (!(pose_jump_m > 0)) fail("pose_jump_m", "expected a distance > 0");
  if (island_gap_pairs < 0) fail("island_gap_pairs", "expected an integer >= 0");
  if (corner_pose_neighbour_pairs < 1) fail("corner_pose_neighbour_pairs", "expected an integer >= 1");
  if (!(near_revisit_s >= 0)) fail("near_revisit_s", "expected a time >= 0");
  if (!(min_time_apart_s >= 0)) fail("min_time_apart_s", "expected a time >= 0");
  if (!(near_min_displacement_m >= 0)) fail("near_min_displacement_m", "expected a distance >= 0");
  if (detector_name.empty()) fail("detector_name", "expected a non-empty name");
  features.Check();
  common_mode.Check();
  standardize.Check();
  sequence.Check();
  significance.Check();
  geometry.Check();
  corner_pose.Check();
}

SequenceDetectorOptions ReadSequenceDetectorOptions(const nlohmann::json& object, const std::string& source) {
  SequenceDetectorOptions o;
  if (object.is_null()) return o;
  const std::string path = kPath;
  io::JsonFields fields(object, path, source);
  fields.Read("frame_step", &o.frame_step);
  fields.Read("idf", &o.idf);
  fields.Read("diagonal_band", &o.diagonal_band);
  fields.Read("verify_step", &o.verify_step);
  fields.Read("min_verified_pairs", &o.min_verified_pairs);
  fields.Read("min_verified_fraction", &o.min_verified_fraction);
  fields.Read("look_alike_ratio", &o.look_alike_ratio);
  fields.Read("look_alike_overlap", &o.look_alike_overlap);
  fields.Read("look_alike_transitive_rows", &o.look_alike_transitive_rows);
  fields.Read("min_view_overlap", &o.min_view_overlap);
  fields.Read("confirmed_min_essential_inliers", &o.confirmed_min_essential_inliers);
  fields.Read("confirmed_min_aligned_inliers", &o.confirmed_min_aligned_inliers);
  fields.Read("neighbour_pairs", &o.neighbour_pairs);
  fields.Read("neighbour_agreement_m", &o.neighbour_agreement_m);
  fields.Read("neighbour_agreement_deg", &o.neighbour_agreement_deg);
  fields.Read("corner_pose_neighbour_pairs", &o.corner_pose_neighbour_pairs);
  fields.Read("extend_pairs", &o.extend_pairs);
  fields.Read("extend_max_gap", &o.extend_max_gap);
  fields.Read("neighbour_guided_pairs", &o.neighbour_guided_pairs);
  fields.Read("neighbour_guided_radius_px", &o.neighbour_guided_radius_px);
  fields.Read("triangle_min_pairs", &o.triangle_min_pairs);
  fields.Read("triangle_rows", &o.triangle_rows);
  fields.Read("triangle_agreement_m", &o.triangle_agreement_m);
  fields.Read("triangle_agreement_deg", &o.triangle_agreement_deg);
  fields.Read("pose_jump_rows", &o.pose_jump_rows);
  fields.Read("pose_jump_m", &o.pose_jump_m);
  fields.Read("island_gap_pairs", &o.island_gap_pairs);
  fields.Read("near_revisit_s", &o.near_revisit_s);
  fields.Read("min_time_apart_s", &o.min_time_apart_s);
  fields.Read("near_min_displacement_m", &o.near_min_displacement_m);
  fields.Read("threads", &o.threads);
  fields.Read("max_image_width_px", &o.max_image_width_px);
  fields.Read("detector_name", &o.detector_name);
  o.features = ReadBowFeatureOptions(fields.Child("features"), path + ".features", source);
  o.common_mode = ReadCommonModeOptions(fields.Child("common_mode"), path + ".common_mode", source);
  o.standardize = ReadStandardizeOptions(fields.Child("standardize"), path + ".standardize", source);
  o.sequence = ReadSequenceOptions(fields.Child("sequence"), path + ".sequence", source);
  o.significance = ReadSignificanceOptions(fields.Child("significance"), path + ".significance", source);
  o.geometry = ReadLoopGeometryOptions(fields.Child("geometry"), path + ".geometry", source);
  o.corner_pose = ReadCornerLoopPoseOptions(fields.Child("corner_pose"), path + ".corner_pose", source);
  fields.Finish();
  io::CheckOptionsFrom(o, source);
  return o;
}

nlohmann::json ToJson(const SequenceDetectorOptions& o) {
  return {{"frame_step", o.frame_step},
          {"idf", o.idf},
          {"diagonal_band", o.diagonal_band},
          {"verify_step", o.verify_step},
          {"min_verified_pairs", o.min_verified_pairs},
          {"min_verified_fraction", o.min_verified_fraction},
          {"look_alike_ratio", o.look_alike_ratio},
          {"look_alike_overlap", o.look_alike_overlap},
          {"look_alike_transitive_rows", o.look_alike_transitive_rows},
          {"min_view_overlap", o.min_view_overlap},
          {"confirmed_min_essential_inliers", o.confirmed_min_essential_inliers},
          {"confirmed_min_aligned_inliers", o.confirmed_min_aligned_inliers},
          {"neighbour_pairs", o.neighbour_pairs},
          {"neighbour_agreement_m", o.neighbour_agreement_m},
          {"neighbour_agreement_deg", o.neighbour_agreement_deg},
          {"corner_pose_neighbour_pairs", o.corner_pose_neighbour_pairs},
          {"extend_pairs", o.extend_pairs},
          {"extend_max_gap", o.extend_max_gap},
          {"neighbour_guided_pairs", o.neighbour_guided_pairs},
          {"neighbour_guided_radius_px", o.neighbour_guided_radius_px},
          {"triangle_min_pairs", o.triangle_min_pairs},
          {"triangle_rows", o.triangle_rows},
          {"triangle_agreement_m", o.triangle_agreement_m},
          {"triangle_agreement_deg", o.triangle_agreement_deg},
          {"pose_jump_rows", o.pose_jump_rows},
          {"pose_jump_m", o.pose_jump_m},
          {"island_gap_pairs", o.island_gap_pairs},
          {"near_revisit_s", o.near_revisit_s},
          {"min_time_apart_s", o.min_time_apart_s},
          {"near_min_displacement_m", o.near_min_displacement_m},
          {"threads", o.threads},
          {"max_image_width_px", o.max_image_width_px},
          {"detector_name", o.detector_name},
          {"features", ToJson(o.features)},
          {"common_mode", ToJson(o.common_mode)},
          {"standardize", ToJson(o.standardize)},
          {"sequence", ToJson(o.sequence)},
          {"significance", ToJson(o.significance)},
          {"geometry", ToJson(o.geometry)},
          {"corner_pose", ToJson(o.corner_pose)}};
}

}  // namespace loopbench::loop
