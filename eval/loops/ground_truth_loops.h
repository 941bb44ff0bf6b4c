// The ground-truth loop set of DESIGN.md "Definitions (eval)": frames i > j with
// overlap(i, j) >= min_overlap whose path distance apart exceeds min_path_distance_m and whose time
// apart exceeds min_time_s, and (require_view_loss) whose camera lost sight of j's view between
// them.
#pragma once

#include <climits>
#include <opencv2/core.hpp>
#include <vector>

#include "eval/oracle/overlap.h"
#include "slam/io/trajectory_io.h"

namespace loopbench::eval {

struct LoopGroundTruthOptions {
  double min_overlap = 0.3;          // DESIGN.md: overlap(i, j) >= 0.3
  double min_path_distance_m = 2.0;  // DESIGN.md: path distance apart > 2 m (along the ground truth)
  double min_time_s = 5.0;           // DESIGN.md: time apart > 5 s
  // A loop is a return: the camera left a place and came back to it. DESIGN.md's three criteria
  // also hold on a straight leg for a frame and the one 5 s behind it facing the same wall
  // (forward motion keeps the far wall in view: overlap 1.0 at 2 m and 0 deg). Nothing was left
  // there, odometry already links the two, and loop detectors are built to reject them (the
  // appearance detector's near_revisit rule); yet they made 66 of the 0.2.0 lobby's 321
  // "revisit frames" (lap 1's straights, before any earlier lap exists). With this set, (i, j) is
  // a loop only when the camera's view left j's place in between: some sampled frame k,
  // j < k < i, has overlap(k, j) < min_overlap. A pair that meets every other criterion is a
  // "continuous view": neither a loop nor a false loop, so a detection of one is left out of
  // precision, recall and the PR curve (metrics.json counts them). false = DESIGN.md's
  // definition as written.
  bool require_view_loss = true;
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
// The overlap, path and time criteria (every criterion but the view loss).
bool IsGroundTruthLoop(const FrameTrack& track, int query, int match, double overlap_query_in_match,
                       const LoopGroundTruthOptions& options);

// What a (query, match) pair is to the ground truth.
enum class LoopLabel {
  kNotLoop,
  kLoop,
  kContinuousView,  // a loop but for the view loss (LoopGroundTruthOptions::require_view_loss)
};
// `match_view_left_at`: the first frame after `match` whose view left it (kViewNeverLeft if none).
LoopLabel LabelLoop(const FrameTrack& track, int query, int match, double overlap_query_in_match,
                    int match_view_left_at, const LoopGroundTruthOptions& options);
inline constexpr int kViewNeverLeft = INT_MAX;

struct GroundTruthLoops {
  std::vector<int> frames;               // the sampled dataset frames (rows/columns of `overlap`)
  cv::Mat overlap;                       // CV_32FC1, (a, b) = Overlap(frames[a], frames[b])
  // Per sampled frame b: the first later sampled frame a with overlap(a, b) < min_overlap (a
  // dataset frame), kViewNeverLeft when the view never leaves it.
  std::vector<int> view_left_at;
  std::vector<bool> query_has_loop;      // per sampled frame: a ground-truth loop with an earlier sampled frame
  int gt_query_frames = 0;               // count of query_has_loop
  int gt_loop_pairs = 0;                 // pairs (i > j) of sampled frames that are loops
  int continuous_view_pairs = 0;         // pairs (i > j) of sampled frames that are continuous views

  // Position of dataset frame `frame` among the sampled ones, or -1.
  int SampleIndex(int frame) const;
  // The label of sampled frames a > b (positions in `frames`).
  LoopLabel SampledLabel(const FrameTrack& track, int a, int b, const LoopGroundTruthOptions& options) const;
};

// The first frame of [first, last) (ascending frames after a match) whose overlap with the match,
// by `overlap_with_match` (frame -> overlap(frame, match)), is below min_overlap; kViewNeverLeft
// when none is.
template <typename FrameIt, typename OverlapWithMatch>
int FirstViewLoss(FrameIt first, FrameIt last, OverlapWithMatch overlap_with_match, const LoopGroundTruthOptions& options) {
  for (; first != last; ++first) {
    if (overlap_with_match(*first) < options.min_overlap) return *first;
  }
  return kViewNeverLeft;
}

// Sampled frames 0, k, 2k, ... < num_frames.
std::vector<int> SampledFrames(int num_frames, int frame_step);
// The loop set from a precomputed overlap matrix of `frames` (size frames x frames).
GroundTruthLoops GroundTruthFromOverlap(cv::Mat overlap, std::vector<int> frames, const FrameTrack& track,
                                        const LoopGroundTruthOptions& options);

}  // namespace loopbench::eval
