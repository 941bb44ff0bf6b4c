// loopbench-sim: render stereo loop datasets with exact ground truth.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>
#include <iostream>

#include "sim/tools/bench_command.h"
#include "sim/tools/info_command.h"
#include "sim/tools/render_command.h"
#include "slam/io/version.h"
#include "slam/io/error.h"

namespace {

constexpr int kBadInputExitCode = 2;

}  // namespace

int main(int argc, char** argv) {
  using namespace loopbench::sim;
  CLI::App app{"loopbench-sim: render stereo loop datasets with exact ground truth"};
  app.set_version_flag("--version", std::string(loopbench::kLoopbenchVersion));
  app.require_subcommand(1);

  RenderCommandArgs render;
  auto* render_cmd = app.add_subcommand("render", "render a scene along a trajectory into a dataset folder");
  render_cmd->add_option("--scene", render.scene_file, "scene JSON (scenes/*.json)")->required();
  render_cmd->add_option("--trajectory", render.trajectory_file, "trajectory JSON (scenes/trajectories/*.json)")->required();
  render_cmd->add_option("--out", render.out_folder, "dataset folder to write")->required();
  render_cmd->add_option("--frames", render.frames, "render only the first N frames");
  render_cmd->add_option("--threads", render.threads, "threads (0 = all cores); outputs do not depend on it");
  render_cmd->add_option("--seed", render.seed, "random seed (noise, jitter); overrides the config's seed");
  render_cmd->add_option("--config", render.config_file, "options JSON ({\"rig\": {...}, \"render\": {...}, \"sensor\": {...}})");
  render_cmd->add_option("--set", render.overrides, "override one option: dotted.key=value (repeatable)");
  render_cmd->add_flag("--resume", render.resume, "continue an interrupted render of the same inputs");
  render_cmd->add_flag("--force", render.force, "replace a complete dataset in --out");
  render_cmd->add_option("--stop-after-frames", render.stop_after_frames,
                         "stop after N new frames, leaving a partial dataset for --resume");
  render_cmd->callback([&] {
    if (render.resume && render.force) throw CLI::ValidationError("--resume and --force exclude each other");
  });

  std::filesystem::path info_folder;
  auto* info_cmd = app.add_subcommand("info", "print a dataset's summary");
  info_cmd->add_option("folder", info_folder, "dataset folder")->required();

  BenchCommandArgs bench;
  auto* bench_cmd = app.add_subcommand("bench", "time the renderer against a raw Embree trace of the same rays");
  bench_cmd->add_option("--scene", bench.scene_file, "scene JSON")->required();
  bench_cmd->add_option("--trajectory", bench.trajectory_file, "trajectory JSON (poses are taken from it)")->required();
  bench_cmd->add_option("--frames", bench.frames, "number of poses");
  bench_cmd->add_option("--repetitions", bench.repetitions, "timed repetitions (the median of their ratios is reported)");
  bench_cmd->add_option("--threads", bench.threads, "threads (0 = all cores)");
  bench_cmd->add_option("--case", bench.only_case, "only configuration 1 (1 spp, no shadows), 2 or 3; 0 = all");
  bench_cmd->add_option("--config", bench.config_file, "options JSON");
  bench_cmd->add_option("--set", bench.overrides, "override one option: dotted.key=value (repeatable)");

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "loopbench-sim: %s (see --help)\n", e.what());
    return kBadInputExitCode;
  }
  try {
    if (*render_cmd) RunRenderCommand(render);
    if (*info_cmd) std::fputs(DescribeDataset(info_folder).c_str(), stdout);
    if (*bench_cmd) RunBenchCommand(bench);
  } catch (const loopbench::InputError& e) {
    std::fprintf(stderr, "loopbench-sim: error: %s\n", e.what());
    return kBadInputExitCode;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "loopbench-sim: internal error: %s\n", e.what());
    return 1;
  }
  return 0;
}
