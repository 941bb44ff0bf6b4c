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

#include "eval/loops/loops_file.h"

namespace loopbench::eval {

// A candidate with its ground-truth label (a ground-truth loop or not).
struct LabelledCandidate {
  LoopCandidate candidate;
  bool correct = false;
  double overlap = 0;  // overlap(query, match) of DESIGN.md, the label's main criterion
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
};

// Per detector (sorted by name) and "all" last. `gt_query_frames`: the set of query frames that
// have a ground-truth loop (the recall denominator); `recall_frames`: the frames a correct
// detection may count for (the sampled frames; empty = every frame). Duplicate (query, match)
// pairs count once, with their highest score, accepted when any copy is.
// Detections are the accepted candidates; the PR curve sweeps every candidate of a detector (for
// "all": the accepted ones of every detector, so there scores of different detectors are mixed).
std::vector<DetectorMetrics> ComputeLoopMetrics(const std::vector<LabelledCandidate>& candidates,
                                                const std::set<int>& gt_query_frames,
                                                const std::set<int>& recall_frames = {});

nlohmann::json LoopMetricsJson(const DetectorMetrics& metrics);

}  // namespace loopbench::eval
