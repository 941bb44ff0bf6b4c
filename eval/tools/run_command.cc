#include "eval/tools/run_command.h"

#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>

#include "eval/loops/query_frames_file.h"
#include "eval/plots/evaluation_plots.h"
#include "eval/tools/loops_command.h"
#include "eval/tools/output_folder.h"
#include "eval/tools/traj_command.h"
#include "slam/io/dataset.h"
#include "slam/io/error.h"
#include "slam/io/json_file.h"

namespace loopbench::eval {
namespace {

std::string Number(const nlohmann::json& value, const char* format = "%.6f") {
  if (!value.is_number()) return "n/a";
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), format, value.get<double>());
  return buffer;
}

// trajectory.txt or trajectory_closed.txt of the run against the ground truth.
nlohmann::json EvaluateTrajectory(const Trajectory& ref, const std::map<std::int64_t, int>& frame_of_stamp,
                                  const std::filesystem::path& file, const std::string& name, const RunOptions& options,
                                  const std::filesystem::path& out_dir, bool plots) {
  const Trajectory est = ReadTrajectory(file, TrajectoryFormat::kTum);
  nlohmann::json json;
  json["file"] = file.string();
  std::vector<AlignMode> modes = {AlignMode::kSe3, AlignMode::kOrigin};
  if (options.traj.align != AlignMode::kSe3 && options.traj.align != AlignMode::kOrigin) modes.push_back(options.traj.align);
  TrajectoryMetrics origin_metrics;
  for (const AlignMode mode : modes) {
    TrajectoryMetricsOptions traj = options.traj;
    traj.align = mode;
    TrajectoryMetrics metrics;
    json[AlignModeName(mode)] = TrajMetricsAndPlots(ref, est, traj, file.string(), out_dir, plots,
                                                    name + "_" + AlignModeName(mode) + "_", &metrics);
    if (mode == AlignMode::kOrigin) origin_metrics = std::move(metrics);
  }
  // Laps on the associated ground truth; the per-lap error is invariant to the rigid alignment.
  const std::vector<Lap> laps = DetectLaps(origin_metrics.ref, options.laps);
  const std::vector<LapError> errors = ComputeLapErrors(origin_metrics.ref, origin_metrics.aligned_est, laps);
  nlohmann::json per_lap = nlohmann::json::array();
  std::vector<double> end_errors;
  double sum_m = 0;
  for (std::size_t k = 0; k < errors.size(); ++k) {
    const LapError& e = errors[k];
    per_lap.push_back({{"lap", k + 1},
                       {"start_frame", frame_of_stamp.at(origin_metrics.ref.stamps_ns[e.lap.start])},
                       {"end_frame", frame_of_stamp.at(origin_metrics.ref.stamps_ns[e.lap.end])},
                       {"path_m", e.lap.path_m},
                       {"end_point_error_m", e.end_point_error_m},
                       {"end_point_error_pct", e.end_point_error_pct},
                       {"cumulative_error_m", e.cumulative_error_m}});
    end_errors.push_back(e.end_point_error_m);
    sum_m += e.end_point_error_m;
  }
  json["laps"] = {{"return_radius_m", options.laps.return_radius_m},
                  {"min_lap_path_m", options.laps.min_lap_path_m},
                  {"count", errors.size()},
                  {"mean_end_point_error_m", errors.empty() ? nlohmann::json() : nlohmann::json(sum_m / errors.size())},
                  {"per_lap", per_lap}};
  if (plots && !errors.empty()) {
    const std::string plot = name + "_lap_errors.png";
    PlotLapErrors(end_errors, "Per-lap end-point error (" + name + ".txt)", PlotsDir(out_dir) / plot);
    json["laps"]["plot"] = "plots/" + plot;
  }
  return json;
}

