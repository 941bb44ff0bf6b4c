// loopbench-eval: scores a run folder (or any trajectory files) against ground truth.
//   loopbench-eval traj --ref FILE --est FILE [--format tum|kitti|euroc] [--align se3|sim3|origin|none] --out DIR
//   loopbench-eval loops --dataset DIR --loops RUN/loops.json --out DIR
//   loopbench-eval matching --dataset DIR --pairs FILE --out DIR
//   loopbench-eval run --dataset DIR --run RUN --out DIR
// Bad input: one line on stderr, run.json with "status": "failed" in --out, exit code 2.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include "eval/tools/loops_command.h"
#include "eval/tools/matching_command.h"
#include "eval/tools/output_folder.h"
#include "eval/tools/run_command.h"
#include "eval/tools/traj_command.h"
#include "slam/io/error.h"
#include "slam/io/json_file.h"

namespace {

using namespace loopbench;
using namespace loopbench::eval;

std::string CommandLine(int argc, char** argv) {
  std::string line;
  for (int i = 0; i < argc; ++i) line += (i ? " " : "") + std::string(argv[i]);
  return line;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"loopbench-eval: drift, loop and matching metrics against exact ground truth"};
  app.require_subcommand(1);
  std::filesystem::path config_file;
  std::vector<std::string> overrides;
  std::filesystem::path out_dir;
  const auto add_common = [&](CLI::App* command) {
    command->add_option("--config", config_file, "options JSON (nested by stage, unknown keys are errors)");
    command->add_option("--set", overrides, "override one option: dotted.key=value (repeatable)");
    command->add_option("--out", out_dir, "output folder (metrics.json, plots/, run.json)")->required();
  };

  // traj
  TrajCommandArgs traj;
  std::string align;
  double max_dt_s = 0;
  double rpe_delta_m = 0;
  int segment_step = 0;
  CLI::App* traj_cmd = app.add_subcommand("traj", "ATE, RPE and KITTI segment drift of --est against --ref");
  traj_cmd->add_option("--ref", traj.ref_file, "reference trajectory")->required();
  traj_cmd->add_option("--est", traj.est_file, "estimated trajectory")->required();
  traj_cmd->add_option("--format", traj.format, "tum | kitti | euroc (both files)");
  traj_cmd->add_option("--ref-times", traj.ref_times_file, "KITTI times.txt of the reference");
  traj_cmd->add_option("--est-times", traj.est_times_file, "KITTI times.txt of the estimate");
  CLI::Option* align_opt = traj_cmd->add_option("--align", align, "se3 | sim3 | origin | none (default se3)");
  CLI::Option* dt_opt = traj_cmd->add_option("--max-dt-s", max_dt_s, "association threshold in s (default 0.01)");
  CLI::Option* seg_opt = traj_cmd->add_option("--segments-m", traj.segments_m, "KITTI segment lengths, e.g. 100,200,400");
  CLI::Option* step_opt =
      traj_cmd->add_option("--segment-step-frames", segment_step, "KITTI segment start step (default 10, devkit)");
  CLI::Option* rpe_opt = traj_cmd->add_option("--rpe-delta-m", rpe_delta_m, "RPE path distance in m (default 1)");
  bool no_plots = false;
  traj_cmd->add_flag("--no-plots", no_plots, "skip the PNG plots");
  add_common(traj_cmd);

  // loops
  std::filesystem::path dataset_dir, loops_file, pairs_file, run_dir;
  CLI::App* loops_cmd = app.add_subcommand("loops", "precision, recall and PR curve of loops.json against the ground-truth loops");
  loops_cmd->add_option("--dataset", dataset_dir, "loopbench dataset folder")->required();
  loops_cmd->add_option("--loops", loops_file, "loops.json (schema loopbench.loops/1)")->required();
  loops_cmd->add_flag("--no-plots", no_plots, "skip the PNG plots");
  std::filesystem::path query_frames_file;
  loops_cmd->add_option("--query-frames", query_frames_file,
                        "TUM file of the frames a detector queried (a run's appearance_frames.txt or keyframes.txt): "
                        "also the recall over those frames only (\"loops_over_query_frames\")");
  add_common(loops_cmd);

  // matching
  CLI::App* matching_cmd = app.add_subcommand("matching", "correct / all of matches between dataset frames at 1..5 px");
  matching_cmd->add_option("--dataset", dataset_dir, "loopbench dataset folder")->required();
  matching_cmd->add_option("--pairs", pairs_file, "pairs file (schema loopbench.match_pairs/1)")->required();
  matching_cmd->add_flag("--no-plots", no_plots, "skip the PNG plots");
  add_common(matching_cmd);

