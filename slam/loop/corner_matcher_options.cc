#include "slam/loop/corner_matcher_options.h"

#include "slam/io/error.h"
#include "slam/io/json_file.h"

namespace loopbench::loop {
namespace {

constexpr const char* kPath = "loop.corner";

// features::ReadHarrisOptions starts from the odometry's defaults: lay the given keys over the
// matcher's own defaults (`base`) first (unknown keys still fail there).
features::HarrisOptions ReadMatcherHarris(const nlohmann::json& object, const std::string& source,
                                          const features::HarrisOptions& base);

}  // namespace

features::HarrisOptions MatcherHarrisDefaults() {
  features::HarrisOptions options;
  options.max_corners = 1000;
  options.quality_level = 0.001;
  options.min_distance_px = 4;
  return options;
}

namespace {
features::HarrisOptions ReadMatcherHarris(const nlohmann::json& object, const std::string& source,
                                          const features::HarrisOptions& base) {
  if (object.is_null()) return base;
  if (!object.is_object()) throw InputError(source, std::string(kPath) + ".harris", "expected an object");
  nlohmann::json merged = features::ToJson(base);
  merged.update(object);
  return features::ReadHarrisOptions(merged, source);
}
}  // namespace

void CornerMatcherOptions::Check() const {
  auto fail = [](const char* field, const std::string& expected) {
    throw InputError("options", std::string(kPath) + "." + field, "expected " + expected);
  };
  harris.Check();
  if (ncc_window_px < 3 || ncc_window_px > 31 || ncc_window_px % 2 == 0) fail("ncc_window_px", "an odd side in [3, 31]");
  if (!(ncc_min_score >= -1 && ncc_min_score < 1)) fail("ncc_min_score", "a score in [-1, 1)");
  if (ncc_candidates < 1 || ncc_candidates > 20) fail("ncc_candidates", "a count in [1, 20]");
  if (max_circles < 1) fail("max_circles", "a count >= 1");
  if (!(klt_max_shift_px > 0)) fail("klt_max_shift_px", "a distance > 0");
  if (grow_rounds < 0) fail("grow_rounds", "a count >= 0");
  if (grow_cell_px < 4) fail("grow_cell_px", "a side >= 4");
  if (!(grow_radius_px > 0)) fail("grow_radius_px", "a distance > 0");
  if (!(grow_max_residual_px > 0)) fail("grow_max_residual_px", "a distance > 0");
  if (!(fundamental_max_error_px >= 0)) fail("fundamental_max_error_px", "a distance >= 0 (0 = off)");
  if (fundamental_max_iterations < 1) fail("fundamental_max_iterations", "an integer >= 1");
  if (!(triple_neighbourhood_px >= 0)) fail("triple_neighbourhood_px", "a distance >= 0");
  if (!(min_radius_px > 0)) fail("min_radius_px", "a radius > 0");
  if (!(max_radius_px > min_radius_px)) fail("max_radius_px", "a radius > min_radius_px");
  if (!(max_scale_ratio >= 1)) fail("max_scale_ratio", "a ratio >= 1");
  if (!(theta_deg > 0 && theta_deg <= 180)) fail("theta_deg", "an angle in (0, 180]");
  if (orientation != "x1" && orientation != "sift") fail("orientation", "\"x1\" or \"sift\"");
  if (klt_warp != "similarity" && klt_warp != "affine") fail("klt_warp", "\"similarity\" or \"affine\"");
  if (!(max_affine_anisotropy >= 1)) fail("max_affine_anisotropy", "a ratio >= 1");
  if (descriptor_radius_px < 4 || descriptor_radius_px > 64) fail("descriptor_radius_px", "a radius in [4, 64]");
  if (!(descriptor_support_scale >= 0.5 && descriptor_support_scale <= 4)) {
    fail("descriptor_support_scale", "a factor in [0.5, 4]");
  }
  if (!(descriptor_max_distance > 0 && descriptor_max_distance <= 2)) {
    fail("descriptor_max_distance", "a distance in (0, 2]");
  }
  if (!(circle_agreement_px >= 0)) fail("circle_agreement_px", "a distance >= 0");
  if (!(circle_agreement_fraction >= 0 && circle_agreement_fraction <= 1)) {
    fail("circle_agreement_fraction", "a fraction in [0, 1]");
  }
  if (min_matches < 0) fail("min_matches", "a count >= 0");
  if (hypotheses < 1 || hypotheses > 16) fail("hypotheses", "a count in [1, 16]");
  if (max_trials < 0) fail("max_trials", "a count >= 0");
  if (max_descriptor_pairs < 0) fail("max_descriptor_pairs", "a count >= 0");
  if (single_circle_extra_descriptor_pairs < 0) fail("single_circle_extra_descriptor_pairs", "a count >= 0");
  if (!(klt_region_scale > 0 && klt_region_scale <= 10)) fail("klt_region_scale", "a factor in (0, 10]");
  if (klt_window_px < 3 || klt_window_px > 63 || klt_window_px % 2 == 0) fail("klt_window_px", "an odd side in [3, 63]");
  if (klt_pyramid_levels < 0 || klt_pyramid_levels > 6) fail("klt_pyramid_levels", "a count in [0, 6]");
  if (klt_max_iterations < 1) fail("klt_max_iterations", "a count >= 1");
  if (!(klt_epsilon_px > 0)) fail("klt_epsilon_px", "a tolerance > 0");
  if (!(klt_max_forward_backward_px > 0)) fail("klt_max_forward_backward_px", "a distance > 0");
  if (!(klt_min_ncc >= -1 && klt_min_ncc <= 1)) fail("klt_min_ncc", "a score in [-1, 1]");
}

CornerMatcherOptions ReadCornerMatcherOptions(const nlohmann::json& object, const std::string& source) {
  return ReadCornerMatcherOptions(object, source, CornerMatcherOptions{});
}

CornerMatcherOptions ReadCornerMatcherOptions(const nlohmann::json& object, const std::string& source,
                                              const CornerMatcherOptions& base) {
  CornerMatcherOptions options = base;
  if (object.is_null()) return options;
  io::JsonFields fields(object, kPath, source);
  options.harris = ReadMatcherHarris(fields.Child("harris"), source, base.harris);
  fields.Read("ncc_window_px", &options.ncc_window_px);
  fields.Read("ncc_min_score", &options.ncc_min_score);
  fields.Read("ncc_candidates", &options.ncc_candidates);
  fields.Read("max_circles", &options.max_circles);
  fields.Read("klt_max_shift_px", &options.klt_max_shift_px);
  fields.Read("grow_rounds", &options.grow_rounds);
  fields.Read("grow_cell_px", &options.grow_cell_px);
  fields.Read("grow_radius_px", &options.grow_radius_px);
  fields.Read("grow_max_residual_px", &options.grow_max_residual_px);
  fields.Read("fundamental_max_error_px", &options.fundamental_max_error_px);
  fields.Read("fundamental_max_iterations", &options.fundamental_max_iterations);
  fields.Read("triple_neighbourhood_px", &options.triple_neighbourhood_px);
  fields.Read("min_radius_px", &options.min_radius_px);
  fields.Read("max_radius_px", &options.max_radius_px);
  fields.Read("max_scale_ratio", &options.max_scale_ratio);
  fields.Read("theta_deg", &options.theta_deg);
  fields.Read("orientation", &options.orientation);
  fields.Read("descriptor_radius_px", &options.descriptor_radius_px);
  fields.Read("descriptor_support_scale", &options.descriptor_support_scale);
  fields.Read("descriptor_max_distance", &options.descriptor_max_distance);
  fields.Read("corroborate_circles", &options.corroborate_circles);
  fields.Read("circle_agreement_px", &options.circle_agreement_px);
  fields.Read("circle_agreement_fraction", &options.circle_agreement_fraction);
  fields.Read("max_trials", &options.max_trials);
  fields.Read("max_descriptor_pairs", &options.max_descriptor_pairs);
  fields.Read("single_circle_extra_descriptor_pairs", &options.single_circle_extra_descriptor_pairs);
  fields.Read("klt_region_scale", &options.klt_region_scale);
  fields.Read("klt_window_px", &options.klt_window_px);
  fields.Read("klt_pyramid_levels", &options.klt_pyramid_levels);
  fields.Read("klt_max_iterations", &options.klt_max_iterations);
  fields.Read("klt_epsilon_px", &options.klt_epsilon_px);
  fields.Read("klt_predict_rotation", &options.klt_predict_rotation);
  fields.Read("klt_warp", &options.klt_warp);
  fields.Read("max_affine_anisotropy", &options.max_affine_anisotropy);
  fields.Read("klt_max_forward_backward_px", &options.klt_max_forward_backward_px);
  fields.Read("klt_min_ncc", &options.klt_min_ncc);
  fields.Read("min_matches", &options.min_matches);
  fields.Read("hypotheses", &options.hypotheses);
  fields.Read("seed", &options.seed);
  fields.Finish();
  io::CheckOptionsFrom(options, source);
  return options;
}

nlohmann::json ToJson(const CornerMatcherOptions& options) {
  return {{"harris", features::ToJson(options.harris)},
          {"ncc_window_px", options.ncc_window_px},
          {"ncc_min_score", options.ncc_min_score},
          {"ncc_candidates", options.ncc_candidates},
          {"max_circles", options.max_circles},
          {"klt_max_shift_px", options.klt_max_shift_px},
          {"grow_rounds", options.grow_rounds},
          {"grow_cell_px", options.grow_cell_px},
          {"grow_radius_px", options.grow_radius_px},
          {"grow_max_residual_px", options.grow_max_residual_px},
          {"fundamental_max_error_px", options.fundamental_max_error_px},
          {"fundamental_max_iterations", options.fundamental_max_iterations},
          {"triple_neighbourhood_px", options.triple_neighbourhood_px},
          {"min_radius_px", options.min_radius_px},
          {"max_radius_px", options.max_radius_px},
          {"max_scale_ratio", options.max_scale_ratio},
          {"theta_deg", options.theta_deg},
          {"orientation", options.orientation},
          {"descriptor_radius_px", options.descriptor_radius_px},
          {"descriptor_support_scale", options.descriptor_support_scale},
          {"descriptor_max_distance", options.descriptor_max_distance},
          {"corroborate_circles", options.corroborate_circles},
          {"circle_agreement_px", options.circle_agreement_px},
          {"circle_agreement_fraction", options.circle_agreement_fraction},
          {"max_trials", options.max_trials},
          {"max_descriptor_pairs", options.max_descriptor_pairs},
          {"single_circle_extra_descriptor_pairs", options.single_circle_extra_descriptor_pairs},
          {"klt_region_scale", options.klt_region_scale},
          {"klt_window_px", options.klt_window_px},
          {"klt_pyramid_levels", options.klt_pyramid_levels},
          {"klt_max_iterations", options.klt_max_iterations},
          {"klt_epsilon_px", options.klt_epsilon_px},
          {"klt_predict_rotation", options.klt_predict_rotation},
          {"klt_warp", options.klt_warp},
          {"max_affine_anisotropy", options.max_affine_anisotropy},
          {"klt_max_forward_backward_px", options.klt_max_forward_backward_px},
          {"klt_min_ncc", options.klt_min_ncc},
          {"min_matches", options.min_matches},
          {"hypotheses", options.hypotheses},
          {"seed", options.seed}};
}

}  // namespace loopbench::loop
