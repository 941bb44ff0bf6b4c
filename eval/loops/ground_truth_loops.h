// The ground-truth loop set of DESIGN.md "Definitions (eval)": frames i > j with
// overlap(i, j) >= min_overlap whose path distance apart exceeds min_path_distance_m and whose time
// apart exceeds min_time_s.
#pragma once

#include <opencv2/core.hpp>
#include <vector>

#include "eval/oracle/overlap.h"
#include "slam/io/trajectory_io.h"

namespace loopbench::eval {

struct LoopGroundTruthOptions {
  double min_overlap = 0.3;          // DESIGN.md: overlap(i, j) >= 0.3
  double min_path_distance_m = 2.0;  // DESIGN.md: path distance apart > 2 m (along the ground truth)
  double min_time_s = 5.0;           // DESIGN.md: time apart > 5 s
  // The overlap matrix is computed on frames 0, k, 2k, ... only (k = frame_step) to bound time
  // and memory (all frames' depth maps are held) on long datasets; 1 = every frame, exact.
  int frame_step = 1;
  // Recall by view change (gt_queries.csv, metrics.json "loops_by_view_change"): a query frame's
  // easiest partner is the ground-truth partner of least max(camera distance / near_distance_m,
  // rotation angle / near_angle_deg); the frame is "near" when that is <= 1, "moderate" when
  // <= 2, else "far". Not part of the loop definition: it says how hard a revisit is to
  // recognise, so that a recall can be read against the view changes of its dataset (a
  // reversed lap sees its walls from across the room: overlap >= 0.3 at 2-3 m and 30-60 deg).
  double view_near_distance_m = 1.0;
  double view_near_angle_deg = 20.0;
  // Loop poses (metrics.json "loop_pose", candidates.csv pose_error_m / pose_error_deg): an
  // accepted detection's relative pose (loops.json "match_from_query") within both bounds of the
  // ground truth's is a constraint a pose graph can use; one beyond them is an alias of the place
  // (repeated texture aligned one period off), which closing on would bend the map. They do not
  // change the ground-truth loop definition nor precision / recall (DESIGN.md's): they only feed
  // the pose figures. Must be > 0.
  double pose_max_error_m = 1.0;     // |t| of inverse(gt) * estimate, the query camera centre's error
  double pose_max_error_deg = 10.0;  // rotation angle of inverse(gt) * estimate
  OverlapOptions overlap;            // the sample grid (32 x 24)
  OracleOptions oracle;              // depth test tolerances
  void Check() const;                // InputError naming the field (loops.<name>)
};

// Cumulative path length along the ground truth and time since frame 0, per dataset frame.
struct FrameTrack {
  std::vector<double> path_m;
  std::vector<double> time_s;
};
FrameTrack TrackOf(const io::StampedTrajectory& groundtruth);

// Path and time criteria of a pair (either order).
bool FarEnoughApart(const FrameTrack& track, int i, int j, const LoopGroundTruthOptions& options);
bool IsGroundTruthLoop(const FrameTrack& track, int query, int match, double overlap_query_in_match,
                       const LoopGroundTruthOptions& options);

struct GroundTruthLoops {
  std::vector<int> frames;               // the sampled dataset frames (rows/columns of `overlap`)
  cv::Mat overlap;                       // CV_32FC1, (a, b) = Overlap(frames[a], frames[b])
  std::vector<bool> query_has_loop;      // per sampled frame: a ground-truth loop with an earlier sampled frame
  int gt_query_frames = 0;               // count of query_has_loop
  int gt_loop_pairs = 0;                 // pairs (i > j) of sampled frames that are loops

  // Position of dataset frame `frame` among the sampled ones, or -1.
  int SampleIndex(int frame) const;
};

// Sampled frames 0, k, 2k, ... < num_frames.
std::vector<int> SampledFrames(int num_frames, int frame_step);
// The loop set from a precomputed overlap matrix of `frames` (size frames x frames).
GroundTruthLoops GroundTruthFromOverlap(cv::Mat overlap, std::vector<int> frames, const FrameTrack& track,
                                        const LoopGroundTruthOptions& options);

}  // namespace loopbench::eval
