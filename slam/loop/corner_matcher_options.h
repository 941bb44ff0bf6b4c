// Options of the corner matcher of seed 000 §III (JSON path "loop.corner").
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>

#include "slam/features/harris.h"

namespace loopbench::loop {

// features::HarrisOptions with max_corners 1000, quality_level 0.001, min_distance_px 4.
features::HarrisOptions MatcherHarrisDefaults();

struct CornerMatcherOptions {
  // Corners of both images (JSON "harris", see features::HarrisOptions). The matcher's own
  // defaults (MatcherHarrisDefaults) keep weaker and closer corners than the odometry's: every
  // corner is a candidate for KLT growth, and more corners mean more correspondences.
  features::HarrisOptions harris = MatcherHarrisDefaults();

  // Step 1. Side of the NCC window (px, odd): "as small as possible" against perspective
  // distortion, corners guarantee enough texture (seed 000 §III).
  int ncc_window_px = 7;
  // Lowest NCC accepted for an initial match; low on purpose, the circle tests reject the rest.
  double ncc_min_score = 0.5;
  // Candidates per corner for forming triples: mutual top-k of the NCC matrix (1 = the paper's
  // winner-take-all). Under a view change the true partner is often not the NCC winner.
  int ncc_candidates = 3;

  // Step 2. A triple draws its first match uniformly among the candidates and its second among
  // the candidates whose corner in image 1 lies within this distance of the first (px; 0 = the
  // whole image); its third is the first of those neighbours, from a drawn start, that passes
  // the radius, scale and angle tests with the other two (the paper draws all three at random).
  // Nearby triples span small circles, whose similarity model holds and which are inliers
  // together more often; searching the third makes a consistent triple need two right matches
  // by chance instead of three (Table I: 11 of 20 pairs matched instead of 9).
  double triple_neighbourhood_px = 60;
  // Circles with a radius outside [min_radius_px, max_radius_px] (in either image) are skipped:
  // tiny ones carry no texture for a descriptor, huge ones (nearly collinear points) no locality.
  double min_radius_px = 8;
  double max_radius_px = 80;
  // The two radii must agree within this ratio (the scale change between the views).
  double max_scale_ratio = 2.5;

  // Step 3, eq. (6): reject the triple when any subtended angle differs by this much (deg).
  double theta_deg = 8;

  // Step 4. Orientation of the circle descriptor: "x1" (direction from the centre to the first
  // corner of the triple) or "sift" (SIFT's dominant gradient orientation).
  std::string orientation = "x1";
  // Radius of the circle on the canonical patch the descriptor is computed from (px): the fixed
  // size of the paper's lower-resolution image.
  int descriptor_radius_px = 12;
  // Half-width of the descriptor window as a multiple of the circle's radius.
  double descriptor_support_scale = 1.0;
  // A circle pair is accepted when the Euclidean distance of the unit-norm descriptors is below
  // this. 0.40 since the third match of a triple is searched (step 2): more triples reach this
  // test, wrong ones among them, and at 0.45 Table I's accuracy fell from 98.9 % to 95.5 %.
  double descriptor_max_distance = 0.40;

  // Corroboration (beyond the paper, slam/loop/circle_corroboration.h): with two or more
  // accepted circle pairs, each pair's similarity predicts where the others' centres land in
  // image 2; two pairs agree when that misses by at most circle_agreement_px +
  // circle_agreement_fraction x their distance in image 1 (a similarity is only local under
  // perspective). The pair whose agreeing set made the most matches is kept with that set; the
  // rest are dropped with their matches, their corners left to growth. Repeated structure (book
  // spines on shelves) otherwise yields circle pairs one period off that every other test passes,
  // and a fundamental matrix fits their tracks together with the true ones (two planar groups
  // always share one).
  bool corroborate_circles = true;
  double circle_agreement_px = 3;
  double circle_agreement_fraction = 0.1;

  // Step 6. Number of random triples drawn before stopping (also stops when fewer than 3
  // candidates remain).
  int max_trials = 3000;
  // At most this many descriptor pairs are computed (with KLT inside accepted circles, the costly
  // part of a trial). Since the third match is searched, most trials that get this far have a
  // consistent triple, and 20 match as many Table I pairs as 150 did at a fifth of the time.
  int max_descriptor_pairs = 20;
  // When that budget is spent with exactly one circle pair accepted, this many more are allowed
  // while it stays the only one. A lone pair is where the matcher's wrong results are: one period
  // off on a brick wall or a book shelf, its tracks and their growth agree with each other and
  // the fundamental matrix keeps them (table1.py, 60 pairs, seed 1: 304 wrong matches against 730
  // right from lone pairs, 88 against 2130 where two or more were accepted). A second pair lets
  // corroboration choose. With 20, over the 60 pairs at seeds 0-2: 85.1-95.6 % correct ->
  // 85.1-98.6 % (2799 -> 2891 correct at seed 0); Table I at seed 0: 671 -> 667 correct (98.10 ->
  // 98.09 %); time 0.194 -> 0.204 of SIFT's.
  int single_circle_extra_descriptor_pairs = 20;
  // Stop drawing triples after this many accepted circles: growth (below) covers the rest.
  int max_circles = 6;

