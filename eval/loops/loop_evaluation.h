// `loopbench-eval loops` without files to write: the ground-truth loop set of a dataset, every
// candidate labelled, and the metrics per detector.
#pragma once

#include <set>
#include <vector>

#include "eval/loops/ground_truth_loops.h"
#include "eval/loops/ground_truth_queries.h"
#include "eval/loops/loop_metrics.h"
#include "slam/io/dataset.h"

namespace loopbench::eval {

struct LoopEvaluation {
  GroundTruthLoops gt;
  std::vector<LabelledCandidate> candidates;
  std::vector<DetectorMetrics> detectors;  // per detector by name, then "all"
  std::set<int> gt_query_frames;           // the recall denominator's frames
  std::vector<GroundTruthQuery> gt_queries;  // the sampled ones with their best partner (gt_queries.csv)
  // With query frames given: the metrics again with recall over the sampled ones only (the frames
  // a detector such as the run's appearance pass queried), precision unchanged; empty otherwise.
  std::vector<DetectorMetrics> query_frame_detectors;
  std::set<int> query_frame_gt_frames;  // that recall's denominator: those with a loop
  int sampled_query_frames = 0;        // query frames that are sampled frames (all with frame_step 1)
};

// The overlap matrix of the sampled frames (options.frame_step), the ground-truth loops, each
// candidate labelled exactly (a pair with a frame outside the sample gets its own overlap
// computed), and ComputeLoopMetrics. With frame_step > 1 recall counts sampled query frames only;
// a sampled query frame whose correct detection matches an unsampled frame joins the denominator.
// A candidate with a match_from_query gets its pose error against the ground truth's.
// `query_frames` (dataset frames, e.g. ReadQueryFrames of a run's appearance_frames.txt) adds
// the metrics over them; empty = none.
LoopEvaluation EvaluateLoops(const io::Dataset& dataset, const std::vector<LoopCandidate>& candidates,
                             const LoopGroundTruthOptions& options, const std::set<int>& query_frames = {});

}  // namespace loopbench::eval
