// `loopbench-sim bench`: render speed against a raw Embree trace of the same primary rays.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace loopbench::sim {

struct BenchCommandArgs {
  std::filesystem::path scene_file;
  std::filesystem::path trajectory_file;
  int frames = 5;        // poses taken evenly along the trajectory
  int repetitions = 3;   // best of this many per configuration
  std::optional<int> threads;
  int only_case = 0;     // 1, 2 or 3: run only that configuration (for profiling); 0: all
  std::filesystem::path config_file;
  std::vector<std::string> overrides;
};

// Prints, per configuration (1 spp without shadows; shadows + 4x supersampling), ms per stereo
// pair for the full render, the raw packet trace, single-ray tracing, and the ratios.
void RunBenchCommand(const BenchCommandArgs& args);

}  // namespace loopbench::sim
