#include "sim/tools/bench_command.h"

#include <cstdio>

#include "sim/render/render_benchmark.h"
#include "sim/scene/scene_loader.h"
#include "sim/tools/sim_options.h"
#include "sim/trajectory/trajectory.h"
#include "slam/io/error.h"
#include "slam/io/json_file.h"

namespace loopbench::sim {

void RunBenchCommand(const BenchCommandArgs& args) {
  const nlohmann::json config = io::LoadConfig(args.config_file, args.overrides);
  SimOptions options = ReadSimOptions(config, args.config_file.empty() ? "--set" : args.config_file.string());
  if (args.threads) options.render.threads = *args.threads;
  if (args.frames < 1) throw InputError("--frames", "", "expected a positive frame count");
  if (args.only_case < 0 || args.only_case > 3) throw InputError("--case", "", "expected 0 (all), 1, 2 or 3");
  const Scene scene = LoadScene(args.scene_file, options.seed);
  const Trajectory trajectory = LoadTrajectory(args.trajectory_file, options.seed);
  std::vector<geometry::Rigid3d> poses;
  const std::size_t n = trajectory.frames.size();
  for (int k = 0; k < args.frames; ++k) poses.push_back(trajectory.frames[(k * n) / args.frames].world_from_cam);
  const geometry::StereoRig rig = options.rig.ToStereoRig();

  std::printf("scene %s, %dx%d, %d poses, median of %d repetitions, threads %d (0 = all)\n",
              args.scene_file.string().c_str(), rig.camera.width_px, rig.camera.height_px, args.frames,
              args.repetitions, options.render.threads);
  struct Case {
    const char* label;
    int samples_per_pixel;
    bool shadows;
  };
  int index = 0;
  for (const Case& c : {Case{"1 spp, shadows off", 1, false}, Case{"1 spp, shadows on", 1, true},
                        Case{"4 spp, shadows on", 4, true}}) {
    if (args.only_case != 0 && ++index != args.only_case) continue;
    RenderOptions render = options.render;
    render.samples_per_pixel = c.samples_per_pixel;
    render.shadows = c.shadows;
    const RenderBenchmarkResult result = RunRenderBenchmark(scene, rig, poses, render, args.repetitions);
    std::printf("== %s\n%s", c.label, FormatRenderBenchmark(result).c_str());
  }
}

}  // namespace loopbench::sim
