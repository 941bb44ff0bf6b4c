// The appearance loop detector of seed 001 end to end, over a list of frames of a dataset
// (every k-th frame now; the VO's keyframes later): words -> tf-idf -> similarity matrix ->
// common-mode removal -> Smith-Waterman sequences -> shuffle significance -> loop geometry.
#pragma once

#include <Eigen/Core>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "slam/geometry/rigid3.h"
#include "slam/io/dataset.h"
#include "slam/loop/bow_features.h"
#include "slam/loop/common_mode.h"
#include "slam/loop/corner_loop_pose.h"
#include "slam/loop/loop_geometry.h"
#include "slam/loop/significance.h"
#include "slam/loop/similarity_standardize.h"
#include "slam/loop/smith_waterman.h"
#include "slam/loop/tfidf.h"
#include "slam/loop/view_overlap.h"
#include "slam/loop/vocabulary.h"

namespace loopbench::loop {

struct SequenceDetectorOptions {
  // Every k-th dataset frame enters the matrix (until keyframes from the VO are fed instead).
  int frame_step = 5;
  // idf from the vocabulary's training images ("vocabulary", usable online) or from the frames
  // of this sequence ("sequence", the seed's N images).
  std::string idf = "vocabulary";
  // Band of matrix rows around the diagonal zeroed before the decomposition.
  int diagonal_band = 3;
  // Verify every k-th pair along an accepted sequence (1 = all): neighbouring pairs repeat the geometry.
  int verify_step = 1;
  // Look-alike suppression (not in seed 001): a significant sequence whose query frames are
  // mostly (>= look_alike_overlap of them) the query frames of a stronger significant sequence
  // with a geometrically verified pair is rejected when its similarity per step is below look_alike_ratio times the stronger one's.
  // A query frame can only be at one place: twin corridors (identical parts) then match the
  // frame's own place strongly and the twin more weakly (measured on twin_corridors at 320x240:
  // 0.69 of the true sequence's strength), while revisits of one place in several laps match
  // about equally. 0 = off.
  double look_alike_ratio = 0.8;
  double look_alike_overlap = 0.5;
  // Transitive look-alikes (FindTransitiveLookAlikes): the tolerance in matrix rows (0 = off).
  // Why: a look-alike met for the first time has no stronger sequence to claim its query frames.
  // On twin_corridors at 640x480 the first lap's north segment against its south twin (frames
  // 670-835 against 260-410, p = 7e-6) verified 86 % of its pairs (39 % at 320x240) and passed
  // min_verified_fraction: 51 false loops. In the second lap the same north frames are claimed by
  // the first lap's north (accepted) and flagged against the south (look-alike), which rules the
  // first-lap sequence out. Measured (recall at precision 1.0 unless said): 0 false loops there
  // (0.582 at 0.859 before), office and lobby at 320x240 and office at 640x480 unchanged, lobby at
  // 640x480 0.701 -> 0.673 (one true sequence out, whose look-alike flag was itself wrong). The
  // mirrored test (r to s's match rows, l to its query rows), equally valid by that argument,
  // rejected true sequences on the office and the lobby (0.814 -> 0.773, 0.607 -> 0.455), where
  // revisits of revisits get look-alike flags: not used.
  int look_alike_transitive_rows = 2;
  // A significant sequence's verified pairs are accepted only when at least min_verified_pairs
  // of its pairs verified, and at least min_verified_fraction of those tried (1 and 0 = any). A
  // true revisit verifies along most of its length; a look-alike only where the identical parts
  // are. Measured with today's pipeline (320x240): true sequences verify 72-97 % of their pairs
  // on the office, 53-69 % on the lobby (30 deg yaw offsets); twin_corridors' look-alike
  // sequences 30-52 %, and the one that no stronger sequence claims (frames 670-825 against
  // 260-410, p = 9e-6) 39 %: at 0.25 it was accepted (19 false loops), at 0.5 none is.
  // Pairs the near_revisit_s test rejects are not counted as tried: they verified, and are
  // temporal neighbours rather than evidence against the alignment (the office's reversed-lap
  // turn, frames 420-520 against 260-370: 12 of 29 pairs confirm, 8 more are such neighbours;
  // counted, the sequence failed the fraction; not counted, office 0.715 -> 0.748 at precision 1.0).
  int min_verified_pairs = 3;
  double min_verified_fraction = 0.5;
  // A verified pair is accepted only when the views overlap by at least this much, estimated
  // from the query frame's own stereo depth on eval's grid moved by the pair's loop pose, with
  // the occlusion test against the match frame's grid depth (slam/loop/view_overlap.h, as voting
  // does with loop.min_view_overlap). Why: the geometry verifies views that share a few walls
  // without being revisits by the dataset's definition (overlap >= 0.3): on the lobby such pairs
  // (eval overlap 0.24-0.27) were the only false loops. 0 = off.
  double min_view_overlap = 0.32;
  // The estimate's grid and occlusion tolerances: eval's grid, as voting's (not read from JSON).
  ViewOverlapOptions view_overlap;
  // A verified pair less than near_revisit_s apart in time is accepted only when its loop pose
  // moves the camera by more than near_min_displacement_m. Why: a revisit (eval: > 5 s and > 2 m
  // of path apart) is a return, and the detector has no odometry for the path, but the straight
  // displacement is a lower bound of it. Where the robot is slow (the office's corners and its
  // reversed lap's turn) frames 5-7.5 s apart view the same wall from 1.4-1.9 m: that is a
  // temporal neighbourhood, not a loop, and once the step-down null no longer carried the
  // strong laps, such streaks along min_separation were the only false loops on the office
  // (17 pairs, precision 0.970). Beyond near_revisit_s a pair is taken to be a return.
  // 2.5 m, not eval's 2: the loop pose's translation is off by centimetres, and at 4 spp a pair
  // 5 s and 1.94 m apart (2.00 m of path) measured just over 2 m. The margin cost no recall on
  // the office or the lobby. 0 = off.
  double near_revisit_s = 10.0;
  // A pair at most this far apart in time is no loop (DESIGN.md: a ground-truth loop is more than
  // 5 s apart): it is not verified. Why: the matrix's min_separation lets streaks reach exactly
  // 5 s, where a forward run of 2.5 m passes near_min_displacement_m (the lobby at 640x480:
  // 7 such pairs, 50 frames apart, all accepted and none a loop). 0 = off.
  double min_time_apart_s = 5.0;
  double near_min_displacement_m = 2.5;
  // Two levels of evidence. A sequence is confirmed by pairs that pass the geometry's own counts
  // (geometry.min_essential_inliers, min_aligned_inliers: the counts min_verified_pairs and
  // min_verified_fraction use); once it is, its other pairs are accepted with these lower counts,
  // since the sequence already shows the loop and each pair only needs its pose. Measured at
  // 320x240: with the lower counts for every pair, twin_corridors' look-alike sequences verify
  // above the fraction and 25 false loops pass (10 Hz); used only inside confirmed sequences
  // they add the revisits whose views share fewer corners (the lobby's 30 deg yaw offsets):
  // office 0.690 -> 0.698, lobby 0.502 -> 0.520 at precision 1.0. At 8 aligned inliers a lobby
  // pair's pose was loose enough that its estimated view overlap (0.48) passed where eval's is
  // 0.26: one false loop. Equal to the geometry's counts = one level.
  int confirmed_min_essential_inliers = 12;
  int confirmed_min_aligned_inliers = 10;
  // A pair verified by the geometry's stereo fallback (geometry.stereo_fallback_hypotheses) counts
  // only when a verified pair at most neighbour_pairs positions away along its sequence puts the
  // query camera within neighbour_agreement_m per position of where this pair's pose puts it (in
  // the match camera's frame), and its rotation within neighbour_agreement_deg. Why: along a
  // sequence both traversals move on, so the loop pose changes by decimetres from pair to pair,
  // while a repeated pattern (the lobby's walls) aligns one pair at a pose metres off; the
  // fallback alone cannot tell (lobby frame 540 against 0: a pose 3.2 m off with 24 inliers and
  // no rival). 0 = no such test, the default: measured with a fallback rival ratio of 0.5 it
  // rejected 19 true office pairs (the reversed lap, where the neighbours fail too; office
  // 0.760 -> 0.719) and kept that lobby pair, whose neighbour (545 against 0) agreed.
  int neighbour_pairs = 0;
  double neighbour_agreement_m = 0.5;
  double neighbour_agreement_deg = 10.0;
  // Detector name in loops.json.
  std::string detector_name = "sequence";
  BowFeatureOptions features;
  CommonModeOptions common_mode;
  StandardizeOptions standardize;
  SequenceOptions sequence;
  SignificanceOptions significance;
  LoopGeometryOptions geometry;
  // Where the SIFT geometry fails, a pose from seed 000's corner matcher (corner_loop_pose.h). Such
  // a pair never confirms its sequence (it cannot let a look-alike through the verified
  // fraction), and it counts only when a pair at most corner_pose_neighbour_pairs positions away
  // that the SIFT geometry verified agrees with its pose (neighbour_agreement_m per position,
  // neighbour_agreement_deg): the matcher's all-wrong match sets on repeated texture give poses
  // too. Measured at 320x240, precision 1.0 throughout: office 0.748 -> 0.773 (4 spp 0.826 ->
  // 0.843), lobby 0.567 -> 0.586, twin_corridors 10 Hz 0 false (recall 0.496 -> 0.539), twin
  // ablation 2 Hz defaults 245 -> 295 accepted, 0 false. With the pose given the matcher's corners
  // with depth only (instead of its own Harris corners, depth looked up after) office 0.777, lobby
  // 0.583; neighbour window 6: lobby 0.592, 1: office 0.764, lobby 0.573.
  CornerLoopPoseOptions corner_pose;
  int corner_pose_neighbour_pairs = 3;
  // Past each end of an accepted sequence (confirmed, not a look-alike), up to this many pairs
  // are tried one matrix row at a time in the sequence's direction (along the query images only
  // where the match side reaches the matrix's edge), each with the same geometry and tests, until
  // more than extend_max_gap pairs in a row fail; a corner pose must agree with the last accepted
  // pair before it. Why: Smith-Waterman ends a path where the similarity fades, and the first
  // lap's return onto frame 0 is a vertical run at the matrix's edge that no diagonal path
  // reaches (office frames 190-215 against 0). Measured at 320x240 (1 spp, precision 1.0):
  // office 0.773 -> 0.798, lobby 0.586 -> 0.598 (gap 0) / 0.607 (gap 1), twin_corridors 0
  // false; 16 or 40 pairs find no more. 0 = off.
  int extend_pairs = 8;
  int extend_max_gap = 1;
  // Where a pair of an accepted sequence fails the geometry, its nearest pair at most
  // neighbour_guided_pairs positions away along the sequence that confirmed it lends its loop
  // pose: carried to this pair's frames by each traversal's own motion between the two pairs'
  // frames (the geometry between frames of one traversal), it predicts where the match frame's
  // features land, and the 5-point geometry runs again on the guided pairs of that prediction
  // (neighbour_guided_radius_px), with the counts of a confirmed sequence and without the stereo
  // fallback (whose 3-point RANSAC over such pairs found an office pose 21 deg from the
  // prediction, 2.2 m off). The pose must agree with the prediction (neighbour_agreement_m per
  // position, neighbour_agreement_deg; not with the lender's own pose, whose rotation changes
  // faster than that where a traversal turns) and pass every test after the geometry (view
  // overlap, near_revisit_s); such a pair never confirms, so no retry lends to another.
  // Why: inside a true sequence the ratio test fails where the view change grows (the lobby's
  // 30 deg yaw offsets: 9-11 essential inliers at frames 1555-1580 against 300-330, eval overlap
  // 0.75-0.91), and a pair's own relaxed pose, which the guided matching starts from otherwise,
  // needs 6 inliers that such a pair does not have. Measured at 320x240 (recall at precision
  // 1.0, off -> on): lobby 4 spp 0.839 -> 0.855 (218 of 255; 1 spp 0.749 -> 0.765), office 4 spp
  // 0.859 unchanged (11 more pairs) and 1 spp 0.822 -> 0.826, twin_corridors 0.891 with no false
  // loop. A retried pose is as good as its lender's: the lobby's two retries 1.6 and 1.9 m off
  // had lenders 1.5 and 1.7 m off. 3 or 6 positions the same, 1 gave the lobby 0.843. 0 = off.
  int neighbour_guided_pairs = 3;
  // The guided matching's radius for those retries (px; LoopGeometryOptions::guided_radius_px is
  // the radius around a pair's own hypothesis). The carried pose is off by both motions'
  // errors: on the 4-spp lobby (agreement with the lender, stereo fallback on) 5 px gave 0.839,
  // 10 px 0.847, 16 px 0.851, 25 px 0.847.
  double neighbour_guided_radius_px = 16;
  // A significant sequence that its own pairs do not confirm (under min_verified_fraction, with
  // at least min_verified_pairs confirming) is accepted when at least triangle_min_pairs of its
  // confirming pairs (q, b) are closed by a third pass z: loops of the sequences accepted so far
  // join z to rows within triangle_rows of q and of b, z is more than sequence.min_separation rows
  // from both, and the pair's pose agrees with the composition through z within
  // triangle_agreement_m and triangle_agreement_deg (slam/loop/triangle_confirmation.h). Why: the
  // fraction is the defence against look-alikes, but it also rejects true revisits whose path
  // crosses a bridge of failed pairs (the 0.2.0 lobby at seed 0: frames 530-845 against 0-245,
  // 51 of 106 pairs confirm, 70 verify, all true), and a third pass sees the same place as both,
  // which a look-alike is not. Only confirming pairs count, and only loops accepted before this
  // test close them (no chains). Measured at 320x240 (recall at precision 1.0): that lobby
  // sequence has 12 such pairs and is accepted, lobby 0.464 -> 0.604; office (0.702), lobby at
  // seed 1 (0.564), twin_corridors (0 false), the 0.1.0 office and lobby, and the 640x480 lobby
  // (0.673 -> 0.676 of accepted loops, its 10 false loops as before) and twin_corridors (0
  // false) are unchanged. Offline over the same outputs, at 1-3 rows and 0.5-1.5 m, that
  // sequence had 13-19 such pairs and every other rejected sequence at most 1 (twin_corridors'
  // and the office exit room's look-alikes 0). 0 = off.
  int triangle_min_pairs = 3;
  int triangle_rows = 2;
  double triangle_agreement_m = 1.0;
  double triangle_agreement_deg = 10.0;
  // Last, an accepted pair whose pose agrees with none of the other accepted pairs of its sequence
  // within pose_jump_rows matrix rows (in both images) is not accepted (`pose_jump`): agreeing is
  // putting the query camera, in the match camera's frame, within pose_jump_m per row apart (the
  // rows summed over both images) of where the other's pose puts it. A pair with no such
  // neighbour keeps its verdict. Why: along a loop both traversals move on smoothly, so the loop
  // pose changes by decimetres from row to row, while a pair with few inliers can align a
  // repeated pattern metres off inside a true sequence: the office's only false loops, frames 610
  // and 625 against 420 and 425 (15 and 10 inliers, poses 1.4 and 1.5 m off, between neighbours
  // with 46-81 inliers and errors of 0.1-0.2 m). The rotation is not compared: where the two
  // traversals turn at different moments it changes by more than 10 deg per row, and with
  // neighbour_agreement_deg as a bound the office's recall was 0.798 instead of 0.818. Measured
  // at 320x240 (recall at precision 1.0): office 0.702 -> 0.818 (2 false loops -> 0), lobby
  // 0.604 -> 0.595 and at seed 1 0.564 -> 0.558, the 0.1.0 office 0.818 -> 0.810 and lobby
  // 0.617 -> 0.611, twin_corridors 0 false at 320x240 and 640x480; the 640x480 lobby's false
  // loops 10 -> 7. Of the 16 pairs rejected in the office and the two lobbies, 15 had poses
  // 0.4-2.4 m off (the office's 2 false loops and 13 that eval's overlap counts correct). A whole
  // sequence one period off (the 640x480 lobby's pillars) agrees with itself and is not caught.
  // 0 = off.
  int pose_jump_rows = 2;
  double pose_jump_m = 0.5;
  // Last, islands (slam/loop/sequence_islands.h): runs of an accepted sequence's pairs separated
  // by at least island_gap_pairs consecutive pairs that failed the geometry. Every island but the
  // one with the most confirming pairs must pass min_verified_pairs and min_verified_fraction on
  // its own pairs, or its pairs are un-accepted (`unconfirmed_island`). Why: Smith-Waterman
  // bridges gaps, so a streak of repeated structure next to a true revisit joins its sequence:
  // the lobby's lap 2 start against lap 1's (frames 520-625 against 0-45) confirms 3-7 of its
  // pairs at every render, and at render seed 1 (4 spp) its 9 accepted pairs are pillar aliases
  // 3.0-3.6 m off. Measured at 320x240 (recall of accepted loops, precision): lobby 4 spp at seed
  // 1 0.827 at 0.983 -> 0.820 at 1.0, at seed 0 0.855 -> 0.843 (that island's 4 accepted pairs
  // were right there), 1 spp 0.765 -> 0.749; office (4 and 1 spp) and twin_corridors unchanged.
  // Offline over the detector's outputs, gaps of 6 and 8 pairs gave the same recall. 0 = off.
  int island_gap_pairs = 10;
  // Frames wider than this are scaled down to it (area averaging, slam/loop/detector_frames.h)
  // before anything reads them: the detector's thresholds were set at the seed's 320x240.
  // Measured on the renderer's default 640x480 (recall of accepted loops, precision in
  // parentheses), full size -> 320: office 0.781 (0.997) -> 0.880 (1.0), lobby 0.118 (0.811) ->
  // 0.701 (0.978), and the office detector 44 s -> 18 s. The lobby's 10 false loops left are one
  // streak where the second lap runs about 4 m ahead of the first: its evenly spaced pillars
  // align at a pose one spacing off. 0 = full size.
  int max_image_width_px = 320;
  // Worker threads for the per-frame features and the pairs' geometry (0 = all cores). Every
  // frame's and pair's result goes to its own slot and the steps that combine them run in
  // order, so the outputs are the same bits at any thread count.
  int threads = 0;