void TrajectorySection(std::ostringstream& md, const std::string& name, const nlohmann::json& t) {
  md << "## " << name << ".txt\n\n`" << t["file"].get<std::string>() << "` against the dataset's groundtruth.txt.\n\n";
  md << "| alignment | ATE rmse [m] | ATE max [m] | pairs | RPE 1 frame [m] | RPE 1 frame [deg] | RPE "
     << Number(t["se3"]["rpe_distance"]["delta_m"], "%g") << " m [m] | KITTI [%] | KITTI [deg/m] |\n";
  md << "|---|---|---|---|---|---|---|---|---|\n";
  constexpr const char* kModes[] = {"se3", "origin", "sim3", "none"};  // report order
  for (const char* mode : kModes) {
    if (!t.contains(mode)) continue;
    const nlohmann::json& m = t[mode];
    md << "| " << mode << " | " << Number(m["ate"]["rmse_m"]) << " | " << Number(m["ate"]["max_m"]) << " | "
       << m["ate"]["pairs"].dump() << " | " << Number(m["rpe_frame"]["trans_rmse_m"]) << " | "
       << Number(m["rpe_frame"]["rot_rmse_deg"]) << " | " << Number(m["rpe_distance"]["trans_rmse_m"]) << " | "
       << Number(m["kitti"]["trans_pct"], "%.4f") << " | " << Number(m["kitti"]["rot_deg_per_m"]) << " |\n";
  }
  md << "\nKITTI segments of " << t["se3"]["kitti"]["lengths_m"].dump() << " m starting every "
     << t["se3"]["kitti"]["start_step_frames"].dump() << " frame(s); RPE on the unaligned estimate (evo).\n\n";
  const nlohmann::json& laps = t["laps"];
  md << "Laps (returns within " << Number(laps["return_radius_m"], "%g") << " m of the start): " << laps["count"].dump()
     << ".\n\n";
  if (!laps["per_lap"].empty()) {
    md << "| lap | frames | path [m] | end-point error [m] | [%] | with first poses aligned [m] |\n|---|---|---|---|---|---|\n";
    for (const auto& lap : laps["per_lap"]) {
      md << "| " << lap["lap"].dump() << " | " << lap["start_frame"].dump() << "-" << lap["end_frame"].dump() << " | "
         << Number(lap["path_m"], "%.3f") << " | " << Number(lap["end_point_error_m"]) << " | "
         << Number(lap["end_point_error_pct"], "%.3f") << " | " << Number(lap["cumulative_error_m"]) << " |\n";
    }
    md << "\n";
    if (laps.contains("plot")) md << "![per-lap end-point error](" << laps["plot"].get<std::string>() << ")\n\n";
  }
  for (const char* mode : kModes) {
    if (!t.contains(mode) || !t[mode].contains("plots")) continue;
    for (const auto& plot : t[mode]["plots"]) md << "![" << mode << "](" << plot.get<std::string>() << ")\n";
  }
  md << "\n";
}

