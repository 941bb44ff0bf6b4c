// Per ground-truth query frame: its best ground-truth partner, its easiest one (least view
// change) and whether a detector found any loop there, so that a run's misses can be listed and
// looked at (gt_queries.csv), and recall read by view change.
#pragma once

#include <set>
#include <string>
#include <vector>

#include "eval/loops/ground_truth_loops.h"
#include "eval/loops/loop_metrics.h"
#include "slam/io/trajectory_io.h"

namespace loopbench::eval {

// How far a revisit's easiest partner is from the query's view (LoopGroundTruthOptions).
enum class ViewChange { kNear, kModerate, kFar };
// A moderate view change is within this multiple of the near bounds.
inline constexpr double kModerateViewChangeFactor = 2.0;
const char* ViewChangeName(ViewChange change);  // "near", "moderate", "far"

struct GroundTruthQuery {
  int frame = -1;
  int best_match_frame = -1;   // the earlier sampled frame of largest overlap that is a loop
  double best_overlap = 0;     // its overlap(frame, best_match_frame)
  int partners = 0;            // earlier sampled frames that are loops with it
  // The partner of least view change (see LoopGroundTruthOptions::view_near_distance_m), the
  // distance between the two camera centres and the angle of the rotation between them.
  int easiest_match_frame = -1;
  double easiest_distance_m = 0;
  double easiest_angle_deg = 0;
  ViewChange view_change = ViewChange::kNear;
  bool detected = false;       // some correct candidate has this query frame
  bool accepted = false;       // some correct accepted candidate has this query frame
};

// Every sampled query frame with a ground-truth loop, ascending. `groundtruth` has one pose per
// dataset frame (world_from_cam).
std::vector<GroundTruthQuery> GroundTruthQueries(const GroundTruthLoops& gt, const FrameTrack& track,
                                                 const io::StampedTrajectory& groundtruth,
                                                 const LoopGroundTruthOptions& options,
                                                 const std::vector<LabelledCandidate>& candidates);

// CSV: frame,best_match_frame,best_overlap,partners,detected,accepted,easiest_match_frame,
// easiest_distance_m,easiest_angle_deg,view_change.
std::string GroundTruthQueriesCsv(const std::vector<GroundTruthQuery>& queries);

// Per view change class: the query frames of `queries` in it, those with a correct accepted
// candidate, and their ratio (recall of the accepted candidates; null without frames).
struct ViewChangeRecall {
  ViewChange view_change = ViewChange::kNear;
  int gt_query_frames = 0;
  int accepted_frames = 0;
};
std::vector<ViewChangeRecall> RecallByViewChange(const std::vector<GroundTruthQuery>& queries);
// {"near": {"gt_query_frames", "accepted_frames", "recall"}, "moderate": ..., "far": ...}.
nlohmann::json RecallByViewChangeJson(const std::vector<ViewChangeRecall>& recall, const LoopGroundTruthOptions& options);

}  // namespace loopbench::eval