  void Check() const;
};

// Path "loop.appearance"; null keeps defaults; unknown keys are errors; checked.
SequenceDetectorOptions ReadSequenceDetectorOptions(const nlohmann::json& object, const std::string& source);
nlohmann::json ToJson(const SequenceDetectorOptions& options);

struct AppearanceCandidate {
  int query_frame = 0;  // dataset frame indices, match_frame < query_frame
  int match_frame = 0;
  int sequence = 0;     // index into SequenceDetectorResult::sequences
  double score = 0;     // 1 - p-value of its sequence
  double p_value = 1;
  bool significant = false;  // p-value below the bound
  bool look_alike = false;   // its sequence was rejected as the look-alike of a stronger one
  bool verified = false;
  bool accepted = false;
  int inliers = 0;
  geometry::Rigid3d query_from_match;
  // The loop geometry's verdict ("ok", or the test it failed; empty when it did not run) and
  // its counts, for diagnosis (appearance_candidates.json).
  std::string message;
  int matches = 0;
  int essential_inliers = 0;
  double rms_m = 0;
  double rotation_disagreement_deg = 0;
  double view_overlap = -1;  // the estimate (-1: not computed)
  bool confirms = false;     // verified with the geometry's own counts (confirms its sequence)
  bool stereo_only = false;  // verified by the geometry's stereo fallback
  bool near_neighbour = false;  // verified, then rejected by the near_revisit_s test
  bool corner_pose = false;     // the pose is the corner matcher's (corner_loop_pose.h)
  bool guided = false;          // the pose is from the geometry's guided pairs (LoopGeometryOptions::guided_radius_px)
  bool extension = false;       // past an end of its sequence (SequenceDetectorOptions::extend_pairs)
  bool neighbour_guided = false;  // the pose is from a neighbour's (SequenceDetectorOptions::neighbour_guided_pairs)
  bool triangle = false;        // closed by a third pass (SequenceDetectorOptions::triangle_min_pairs)
  bool pose_jump = false;       // not accepted: its pose jumps from its neighbours' (SequenceDetectorOptions::pose_jump_rows)
  bool unconfirmed_island = false;  // not accepted: an island of its sequence without its own evidence (island_gap_pairs)
};

struct SequenceDetectorResult {
  std::vector<int> frames;          // the dataset frame of each matrix row
  Eigen::MatrixXd similarity;       // raw M
  Eigen::MatrixXd cleaned;          // after band zeroing, common-mode removal and standardisation
  CommonModeResult common_mode;     // (cleaned moved out)
  std::vector<Sequence> sequences;
  std::vector<double> p_values;     // per sequence
  std::vector<bool> look_alike;     // per sequence: rejected by look-alike suppression (after the geometry)
  NullDistribution null;            // the last null (after the step-down rounds)
  int step_down_rounds = 0;         // nulls recomputed without confirmed loops
  std::vector<AppearanceCandidate> candidates;
};

// `matrix` with the cells of the `explained` sequences (and block_radius around them, both
// triangles) set to the median of the cells the search scores: what the matrix would be without
// those loops, for the step-down null (SignificanceOptions::step_down_rounds).
Eigen::MatrixXd MaskExplainedCells(const Eigen::MatrixXd& matrix, const std::vector<std::vector<std::pair<int, int>>>& explained,
                                   const SequenceOptions& sequence);

// The stages after the words: `vectors` (one per frame, in time order) -> result with
// sequences, p-values and candidates (not yet verified: verified = false, accepted = significant).
SequenceDetectorResult DetectSequences(const std::vector<BowVector>& vectors, const std::vector<int>& frames, int num_words,
                                       const SequenceDetectorOptions& options);

// Per sequence: whether look-alike suppression (SequenceDetectorOptions::look_alike_ratio)
// rejects it; `sequences` best first, as FindSequences returns them. Only a significant sequence
// with at least one geometrically verified pair (`verified_pairs`) can suppress another.
std::vector<bool> FindLookAlikes(const std::vector<Sequence>& sequences, const std::vector<double>& p_values,
                                 const std::vector<int>& verified_pairs, const SequenceDetectorOptions& options);

// Per sequence: whether the transitive look-alike test (SequenceDetectorOptions::
// look_alike_transitive_rows) rejects it. A sequence s that `accepted` holds is rejected when a
// stronger accepted sequence r and a look-alike l (look_alike) share query rows q such that r
// takes q to s's query rows and l takes q to s's match rows (each within the tolerance), for at
// least look_alike_overlap of s's pairs, and s is weaker than look_alike_ratio times r: q is at
// s's query place (r) and not at its match place (l), so those two are not one place either.
std::vector<bool> FindTransitiveLookAlikes(const std::vector<Sequence>& sequences, const std::vector<bool>& accepted,
                                           const std::vector<bool>& look_alike, const SequenceDetectorOptions& options);

// The geometry's evidence on one sequence: its pairs that confirm it (verified with the
// geometry's own counts) and the pairs that count as tried (the geometry ran, and the pair is not
// a temporal neighbour rejected by near_revisit_s).
struct SequenceEvidence {
  int confirming_pairs = 0;
  int tried_pairs = 0;
};
SequenceEvidence CountEvidence(const std::vector<AppearanceCandidate*>& tried);
// min_verified_pairs and min_verified_fraction on that evidence.
bool IsConfirmed(const SequenceEvidence& evidence, const SequenceDetectorOptions& options);

// The neighbour test of SequenceDetectorOptions::neighbour_pairs on one sequence's candidates
// (in order along it): a verified stereo-only pair with no agreeing verified neighbour is
// marked not verified (verified, confirms and accepted false, message set).
void CheckStereoOnlyNeighbours(std::vector<AppearanceCandidate*>& sequence, const SequenceDetectorOptions& options);
// The same test for the pairs verified by the corner pose (SequenceDetectorOptions::corner_pose)
// or by the geometry's guided pairs (LoopGeometryOptions::guided_radius_px), against the pairs
// the SIFT geometry verified from its ratio-test matches, over corner_pose_neighbour_pairs positions.
void CheckCornerPoseNeighbours(std::vector<AppearanceCandidate*>& sequence, const SequenceDetectorOptions& options);

// SequenceDetectorOptions::extend_pairs: past each end of every sequence with
// accepted_sequence[s] set (and its end pair accepted), one matrix row at a time, new candidates
// (extension = true) through `verify` (the detector's geometry and tests: it sets verified,
// confirms, corner_pose, message and the pose), appended to result->candidates, accepted when
// verified. The chains of different sequences and directions run in parallel (in the calling
// task arena), so `verify` must be safe to call from several threads at once.
void ExtendAcceptedSequences(const std::vector<bool>& accepted_sequence,
                             const std::function<void(AppearanceCandidate&)>& verify, const SequenceDetectorOptions& options,
                             SequenceDetectorResult* result);

// SequenceDetectorOptions::triangle_min_pairs: each candidate k < verified_pair.size() of a
// sequence s that the geometry ran on (geometry_run), not accepted (accepted_sequence), not a
// look-alike and with at least min_verified_pairs confirming pairs (evidence) gets `triangle`
// set when it confirms and a third pass closes it against the loops accepted so far; a sequence
// with at least triangle_min_pairs such pairs is accepted (accepted_sequence), its candidates
// accepted as the geometry had them (verified_pair[k]).
void AcceptTriangleConfirmed(const std::vector<bool>& verified_pair, const std::vector<SequenceEvidence>& evidence,
                             const std::vector<bool>& geometry_run, const SequenceDetectorOptions& options,
                             std::vector<bool>* accepted_sequence, SequenceDetectorResult* result);

// SequenceDetectorOptions::pose_jump_rows: un-accepts (and flags `pose_jump`) each accepted
// candidate that has accepted neighbours in its sequence (within pose_jump_rows rows of
// result.frames in both images) and agrees with none of them.
void RejectPoseJumps(const SequenceDetectorOptions& options, SequenceDetectorResult* result);

// Where a long run is: `stage` ("words" or "geometry"), items done and the total known so far
// (the geometry's total grows as rounds and extensions add pairs). Called from worker threads,
// one call at a time.
using AppearanceProgress = std::function<void(const char* stage, int done, int total)>;

// The whole detector on a dataset; `frames` empty = every frame_step-th frame. `progress`, when
// set, is told of every frame's words and every pair's geometry.
SequenceDetectorResult DetectAppearanceLoops(const io::Dataset& dataset, const Vocabulary& vocabulary,
                                             const SequenceDetectorOptions& options, std::vector<int> frames = {},
                                             const AppearanceProgress& progress = {});

// Every candidate with its sequence, p-value and the geometry's verdict and counts (what loops.json,
// whose schema eval fixes, has no room for): {"candidates": [...]}.
nlohmann::json CandidateDiagnosticsJson(const SequenceDetectorResult& result);

// {"schema": "loopbench.loops/1", "candidates": [...]} of eval/README.md.
nlohmann::json LoopsJson(const SequenceDetectorResult& result, const std::string& detector_name);

}  // namespace loopbench::loop