  // Step 5. Corners of image 1 within this multiple of the circle's radius are tracked.
  double klt_region_scale = 1.5;
  // KLT window side (px, odd), pyramid levels above the base, iterations and step tolerance.
  int klt_window_px = 11;
  int klt_pyramid_levels = 2;
  int klt_max_iterations = 30;
  double klt_epsilon_px = 0.01;
  // Rotate the prediction of eq. (7) by the triple's mean rotation about the centres (eq. (7)
  // itself has scale and translation only).
  bool klt_predict_rotation = true;
  // The map image 2 is resampled by before KLT, inside accepted circles and in growth:
  // "similarity" (eq. (7), rotated as above) or "affine" (inside a circle pair the affine map
  // through its triple exactly; in growth the least-squares affine map of the cell's nearest
  // matches when there are at least 4), which also follows the foreshortening of a large yaw
  // change. An affine map that is implausible (reflection, a singular value outside
  // [1 / max_scale_ratio, max_scale_ratio], or singular values further apart than
  // max_affine_anisotropy) or misses its matches by more than grow_max_residual_px falls back to
  // the similarity. Table I (20 pairs, 320x240), with klt_max_forward_backward_px 0.3: 671 correct
  // matches at 2 px (98.10 %), more than SIFT on 12 pairs, against 468 (98.53 %) and 11 with the
  // similarity; over all 79 pairs of table1.py (its view-change pairs too) 4291 correct (97.08 %)
  // against 3857 (97.42 %). The loop verifier keeps the similarity (VerifierMatcherDefaults).
  std::string klt_warp = "affine";
  double max_affine_anisotropy = 2.5;
  // A track is kept when tracking it back lands within this distance of the start (px) ...
  // 0.3: Table I at 0.5 gave 696 correct matches at 97.89 % with the affine warp, and over all
  // 79 pairs 95.06 %: the affine map lets a circle pair one period off on repeated structure
  // (book spines) carry its KLT tracks, which then agree with each other but not their way back.
  double klt_max_forward_backward_px = 0.3;
  // ... and the NCC of the ncc_window_px windows at both ends (image 2 resampled by the circle
  // pair's similarity) is at least this.
  double klt_min_ncc = 0.8;
  // A track may move at most this far from its prediction (px, in image 2).
  double klt_max_shift_px = 6;

  // Growth (step 5 carried on over the image): the unmatched corners of image 1 are binned into
  // cells of grow_cell_px; a cell with at least 3 matches within grow_radius_px of its centre
  // gets the least-squares similarity of its (up to 8) nearest matches, and its corners are
  // tracked by KLT from that prediction (same checks as above). Repeated for grow_rounds rounds
  // or until nothing is added (0 = off, the paper's matcher).
  int grow_rounds = 4;
  int grow_cell_px = 32;
  double grow_radius_px = 48;
  // The similarity is used only when it fits its matches to this RMS residual (px).
  double grow_max_residual_px = 1.5;

  // Global consistency: a fundamental matrix by RANSAC over all final correspondences (at least
  // 12) with this Sampson distance threshold (px); the rest are dropped (0 = off).
  double fundamental_max_error_px = 1.0;
  // Its RANSAC iterations at most. 200 draw an all-inlier 7-point sample with 99.6 % confidence
  // at a 60 % inlier share (the matcher's sets are mostly 85-100 % right, where RANSAC's adaptive
  // count stops far earlier); OpenCV's 1000 were spent in full on the sets without a consensus,
  // which the matcher then fails. Measured on table1.py's 20 and 60 pairs: the same matches as
  // with 1000, the filter stage 0.54-0.73 -> 0.28-0.35 ms per pair (match-bench, alternating runs).
  int fundamental_max_iterations = 200;

  // A result with fewer final correspondences than this is reported as a failure without matches:
  // below 12 the fundamental-matrix filter cannot run, so nothing has checked them globally, and
  // a handful of tracks from one circle pair is where most wrong matches were (0 = keep all).
  int min_matches = 12;

  // Independent searches (steps 2-6, growth and the fundamental-matrix filter, each with its own
  // draws; the corners and NCC candidates are shared): the one with the most final correspondences
  // is kept. A search whose circle pairs all sit one period off on repeated texture (brick walls,
  // book spines, floor tiles) grows a consistent set that no later test rejects; the true
  // alignment, where a search finds it, matches the rest of the scene too and grows larger.
  // Measured with table1.py at 320x240 (matcher seeds 0-4 on its 20 pairs, 0-2 on its 60):
  // 3 searches give 692-726 correct matches at 2 px on the 20 pairs against 593-679 with one,
  // 97.6-99.0 % of all against 98.1-99.0 %, more than SIFT's on 11-13 pairs against 10-13, at
  // 0.43x SIFT's time against 0.19x (match-bench); 2 searches on the 60 pairs 2696-2979 correct
  // against 2197-2891, 87.8-94.6 % against 85.1-98.6 %: on a brick wall an alias one period off
  // often grows as large as the truth. Hence the default of 1, the paper's single search.
  int hypotheses = 1;
  // Seed of the triple draws (counter-based hashing of (seed, trial, draw)).
  std::uint64_t seed = 0;

  // InputError naming the field for a value out of range.
  void Check() const;
};

// Reads the object at "loop.corner" (null keeps the defaults; unknown keys are errors) and checks it.
CornerMatcherOptions ReadCornerMatcherOptions(const nlohmann::json& object, const std::string& source);
// The same over other defaults (`base` for every absent key).
CornerMatcherOptions ReadCornerMatcherOptions(const nlohmann::json& object, const std::string& source,
                                              const CornerMatcherOptions& base);
nlohmann::json ToJson(const CornerMatcherOptions& options);

}  // namespace loopbench::loop