void LoopsSection(std::ostringstream& md, const nlohmann::json& metrics) {
  const nlohmann::json& gt = metrics["loops_ground_truth"];
  md << "## loops.json\n\nGround-truth loops: overlap >= " << Number(gt["min_overlap"], "%g") << ", path distance > "
     << Number(gt["min_path_distance_m"], "%g") << " m, time > " << Number(gt["min_time_s"], "%g") << " s"
     << (gt.value("require_view_loss", false) ? ", the view lost in between (" + gt["continuous_view_pairs"].dump() +
                                                    " continuous-view pairs left out)"
                                              : std::string())
     << "; " << gt["gt_query_frames"].dump() << " query frames with a loop (" << gt["gt_loop_pairs"].dump() << " pairs, "
     << gt["sampled_frames"].dump() << " frames sampled every " << gt["frame_step"].dump() << ").\n\n";
  md << "| detector | precision | recall | recall at 100 % precision | detections | true positives | GT query frames |\n";
  md << "|---|---|---|---|---|---|---|\n";
  for (const auto& [name, d] : metrics["loops"].items()) {
    md << "| " << name << " | " << Number(d["precision"], "%.4f") << " | " << Number(d["recall"], "%.4f") << " | "
       << Number(d["recall_at_100_precision"], "%.4f") << " | " << d["detections"].dump() << " | "
       << d["true_positives"].dump() << " | " << d["gt_query_frames"].dump() << " |\n";
  }
  md << "\n";
  if (metrics.contains("loops_over_query_frames")) {
    // The appearance pass queries one keyframe per frame_step frames only: its recall over every
    // revisit frame is capped near 1 / frame_step, so the detectors compare over its frames.
    const nlohmann::json& over = metrics["loops_over_query_frames"];
    md << "Recall over the frames of `" << over["file"].get<std::string>() << "` only (" << over["frames"].dump() << " frames, "
       << over["sampled_query_frames"].dump() << " of them sampled, " << over["gt_query_frames"].dump()
       << " with a loop): the frames the appearance pass queried, where every detector could find a loop:\n\n";
    md << "| detector | recall over these frames | recall at 100 % precision | GT query frames among them |\n|---|---|---|---|\n";
    for (const auto& [name, d] : over["detectors"].items()) {
      md << "| " << name << " | " << Number(d["recall"], "%.4f") << " | " << Number(d["recall_at_100_precision"], "%.4f")
         << " | " << d["gt_query_frames"].dump() << " |\n";
    }
    md << "\n";
  }
  // Precision counts frames; a loop that is a loop can still carry a pose one texture period off.
  bool pose_header = false;
  for (const auto& [name, d] : metrics["loops"].items()) {
    if (!d.contains("loop_pose") || d["loop_pose"].is_null()) continue;
    const nlohmann::json& pose = d["loop_pose"];
    if (!pose_header) {
      md << "Loop poses (loops.json's match_from_query against the ground truth; within: at most "
         << Number(gt["pose_max_error_m"], "%g") << " m and " << Number(gt["pose_max_error_deg"], "%g") << " deg off):\n\n";
      md << "| detector | with a pose | median error | p90 error | max error | within | precision with pose | recall with pose |\n";
      md << "|---|---|---|---|---|---|---|---|\n";
      pose_header = true;
    }
    const nlohmann::json &t = pose["translation_error_m"], &r = pose["rotation_error_deg"];
    md << "| " << name << " | " << pose["detections_with_pose"].dump() << " | " << Number(t["median"], "%.3f") << " m "
       << Number(r["median"], "%.2f") << " deg | " << Number(t["p90"], "%.3f") << " m " << Number(r["p90"], "%.2f") << " deg | "
       << Number(t["max"], "%.3f") << " m " << Number(r["max"], "%.2f") << " deg | " << pose["within_tolerance"].dump() << " | "
       << Number(pose["precision_with_pose"], "%.4f") << " | " << Number(pose["recall_with_pose"], "%.4f") << " |\n";
  }
  if (pose_header) md << "\n";
  if (metrics.contains("loops_by_view_change")) {
    const nlohmann::json& by_view = metrics["loops_by_view_change"];
    md << "Query frames with a correct accepted loop, by the view change to their easiest ground-truth partner "
          "(near: within "
       << Number(by_view["near_distance_m"], "%g") << " m and " << Number(by_view["near_angle_deg"], "%g")
       << " deg; moderate: within twice that; far: beyond):";
    for (const char* name : {"near", "moderate", "far"}) {
      md << " " << name << " " << by_view[name]["accepted_frames"].dump() << " / " << by_view[name]["gt_query_frames"].dump();
    }
    md << ".\n\n";
  }
  if (metrics.contains("plots")) {
    for (const auto& plot : metrics["plots"]) md << "![" << plot.get<std::string>() << "](" << plot.get<std::string>() << ")\n";
  }
  md << "\n";
}

}  // namespace

