#include "sim/render/render_benchmark.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "tests/sim/render/render_test_scenes.h"

namespace loopbench::sim {
namespace {

TEST(RenderBenchmark, TimesAllThreeMethodsAndFormatsRatios) {
  const Scene scene = testing::BoxRoom();
  const geometry::StereoRig rig = testing::TestRig(64, 48);
  const std::vector<geometry::Rigid3d> poses = {testing::LookAt({-2, 0, 1.5}, {1, 0, 0.5}),
                                                testing::LookAt({2, 1, 1.5}, {-1, 0, 0.5})};
  const RenderBenchmarkResult result = RunRenderBenchmark(scene, rig, poses, RenderOptions{}, 1);
  EXPECT_EQ(result.num_poses, 2);
  EXPECT_EQ(result.num_triangles, 24);
  EXPECT_GT(result.packet_trace_ms, 0);
  EXPECT_GT(result.single_trace_ms, 0);
  EXPECT_GT(result.render_ms, 0);
  EXPECT_GT(result.packet_trace_cpu_ms, 0);
  EXPECT_GT(result.render_cpu_ms, 0);
  EXPECT_DOUBLE_EQ(result.hit_fraction, 1.0);  // inside a closed room
  const std::string text = FormatRenderBenchmark(result);
  EXPECT_THAT(text, ::testing::HasSubstr("render / packet trace"));
  EXPECT_THAT(text, ::testing::HasSubstr("single-ray / packet"));
  EXPECT_THAT(text, ::testing::HasSubstr("cpu time"));
}

// The report says which radiance the full render shaded: grey only where the lighting is grey.
TEST(RenderBenchmark, ReportsGreyRadianceOnlyUnderGreyLighting) {
  Scene scene = testing::BoxRoom();  // its second light is coloured
  const geometry::StereoRig rig = testing::TestRig(32, 24);
  const std::vector<geometry::Rigid3d> poses = {testing::LookAt({-2, 0, 1.5}, {1, 0, 0.5})};
  RenderOptions options;
  options.grey_radiance = true;
  const RenderBenchmarkResult coloured = RunRenderBenchmark(scene, rig, poses, options, 1);
  EXPECT_FALSE(coloured.grey_radiance);
  EXPECT_THAT(FormatRenderBenchmark(coloured), ::testing::HasSubstr("radiance=rgb"));
  scene.lights[1].intensity = {1, 1, 1};
  const RenderBenchmarkResult grey = RunRenderBenchmark(scene, rig, poses, options, 1);
  EXPECT_TRUE(grey.grey_radiance);
  EXPECT_THAT(FormatRenderBenchmark(grey), ::testing::HasSubstr("radiance=grey"));
}

}  // namespace
}  // namespace loopbench::sim
