// `loopbench-eval loops --dataset DIR --loops RUN/loops.json --out DIR`: the ground-truth loop set
// of the dataset and precision / recall / recall at 100 % precision / PR curve per detector.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "eval/loops/ground_truth_loops.h"
#include "eval/loops/loop_metrics.h"
#include "slam/io/dataset.h"

namespace loopbench::eval {

// The "loops" object of a tool config (unknown keys are errors):
//   {"loops": {"min_overlap", "min_path_distance_m", "min_time_s", "require_view_loss", "frame_step", "view_near_distance_m",
//              "view_near_angle_deg", "pose_max_error_m", "pose_max_error_deg", "grid_cols",
//              "grid_rows", "depth_tolerance_rel", "depth_tolerance_abs_m"}}
LoopGroundTruthOptions LoopsOptionsFromConfig(const nlohmann::json& config, const std::string& source);
nlohmann::json LoopsOptionsToJson(const LoopGroundTruthOptions& options);

// Returns {"loops": {"<detector>": {...}, "all": {...}}, "loops_ground_truth": {...}}, writes
// out_dir/candidates.csv (every candidate with its label, so a false loop can be looked up) and,
// when `plots`, out_dir/plots/pr_<detector>.png and gt_overlap.png (listed under "plots").
// With `query_frames_file` (TUM: a run's appearance_frames.txt or keyframes.txt) also
// "loops_over_query_frames": {"file", "frames", "sampled_query_frames", "gt_query_frames",
// "detectors": {"<detector>": {...}}}, the same metrics with recall over the sampled ones of those
// frames only (eval/loops/query_frames_file.h).
nlohmann::json RunLoops(const io::Dataset& dataset, const std::filesystem::path& loops_file,
                        const LoopGroundTruthOptions& options, const std::filesystem::path& out_dir, bool plots,
                        const std::filesystem::path& query_frames_file = {});

// "recall over the N revisit frames of FILE (of its M sampled frames): <detector> R (at 100 %
// precision R100) ..." from RunLoops' result; empty without "loops_over_query_frames".
std::string QueryFrameRecallSummary(const nlohmann::json& metrics);

// candidates.csv: query_frame,match_frame,detector,score,verified,accepted,inliers,correct,overlap,
// pose_error_m,pose_error_deg,continuous_view (one row per candidate, in loops.json's order; booleans 0/1; the
// pose errors with 4 decimals, empty fields for a candidate without match_from_query).
std::string LabelledCandidatesCsv(const std::vector<LabelledCandidate>& candidates);

// One line per detector of RunLoops' `metrics` whose accepted detections carry a pose ("all"
// too when there are several detectors): counts, median and p90 errors, those within the
// tolerances and the precision with pose. Empty when no detection has a pose.
std::string LoopPoseSummary(const nlohmann::json& metrics, const LoopGroundTruthOptions& options);

// A detector name as a file-name part: letters, digits, '-' and '_' kept, anything else '_'.
std::string FileNamePart(const std::string& name);

}  // namespace loopbench::eval
