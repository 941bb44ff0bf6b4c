#include "eval/tools/loops_command.h"

#include "eval/loops/loop_evaluation.h"
#include "eval/loops/query_frames_file.h"
#include "eval/plots/evaluation_plots.h"
#include "eval/tools/output_folder.h"
#include "slam/io/file_bytes.h"
#include "slam/io/json_file.h"

#include <cstdio>

namespace loopbench::eval {

LoopGroundTruthOptions LoopsOptionsFromConfig(const nlohmann::json& config, const std::string& source) {
  LoopGroundTruthOptions options;
  if (!config.is_object() || !config.contains("loops")) return options;
  io::JsonFields fields(config.at("loops"), "loops", source);
  fields.Read("min_overlap", &options.min_overlap);
  fields.Read("min_path_distance_m", &options.min_path_distance_m);
  fields.Read("min_time_s", &options.min_time_s);
  fields.Read("require_view_loss", &options.require_view_loss);
  fields.Read("frame_step", &options.frame_step);
  fields.Read("view_near_distance_m", &options.view_near_distance_m);
  fields.Read("view_near_angle_deg", &options.view_near_angle_deg);
  fields.Read("pose_max_error_m", &options.pose_max_error_m);
  fields.Read("pose_max_error_deg", &options.pose_max_error_deg);
  fields.Read("grid_cols", &options.overlap.grid_cols);
  fields.Read("grid_rows", &options.overlap.grid_rows);
  fields.Read("depth_tolerance_rel", &options.oracle.depth_tolerance_rel);
  fields.Read("depth_tolerance_abs_m", &options.oracle.depth_tolerance_abs_m);
  fields.Finish();
  options.Check();
  return options;
}

nlohmann::json LoopsOptionsToJson(const LoopGroundTruthOptions& o) {
  return {{"loops",
           {{"min_overlap", o.min_overlap},
            {"min_path_distance_m", o.min_path_distance_m},
            {"min_time_s", o.min_time_s},
            {"require_view_loss", o.require_view_loss},
            {"frame_step", o.frame_step},
            {"view_near_distance_m", o.view_near_distance_m},
            {"view_near_angle_deg", o.view_near_angle_deg},
            {"pose_max_error_m", o.pose_max_error_m},
            {"pose_max_error_deg", o.pose_max_error_deg},
            {"grid_cols", o.overlap.grid_cols},
            {"grid_rows", o.overlap.grid_rows},
            {"depth_tolerance_rel", o.oracle.depth_tolerance_rel},
            {"depth_tolerance_abs_m", o.oracle.depth_tolerance_abs_m}}}};
}

std::string FileNamePart(const std::string& name) {
  std::string out = name;
  for (char& c : out) {
    const bool keep = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '-' || c == '_';
    if (!keep) c = '_';
  }
  return out;
}

std::string LabelledCandidatesCsv(const std::vector<LabelledCandidate>& candidates) {
  std::string csv =
      "query_frame,match_frame,detector,score,verified,accepted,inliers,correct,overlap,pose_error_m,pose_error_deg,"
      "continuous_view\n";
  char head[64], tail[128], pose[96];
  for (const LabelledCandidate& l : candidates) {
    const LoopCandidate& c = l.candidate;
    std::snprintf(head, sizeof(head), "%d,%d,", c.query_frame, c.match_frame);
    std::snprintf(tail, sizeof(tail), ",%.9g,%d,%d,%d,%d,%.4f,", c.score, c.verified ? 1 : 0, c.accepted ? 1 : 0,
                  c.inliers, l.correct ? 1 : 0, l.overlap);
    if (l.pose_error_m && l.pose_error_deg) {
      std::snprintf(pose, sizeof(pose), "%.4f,%.4f", *l.pose_error_m, *l.pose_error_deg);
    } else {
      std::snprintf(pose, sizeof(pose), ",");  // two empty fields
    }
    csv.append(head).append(c.detector).append(tail).append(pose).append(l.continuous_view ? ",1\n" : ",0\n");
  }
  return csv;
}

std::string LoopPoseSummary(const nlohmann::json& metrics, const LoopGroundTruthOptions& options) {
  const nlohmann::json& loops = metrics.at("loops");
  std::vector<std::string> names;  // the detectors, then "all" (JSON objects sort their keys)
  for (const auto& [name, detector] : loops.items()) {
    if (name != "all") names.push_back(name);
  }
  if (names.size() > 1) names.push_back("all");  // with one detector "all" holds the same detections
  std::string summary;
  for (const std::string& name : names) {
    const nlohmann::json& pose = loops.at(name).at("loop_pose");
    if (pose.is_null()) continue;
    const nlohmann::json &t = pose.at("translation_error_m"), &r = pose.at("rotation_error_deg");
    char line[256];
    std::snprintf(line, sizeof(line),
                  "%d accepted with a pose, median error %.2f m %.1f deg, p90 %.2f m %.1f deg; "
                  "%d within %g m and %g deg (precision with pose %.2f)\n",
                  pose.at("detections_with_pose").get<int>(), t.at("median").get<double>(), r.at("median").get<double>(),
                  t.at("p90").get<double>(), r.at("p90").get<double>(), pose.at("within_tolerance").get<int>(),
                  options.pose_max_error_m, options.pose_max_error_deg, pose.at("precision_with_pose").get<double>());
    summary += "loop poses (" + name + "): " + line;
  }
  return summary;
}

nlohmann::json RunLoops(const io::Dataset& dataset, const std::filesystem::path& loops_file,
                        const LoopGroundTruthOptions& options, const std::filesystem::path& out_dir, bool plots,
                        const std::filesystem::path& query_frames_file) {
  const std::vector<LoopCandidate> candidates = ReadLoopsFile(loops_file, dataset.num_frames());
  // Read before the overlap matrix (the costly part), so that a bad file fails fast.
  const std::set<int> query_frames = query_frames_file.empty() ? std::set<int>{} : ReadQueryFrames(query_frames_file, dataset);
  const LoopEvaluation evaluation = EvaluateLoops(dataset, candidates, options, query_frames);
  io::WriteFileAtomic(out_dir / "candidates.csv", LabelledCandidatesCsv(evaluation.candidates));
  io::WriteFileAtomic(out_dir / "gt_queries.csv", GroundTruthQueriesCsv(evaluation.gt_queries));
  nlohmann::json json;
  json["loops"] = nlohmann::json::object();
  nlohmann::json plot_list = nlohmann::json::array();
  for (const DetectorMetrics& d : evaluation.detectors) {
    json["loops"][d.detector] = LoopMetricsJson(d);
    if (!plots) continue;
    std::vector<double> recall, precision;
    for (const PrPoint& p : d.pr_curve) {
      recall.push_back(p.recall);
      precision.push_back(p.precision);
    }
    const std::string name = "pr_" + FileNamePart(d.detector) + ".png";
    PlotPrecisionRecall(recall, precision, d.detector, d.recall_at_100_precision.value_or(0.0), PlotsDir(out_dir) / name);
    plot_list.push_back("plots/" + name);
  }
  const std::vector<ViewChangeRecall> by_view = RecallByViewChange(evaluation.gt_queries);
  if (plots) {
    PlotOverlapMatrix(evaluation.gt.overlap, PlotsDir(out_dir) / "gt_overlap.png");
    plot_list.push_back("plots/gt_overlap.png");
    std::vector<std::string> names;
    std::vector<int> accepted, frames;
    const double d = options.view_near_distance_m, a = options.view_near_angle_deg;
    for (const ViewChangeRecall& r : by_view) {
      char name[96];
      if (r.view_change == ViewChange::kFar) {
        std::snprintf(name, sizeof(name), "far (beyond %g m or %g deg)", kModerateViewChangeFactor * d,
                      kModerateViewChangeFactor * a);
      } else {
        const double k = r.view_change == ViewChange::kNear ? 1 : kModerateViewChangeFactor;
        std::snprintf(name, sizeof(name), "%s (<= %g m, %g deg)", ViewChangeName(r.view_change), k * d, k * a);
      }
      names.push_back(name);
      accepted.push_back(r.accepted_frames);
      frames.push_back(r.gt_query_frames);
    }
    PlotRecallByViewChange(names, accepted, frames, "recall by view change (all detectors, accepted loops)",
                           PlotsDir(out_dir) / "recall_by_view_change.png");
    plot_list.push_back("plots/recall_by_view_change.png");
    json["plots"] = plot_list;
  }
  json["loops_by_view_change"] = RecallByViewChangeJson(by_view, options);
  json["loops_ground_truth"] = LoopsOptionsToJson(options)["loops"];
  json["loops_ground_truth"]["sampled_frames"] = evaluation.gt.frames.size();
  json["loops_ground_truth"]["gt_query_frames"] = evaluation.gt_query_frames.size();
  json["loops_ground_truth"]["gt_loop_pairs"] = evaluation.gt.gt_loop_pairs;
  json["loops_ground_truth"]["continuous_view_pairs"] = evaluation.gt.continuous_view_pairs;
  json["loops_ground_truth"]["candidates"] = candidates.size();
  json["files"] = {{"dataset", dataset.folder().string()}, {"loops", loops_file.string()}};
  if (!query_frames_file.empty()) {
    nlohmann::json detectors = nlohmann::json::object();
    for (const DetectorMetrics& d : evaluation.query_frame_detectors) detectors[d.detector] = LoopMetricsJson(d);
    json["loops_over_query_frames"] = {{"file", query_frames_file.string()},
                                       {"frames", query_frames.size()},
                                       {"sampled_query_frames", evaluation.sampled_query_frames},
                                       {"gt_query_frames", evaluation.query_frame_gt_frames.size()},
                                       {"detectors", detectors}};
  }
  return json;
}

std::string QueryFrameRecallSummary(const nlohmann::json& metrics) {
  if (!metrics.contains("loops_over_query_frames")) return "";
  const nlohmann::json& over = metrics.at("loops_over_query_frames");
  std::string line = "recall over the " + over.at("gt_query_frames").dump() + " revisit frames of " +
                     over.at("file").get<std::string>() + " (of its " + over.at("sampled_query_frames").dump() +
                     " sampled frames):";
  for (const auto& [name, d] : over.at("detectors").items()) {
    line += " " + name + " " + d.at("recall").dump() + " (at 100 % precision " + d.at("recall_at_100_precision").dump() + ")";
  }
  return line + "\n";
}

}  // namespace loopbench::eval