RunOptions RunOptionsFromConfig(const nlohmann::json& config, const std::string& source) {
  RunOptions options;
  options.traj = TrajOptionsFromConfig(config, source, options.traj);
  options.loops = LoopsOptionsFromConfig(config, source);
  if (config.is_object() && config.contains("laps")) {
    io::JsonFields fields(config.at("laps"), "laps", source);
    fields.Read("return_radius_m", &options.laps.return_radius_m);
    fields.Read("min_lap_path_m", &options.laps.min_lap_path_m);
    fields.Finish();
    options.laps.Check();
  }
  return options;
}

nlohmann::json RunOptionsToJson(const RunOptions& options) {
  nlohmann::json json = TrajOptionsToJson(options.traj);
  json["loops"] = LoopsOptionsToJson(options.loops)["loops"];
  json["laps"] = {{"return_radius_m", options.laps.return_radius_m}, {"min_lap_path_m", options.laps.min_lap_path_m}};
  return json;
}

nlohmann::json RunRun(const RunCommandArgs& args, const RunOptions& options) {
  const io::Dataset dataset = io::Dataset::Open(args.dataset);
  const std::filesystem::path trajectory = args.run_dir / "trajectory.txt";
  const std::filesystem::path closed = args.run_dir / "trajectory_closed.txt";
  const std::filesystem::path loops = args.run_dir / "loops.json";
  const bool has_trajectory = std::filesystem::exists(trajectory), has_closed = std::filesystem::exists(closed);
  const bool has_loops = std::filesystem::exists(loops);
  if (!has_trajectory && !has_closed && !has_loops) {
    throw InputError(args.run_dir.string(), "",
                     "nothing to evaluate; expected a run folder with trajectory.txt, trajectory_closed.txt or loops.json");
  }
  const Trajectory ref = ReadTrajectory(args.dataset / "groundtruth.txt", TrajectoryFormat::kTum);
  const std::map<std::int64_t, int> frame_of_stamp = FrameOfStamp(dataset);  // ref's stamps: the same file

  nlohmann::json metrics;
  metrics["files"] = {{"dataset", args.dataset.string()}, {"run", args.run_dir.string()}};
  std::ostringstream md;
  md << "# loopbench-eval report\n\nDataset `" << args.dataset.string() << "`, run `" << args.run_dir.string()
     << "`. Every figure is in `metrics.json`; definitions in eval/README.md.\n\n";
  if (has_trajectory) {
    metrics["trajectory"] = EvaluateTrajectory(ref, frame_of_stamp, trajectory, "trajectory", options, args.out_dir, args.plots);
    TrajectorySection(md, "trajectory", metrics["trajectory"]);
  }
  if (has_closed) {
    metrics["trajectory_closed"] =
        EvaluateTrajectory(ref, frame_of_stamp, closed, "trajectory_closed", options, args.out_dir, args.plots);
    TrajectorySection(md, "trajectory_closed", metrics["trajectory_closed"]);
  }
  if (has_loops) {
    // The frames the run's appearance pass queried (appearance_frames.txt): the recall over them too.
    const std::filesystem::path query_frames = args.run_dir / "appearance_frames.txt";
    nlohmann::json loop_json = RunLoops(dataset, loops, options.loops, args.out_dir, args.plots,
                                        std::filesystem::exists(query_frames) ? query_frames : std::filesystem::path());
    metrics["loops"] = loop_json["loops"];
    if (loop_json.contains("loops_over_query_frames")) metrics["loops_over_query_frames"] = loop_json["loops_over_query_frames"];
    metrics["loops_ground_truth"] = loop_json["loops_ground_truth"];
    metrics["loops_by_view_change"] = loop_json["loops_by_view_change"];
    if (loop_json.contains("plots")) metrics["loops_plots"] = loop_json["plots"];
    nlohmann::json section = loop_json;
    LoopsSection(md, section);
  }
  const std::filesystem::path report = args.out_dir / "report.md";
  const std::filesystem::path temporary = report.string() + ".tmp";
  {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    if (!out) throw InputError(report.string(), "", "cannot write (is the folder writable?)");
    out << md.str();
  }
  std::filesystem::rename(temporary, report);
  metrics["report"] = "report.md";
  return metrics;
}

}  // namespace loopbench::eval