  // run
  CLI::App* run_cmd = app.add_subcommand("run", "everything a run folder allows: drift, laps, loops; metrics.json + report.md");
  run_cmd->add_option("--dataset", dataset_dir, "loopbench dataset folder")->required();
  run_cmd->add_option("--run", run_dir, "run folder (trajectory.txt, trajectory_closed.txt, loops.json)")->required();
  run_cmd->add_flag("--no-plots", no_plots, "skip the PNG plots");
  add_common(run_cmd);

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "loopbench-eval: " << e.what() << " (see --help)\n";
    return 2;
  }

  const std::string command_line = CommandLine(argc, argv);
  bool out_ready = false;
  try {
    PrepareOutputDir(out_dir);
    out_ready = true;
    const nlohmann::json config = io::LoadConfig(config_file, overrides);
    const std::string source = config_file.empty() ? "--set" : config_file.string();
    if (traj_cmd->parsed()) {
      TrajectoryMetricsOptions options = TrajOptionsFromConfig(config, source);
      if (*align_opt) options.align = ParseAlignMode(align, "--align");
      if (*dt_opt) options.max_dt_s = max_dt_s;
      if (*seg_opt) options.kitti.lengths_m = ParseLengthList(traj.segments_m, "--segments-m");
      if (*step_opt) {
        if (segment_step < 1) throw InputError("--segment-step-frames", "", "expected an integer >= 1");
        options.kitti.start_step_frames = static_cast<std::size_t>(segment_step);
      }
      if (*rpe_opt) options.rpe_delta_m = rpe_delta_m;
      traj.plots = !no_plots;
      traj.out_dir = out_dir;
      options.Check();
      io::WriteJsonFileAtomic(out_dir / "config.json", TrajOptionsToJson(options));
      const nlohmann::json metrics = RunTraj(traj, options);
      WriteMetrics(out_dir, metrics);
      const auto& ate = metrics["ate"];
      std::printf("ATE rmse %.6f m over %d pairs (align %s); RPE %.6f m, %.6f deg per frame; KITTI %.4f %%, %.6f deg/m\n",
                  ate["rmse_m"].get<double>(), ate["pairs"].get<int>(), metrics["alignment"]["mode"].get<std::string>().c_str(),
                  metrics["rpe_frame"]["trans_rmse_m"].is_null() ? 0.0 : metrics["rpe_frame"]["trans_rmse_m"].get<double>(),
                  metrics["rpe_frame"]["rot_rmse_deg"].is_null() ? 0.0 : metrics["rpe_frame"]["rot_rmse_deg"].get<double>(),
                  metrics["kitti"]["trans_pct"].is_null() ? 0.0 : metrics["kitti"]["trans_pct"].get<double>(),
                  metrics["kitti"]["rot_deg_per_m"].is_null() ? 0.0 : metrics["kitti"]["rot_deg_per_m"].get<double>());
    }
    if (loops_cmd->parsed()) {
      const LoopGroundTruthOptions options = LoopsOptionsFromConfig(config, source);
      io::WriteJsonFileAtomic(out_dir / "config.json", LoopsOptionsToJson(options));
      const io::Dataset dataset = io::Dataset::Open(dataset_dir);
      const nlohmann::json metrics = RunLoops(dataset, loops_file, options, out_dir, !no_plots, query_frames_file);
      WriteMetrics(out_dir, metrics);
      const auto& all = metrics["loops"]["all"];
      std::printf("loops (all accepted): precision %s, recall %s over %d ground-truth query frames, %d detections\n",
                  all["precision"].dump().c_str(), all["recall"].dump().c_str(), all["gt_query_frames"].get<int>(),
                  all["detections"].get<int>());
      std::printf("%s", LoopPoseSummary(metrics, options).c_str());
      std::printf("%s", QueryFrameRecallSummary(metrics).c_str());
      const auto& by_view = metrics["loops_by_view_change"];
      std::printf("recall by view change of the easiest partner (near: within %g m and %g deg; moderate: twice that):",
                  options.view_near_distance_m, options.view_near_angle_deg);
      for (const char* name : {"near", "moderate", "far"}) {
        std::printf(" %s %d/%d", name, by_view[name]["accepted_frames"].get<int>(), by_view[name]["gt_query_frames"].get<int>());
      }
      std::printf("\n");
    }
    if (matching_cmd->parsed()) {
      const MatchingOptions options = MatchingOptionsFromConfig(config, source);
      io::WriteJsonFileAtomic(out_dir / "config.json", MatchingOptionsToJson(options));
      const io::Dataset dataset = io::Dataset::Open(dataset_dir);
      const nlohmann::json metrics = RunMatching(dataset, pairs_file, options, out_dir, !no_plots);
      WriteMetrics(out_dir, metrics);
      const auto& overall = metrics["matching"]["overall"];
      std::printf("matching: %d of %d correct at %g px over %zu pairs\n", overall["correct"].get<int>(),
                  overall["matches"].get<int>(), options.eps_px_default, metrics["matching"]["pairs"].size());
    }
    if (run_cmd->parsed()) {
      const RunOptions options = RunOptionsFromConfig(config, source);
      io::WriteJsonFileAtomic(out_dir / "config.json", RunOptionsToJson(options));
      const nlohmann::json metrics = RunRun({dataset_dir, run_dir, out_dir, !no_plots}, options);
      WriteMetrics(out_dir, metrics);
      if (metrics.contains("trajectory")) {
        std::printf("trajectory.txt: ATE rmse %.6f m (se3), %.6f m (first pose)\n",
                    metrics["trajectory"]["se3"]["ate"]["rmse_m"].get<double>(),
                    metrics["trajectory"]["origin"]["ate"]["rmse_m"].get<double>());
      }
      if (metrics.contains("loops")) {
        std::printf("loops (all accepted): precision %s, recall %s\n", metrics["loops"]["all"]["precision"].dump().c_str(),
                    metrics["loops"]["all"]["recall"].dump().c_str());
        std::printf("%s", QueryFrameRecallSummary(metrics).c_str());
      }
      std::printf("report: %s\n", (out_dir / "report.md").string().c_str());
    }
    WriteRunStatus(out_dir, "ok", "", command_line);
  } catch (const InputError& e) {
    std::cerr << "loopbench-eval: " << e.what() << "\n";
    if (out_ready) {
      try {
        WriteRunStatus(out_dir, "failed", e.what(), command_line);
      } catch (const std::exception&) {
      }
    }
    return 2;
  }
  return 0;
}
