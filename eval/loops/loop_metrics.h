// Loop-detection metrics of DESIGN.md "Definitions (eval)": precision = correct detections /
// detections; recall = query frames with a correct detection / query frames that have a
// ground-truth loop; the PR curve over the detector's score and the recall at 100 % precision.
#pragma once

#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "eval/loops/ground_truth_loops.h"
#include "eval/loops/loops_file.h"

namespace loopbench::eval {

// A candidate with its ground-truth label (a ground-truth loop or not).
struct LabelledCandidate {
  LoopCandidate candidate;
  bool correct = false;
  double overlap = 0;  // overlap(query, match) of DESIGN.md, the label's main criterion
  // A loop but for the view loss (LoopLabel::kContinuousView): neither correct nor false, left out
  // of every metric but DetectorMetrics::continuous_view_detections.
  bool continuous_view = false;
  // Set when the candidate has a match_from_query (eval/loops/loop_pose_error.h).
  std::optional<double> pose_error_m = std::nullopt;
  std::optional<double> pose_error_deg = std::nullopt;
};

// Nearest-rank percentiles of an error list: the p-th is the ceil(p/100 * n)-th smallest value
// (1-based), so every figure is an error that occurred; median = p50 (the lower middle value
// for an even count).
struct PosePercentiles {
  double median = 0;
  double p90 = 0;
  double max = 0;
};

// The relative poses of a detector's accepted detections that carry one (LabelledCandidate::pose_error_*).
struct LoopPoseMetrics {
  int detections_with_pose = 0;            // N: distinct accepted pairs with a pose
  PosePercentiles translation_error_m;
  PosePercentiles rotation_error_deg;
  int within_tolerance = 0;                // of N, within pose_max_error_m and pose_max_error_deg
  int true_positives_within_tolerance = 0; // T: of those, ground-truth loops
  double precision_with_pose = 0;          // T / N
  int detected_query_frames_with_pose = 0; // query frames with such a detection (the recall's rule)
  std::optional<double> recall_with_pose;  // that / the recall denominator; null without one
};

struct PrPoint {
  double score_threshold = 0;  // candidates with score >= threshold count as detections
  int detections = 0;
  int true_positives = 0;
  double precision = 0;
  double recall = 0;
};

struct DetectorMetrics {
  std::string detector;                  // a detector's name, or "all" (the union of accepted loops)
  int detections = 0;                    // distinct accepted (query, match) pairs
  int true_positives = 0;                // of those, ground-truth loops
  int detected_query_frames = 0;         // recall numerator
  int gt_query_frames = 0;               // recall denominator
  std::optional<double> precision;       // null without detections
  std::optional<double> recall;          // null without ground-truth query frames
  std::optional<double> recall_at_100_precision;  // null when there is no ground-truth query frame
  std::vector<PrPoint> pr_curve;         // one point per distinct score, descending thresholds
  int candidates = 0;                    // distinct pairs the PR curve sweeps
  int continuous_view_detections = 0;    // distinct accepted pairs left out as continuous views
  std::optional<LoopPoseMetrics> loop_pose;  // null when no detection carries a pose
};

// Per detector (sorted by name) and "all" last. `gt_query_frames`: the set of query frames that
// have a ground-truth loop (the recall denominator); `recall_frames`: the frames a correct
// detection may count for (the sampled frames; empty = every frame). Duplicate (query, match)
// pairs count once, with their highest score, accepted when any copy is.
// Detections are the accepted candidates; the PR curve sweeps every candidate of a detector (for
// "all": the accepted ones of every detector, so there scores of different detectors are mixed).
// Continuous views (LabelledCandidate::continuous_view) are left out of everything but
// continuous_view_detections. A pair's pose error is that of its first accepted copy in
// `candidates`' order (loops.json's), none when that copy has no pose; `options` gives the pose
// tolerances (pose_max_error_*).
std::vector<DetectorMetrics> ComputeLoopMetrics(const std::vector<LabelledCandidate>& candidates,
                                                const std::set<int>& gt_query_frames,
                                                const std::set<int>& recall_frames = {},
                                                const LoopGroundTruthOptions& options = {});

// The metrics with "loop_pose": {"detections_with_pose", "translation_error_m" and
// "rotation_error_deg": {"median", "p90", "max"}, "within_tolerance",
// "true_positives_within_tolerance", "precision_with_pose", "recall_with_pose"} or null.
nlohmann::json LoopMetricsJson(const DetectorMetrics& metrics);

}  // namespace loopbench::eval
