// Per ground-truth query frame: its best ground-truth partner and whether a detector found any
// loop there, so that a run's misses can be listed and looked at (gt_queries.csv).
#pragma once

#include <set>
#include <string>
#include <vector>

#include "eval/loops/ground_truth_loops.h"
#include "eval/loops/loop_metrics.h"

namespace loopbench::eval {

struct GroundTruthQuery {
  int frame = -1;
  int best_match_frame = -1;   // the earlier sampled frame of largest overlap that is a loop
  double best_overlap = 0;     // its overlap(frame, best_match_frame)
  int partners = 0;            // earlier sampled frames that are loops with it
  bool detected = false;       // some correct candidate has this query frame
  bool accepted = false;       // some correct accepted candidate has this query frame
};

// Every sampled query frame with a ground-truth loop, ascending.
std::vector<GroundTruthQuery> GroundTruthQueries(const GroundTruthLoops& gt, const FrameTrack& track,
                                                 const LoopGroundTruthOptions& options,
                                                 const std::vector<LabelledCandidate>& candidates);

// CSV: frame,best_match_frame,best_overlap,partners,detected,accepted.
std::string GroundTruthQueriesCsv(const std::vector<GroundTruthQuery>& queries);

}  // namespace loopbench::eval
