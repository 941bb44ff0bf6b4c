// The whole SLAM config: every stage reads its own object, unknown keys and bad values are one
// InputError naming the dotted path, and the effective config round-trips through ToJson.
#include "slam/pipeline/slam_system.h"

#include <gtest/gtest.h>

#include "slam/io/error.h"

namespace loopbench::pipeline {
namespace {

std::string ErrorOf(const nlohmann::json& config) {
  try {
    ReadSlamOptions(config, "run.json");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(SlamOptions, ReadsTheLoopAndClosingStages) {
  const nlohmann::json config = {
      {"loop", {{"vote_every_frames", 2}, {"max_jump_per_m", 0.03}, {"nearest_views", 4},
                {"view_overlap_occlusion", false}, {"view_overlap_occlusion_tolerance_rel", 0.2},
                {"view_overlap_occlusion_tolerance_m", 0.1}, {"vote", {{"min_age_s", 3.0}}},
                {"verify", {{"guided_klt", false}}}, {"corner", {{"theta_deg", 20.0}}}}},
      {"closing", {{"method", "pose_graph"}, {"enabled", false}}}};
  const SlamOptions options = ReadSlamOptions(config, "run.json");
  EXPECT_EQ(options.loop.vote_every_frames, 2);
  EXPECT_DOUBLE_EQ(options.loop.max_jump_per_m, 0.03);
  EXPECT_DOUBLE_EQ(options.loop.voting.min_age_s, 3.0);
  EXPECT_FALSE(options.loop.view_overlap_occlusion);
  EXPECT_DOUBLE_EQ(options.loop.ViewOverlap().occlusion_tolerance_rel, 0.2);
  EXPECT_DOUBLE_EQ(options.loop.ViewOverlap().occlusion_tolerance_abs_m, 0.1);
  EXPECT_EQ(options.loop.nearest_views, 4);
  EXPECT_FALSE(options.loop.verify.guided_klt);
  EXPECT_DOUBLE_EQ(options.loop.corner.theta_deg, 20.0);
  // The verifier's matcher keeps its own default beside a given key (P3P checks its matches).
  EXPECT_FALSE(options.loop.corner.corroborate_circles);
  EXPECT_TRUE(loop::CornerMatcherOptions{}.corroborate_circles);
  EXPECT_FALSE(ReadSlamOptions(nlohmann::json::object(), "run.json").loop.corner.corroborate_circles);
  EXPECT_TRUE(ReadSlamOptions({{"loop", {{"corner", {{"corroborate_circles", true}}}}}}, "run.json")
                  .loop.corner.corroborate_circles);
  // Likewise the verifier's inlier bounds: the loop stage's own, the verifier's elsewhere.
  EXPECT_EQ(ReadSlamOptions(nlohmann::json::object(), "run.json").loop.verify.min_inliers, 12);
  EXPECT_EQ(loop::VerifyOptions{}.min_inliers, 20);
  EXPECT_EQ(options.loop.verify.min_inliers, 12);  // beside guided_klt = false
  EXPECT_EQ(options.loop.verify.guided_ncc_min_inliers, 12);
  EXPECT_EQ(options.loop.localize.min_inliers, 20);
  EXPECT_EQ(options.closing.method, "pose_graph");
  EXPECT_FALSE(options.closing.enabled);
  // The effective config reads back to the same options.
  const SlamOptions again = ReadSlamOptions(ToJson(options), "config.json");
  EXPECT_EQ(ToJson(again), ToJson(options));
}

TEST(SlamOptions, UnknownKeysAndBadValuesNameTheirPath) {
  EXPECT_NE(ErrorOf({{"loop", {{"vote_every_frame", 2}}}}).find("loop.vote_every_frame"), std::string::npos);
  EXPECT_NE(ErrorOf({{"loop", {{"vote", {{"min_age", 1}}}}}}).find("loop.vote.min_age"), std::string::npos);
  EXPECT_NE(ErrorOf({{"loop", {{"vote_every_frames", 0}}}}).find("loop.vote_every_frames"), std::string::npos);
  EXPECT_NE(ErrorOf({{"loop", {{"consistency_m", -1.0}}}}).find("loop.consistency_m"), std::string::npos);
  EXPECT_NE(ErrorOf({{"loop", {{"nearest_views", 0}}}}).find("loop.nearest_views"), std::string::npos);
  EXPECT_NE(ErrorOf({{"loop", {{"min_view_overlap", 1.5}}}}).find("loop.min_view_overlap"), std::string::npos);
  EXPECT_NE(ErrorOf({{"loop", {{"min_view_overlap_searched", -0.1}}}}).find("loop.min_view_overlap_searched"),
            std::string::npos);
  EXPECT_NE(ErrorOf({{"loop", {{"min_closing_inliers", -1}}}}).find("loop.min_closing_inliers"), std::string::npos);
  EXPECT_NE(ErrorOf({{"loop", {{"weak_loop_inliers", -1}}}}).find("loop.weak_loop_inliers"), std::string::npos);
  EXPECT_NE(ErrorOf({{"loop", {{"appearance_min_correction_sigmas", -1.0}}}}).find("loop.appearance_min_correction_sigmas"),
            std::string::npos);
  EXPECT_NE(ErrorOf({{"loop", {{"view_overlap_occlusion_tolerance_rel", -0.1}}}})
                .find("loop.view_overlap_occlusion_tolerance_rel"),
            std::string::npos);
  EXPECT_NE(ErrorOf({{"loop", {{"view_overlap_occlusion_tolerance_m", -1.0}}}})
                .find("loop.view_overlap_occlusion_tolerance_m"),
            std::string::npos);
  EXPECT_NE(ErrorOf({{"loop", {{"verify", {{"guided_ncc_search_px", 1}}}}}}).find("loop.verify.guided_ncc_search_px"),
            std::string::npos);
  EXPECT_NE(ErrorOf({{"loop", {{"overlap_views", -1}}}}).find("loop.overlap_views"), std::string::npos);
  EXPECT_NE(ErrorOf({{"loop", {{"overlap_views_separation_s", -0.5}}}}).find("loop.overlap_views_separation_s"),
            std::string::npos);
  EXPECT_NE(ErrorOf({{"loop", {{"vote", {{"min_path_m", -1.0}}}}}}).find("loop.vote.min_path_m"), std::string::npos);
  EXPECT_NE(ErrorOf({{"loop", {{"verify", {{"guided_window_px", 4}}}}}}).find("loop.verify.guided_window_px"),
            std::string::npos);
  EXPECT_NE(ErrorOf({{"closing", {{"method", "magic"}}}}).find("closing.method"), std::string::npos);
  EXPECT_NE(ErrorOf({{"loops", {}}}).find("loops"), std::string::npos);
  EXPECT_EQ(ErrorOf(nlohmann::json::object()), "");
}

}  // namespace
}  // namespace loopbench::pipeline
