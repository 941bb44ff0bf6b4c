// Options of the loop stage of SlamSystem (JSON path "loop"): when voting, verification and
// relocalization run, plus the options of each of them (loop.vote, loop.verify, loop.corner,
// loop.localize).
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "slam/loop/corner_matcher_options.h"
#include "slam/loop/keyframe_voting.h"
#include "slam/loop/localizer.h"
#include "slam/loop/loop_verifier.h"
#include "slam/loop/sequence_detector.h"
#include "slam/loop/view_overlap.h"

namespace loopbench::pipeline {

// loop::CornerMatcherOptions as the loop verifier uses it by default (see LoopOptions::corner).
loop::CornerMatcherOptions VerifierMatcherDefaults();
// loop::VerifyOptions as the loop stage uses them by default (see LoopOptions::verify).
loop::VerifyOptions LoopVerifyDefaults();

struct LoopOptions {
  // Keyframe voting (seed 000 eq. 8-9) + verification + closing, online. false = odometry only.
  bool vote_enabled = true;
  // Vote (and verify a candidate) every k-th frame. 1: the seed votes at every frame, and the
  // verified loops are what keeps the pose on the old map while a lap is revisited.
  int vote_every_frames = 1;
  // When the voted keyframe (eq. 9's argmax) fails verification or an acceptance test that needs
  // no earlier loop (the drift bound, the view overlap), also verify the keyframes whose views
  // are nearest the current one (nearest_views, then overlap_views): the most votes often go to
  // a big keyframe seen from far off, whose loop pose is the least accurate, while the nearest
  // view is the easiest to match. false = the seed's rule, the argmax only.
  bool verify_nearest_view = true;
  // ... trying up to this many of them, nearest first (position + rotation), until one passes
  // (office 5 laps, recall of revisit frames: 57 % with 1, 70 % with 3) ...
  int nearest_views = 3;
  // ... then up to this many keyframes old enough to be candidates (any votes) with the largest
  // view overlap with the current frame predicted from the odometry's pose (the current frame's
  // grid depth moved into each keyframe, slam/loop/view_overlap.h), at least min_view_overlap
  // (0 = none). The voted keyframe owns the most landmarks in the view, which is often the far,
  // early keyframe that sees the same wall from its other end, and the nearest viewpoints can
  // all be from one pass: on the office run the missed revisit frames had candidates at
  // overlaps of 0.1-0.4 while other keyframes overlapped 0.6-1.0. Office 5 laps, recall of
  // revisit frames at precision 1.0, 4 spp / 1 spp: 70.1 / 73.1 % without, 82.2 / 80.1 % with 8
  // (and 81.5 / 71.3 % with these 8 alone, no nearest viewpoints first).
  int overlap_views = 8;
  // The overlap views are tried also when voting finds no candidate (no old keyframe with
  // min_votes): along bare walls the map holds a handful of landmarks per keyframe, so no
  // keyframe gathers 8 votes, while the view overlap predicted from the odometry's pose is 0.6-0.9
  // (office 5 laps, frames 513-527 of the reversed lap). Their loops pass every test a voted
  // one does. Office 5 laps (render seed 0), recall of revisit frames at precision 1.0: 94.5 %
  // against 94.0 % without. false = no candidate without a vote (the seed's rule).
  bool overlap_views_without_vote = true;
  // A keyframe less than this far in time from one already chosen by overlap is skipped (s;
  // 0 = none): its view is nearly the same, so it would fail for the same reason.
  double overlap_views_separation_s = 0.5;
  // The overlap that ranks them has the occlusion test of view_overlap_occlusion (below). Off:
  // the ranking only orders keyframes to try, and on the office 5 laps (render seed 0) it came
  // out 86.1 % against 88.0 % without (84.8 against 83.2 % with guided_ncc_min_inliers 30).
  bool overlap_views_occlusion = false;
  // A candidate keyframe is verified with the landmarks of this many keyframes on each side of it
  // added (projected into its image, slam/pipeline/keyframe_neighbourhood.h; none newer than
  // the voting's newest candidate). 0 = the keyframe's own landmarks only (the seed's rule). Off,
  // because more landmarks also give chance alignments more to work with: office 5 laps, recall
  // of revisit frames / precision, renders with seed 0 and seed 2: 95.3 % / 1.0 and 93.9 % / 1.0
  // with 0; 95.9 % / 1.0 and 93.5 % / 0.999 with 1; 92.1 % / 0.999 and 94.3 % / 0.999 with 2.
  int verify_neighbour_keyframes = 0;
  // Viewpoint distance = position distance (m) + this many metres per radian of view rotation.
  double view_distance_m_per_rad = 1.0;
  // An accepted loop is closed only when the frame is at least this many frames after the last
  // closing (1 = every accepted loop is closed): every closing re-anchors the whole ring.
  int min_frames_between_closings = 1;
  // A verified loop is accepted only when the correction it asks for fits the drift the odometry
  // can have gathered since the last closing (or since the start): at most
  // max_jump_m + max_jump_per_m * path (m) and max_turn_deg + max_turn_per_m_deg * path (deg),
  // path = distance travelled since then. A wrong or badly conditioned loop pose asks for more.
  // (The verifier's max_position_jump_m / max_rotation_jump_deg stay as absolute caps.)
  double max_jump_m = 0.05;
  double max_jump_per_m = 0.02;   // 2 % of the path: twice the odometry's drift on the office run
  double max_turn_deg = 1.0;
  double max_turn_per_m_deg = 0.5;  // the odometry drifts about 0.3 deg/m
  // Temporal consistency: a verified loop that passed the other acceptance tests is accepted
  // only when such a loop of one of the last consistency_window_frames voting frames agrees with
  // it -- both ask for the same correction (world_from_cam_loop * cam_from_world_odometry) within
  // consistency_m / consistency_deg -- or a closing was made there and this one asks for (almost)
  // none. A look-alike place rarely verifies twice with the same wrong correction; a true revisit
  // does. Every earlier loop that agrees is then accepted too (in loops.json; the closing runs at
  // the later, confirming frame). Any of the recent loops, not only the previous one, and never
  // one that failed the drift bound or the view overlap: on the office's exit leg the loop poses
  // of consecutive frames scatter by 5-15 cm (15-30 inliers, far views), so one loose pose in a
  // row of good ones kept its successor waiting, and a rejected wrong pose did the same. Office
  // 5 laps, recall of revisit frames at precision 1.0: 95.3 % (render seed 0) against 94.5 % with
  // the previous loop only; 93.9 % (seed 2; 92.5 % before both changes); twin_corridors
  // precision 1.0. false = accept every verified loop.
  bool require_consistent_pair = true;
  // A verified loop is accepted only when the two views overlap by at least this much. eval calls
  // a pair a ground-truth loop from an overlap of 0.3 (DESIGN.md); this estimates that overlap from
  // the current frame's stereo depth on eval's 32 x 24 grid and the loop pose
  // (slam/loop/view_overlap.h). Corners shared by a close and a distant, oblique view of one shelf
  // verify a right pose at overlaps of 0.1-0.3: a correct geometry, but not the revisit the
  // dataset calls a loop. Without its occlusion test (view_overlap_occlusion) the estimate ran
  // high, +0.017 on average against eval's (office 5 laps), hence 0.02 above eval's 0.3; with
  // it, +0.003 (p10 -0.025, p90 +0.029 over 1044 verified candidates), but 0.30 lost recall
  // (85.5 % against 88.0 %: a loop accepted earlier changes every later one). 0 = off.
  double min_view_overlap = 0.32;
  // ... and at least this much when the loop pose came from the guided NCC search
  // (loop.verify.guided_ncc): that search looks only near the odometry's projections, and smooth
  // texture correlates somewhere in most windows, so a pose near the prior gathers chance inliers
  // more easily than one from the matcher's prior-free matches. It is there for revisits that
  // come back at another distance with a large overlap (0.5-1.0 on the office's reversed lap and
  // exit leg); on the office 5 laps its two loops at an estimated 0.35 were 0.29 by eval's
  // measure (before the occlusion test; with it, 0.35 here lost recall: 82.6 % against 88.0 %).
  // 0 = the same bound as the others.
  double min_view_overlap_searched = 0.45;
  // ... which also applies to a loop with fewer inliers than this (0 = none): a weak pose is
  // as easily a chance alignment near the prior as one from the guided NCC search (see verify).
  int weak_loop_inliers = 20;
  // The view-overlap estimate's occlusion test (slam/loop/view_overlap.h): the current frame's
  // grid points must not land behind the keyframe's own surface, by the keyframe's stereo depth on
  // the same grid (kept from when it was made). Without it, a view of the next room through a
  // door, or of a wall from behind a shelf, counts as overlapping the keyframe that sees the door
  // or the shelf: the office run's one false loop with the guided NCC search had an estimated
  // overlap of 1.0 where eval measured 0.29. false = no occlusion test (an upper bound).
  bool view_overlap_occlusion = true;
  // A grid point is hidden when it lies farther than the keyframe's surface depth there times
  // (1 + this) plus view_overlap_occlusion_tolerance_m (loop::ViewOverlapOptions).
  double view_overlap_occlusion_tolerance_rel = 0.10;
  double view_overlap_occlusion_tolerance_m = 0.05;
  // The agreement require_consistent_pair asks of two loops' corrections. 8 cm / 1.5 deg, since
  // loops of 12-19 inliers (verify) are accepted: their poses are off by 4.5 cm (median; p90
  // 8.6 cm), so two of them in a row disagreed by more than 5 cm / 1 deg and half the revisit
  // frames then missed were left waiting. Office 5 laps, recall of revisit frames at precision
  // 1.0, renders with seed 0 / seed 2 / 1 spp: 94.0 / 92.5 / 87.8 % against 90.4 / 89.9 / 85.8 %
  // with 5 cm / 1 deg; twin_corridors precision 1.0 with both.
  double consistency_m = 0.08;
  double consistency_deg = 1.5;
  // The loops it may agree with are up to this many voting frames back (1 = the previous one
  // only): a single failed verification in between does not restart the wait. With 5, the
  // office 5 laps (render seed 2) accepted one false loop (precision 0.999; seed 0: 95.6 %).
  int consistency_window_frames = 3;
  // An accepted loop whose correction is below both of these is recorded but not closed: the
  // loop poses scatter by a centimetre or so, and re-anchoring the ring for less only moves the
  // map by that noise.
  double min_closing_m = 0.01;
  double min_closing_deg = 0.2;
  // An accepted loop with fewer inliers than this is recorded but not closed (0 = close every
  // accepted loop): a closing moves the pose onto the loop's, and the drift bound above then
  // starts again from it, so one loop pose off by a degree (guided loops of 20-30 inliers are,
  // at times) makes every right loop after it look like too large a correction. Office 5 laps,
  // recall of revisit frames at precision 1.0, renders with seed 0 (the default) / seed 2 /
  // 1 spp: 88.0 / 84.8 / 82.4 % with 0, 88.2 / 85.4 % with 40, 87.8 / 87.1 / 85.0 % with 60,
  // 85.9 / 85.3 % with 80; with 100 the seed-2 run drifted into one false loop (precision 0.999).
  int min_closing_inliers = 60;
  // Relocalization (seed 000 §II-D) after an abrupt tracking loss (the previous frame had at least
  // odometry.keyframe.min_inliers inliers: a kidnap): the localizer runs every k-th frame until
  // it succeeds (0 = never: the lost segment stays in its own frame). A gradual loss (the local
  // map dwindling on a texture-poor stretch) is not relocalized: the odometry goes on from its last
  // pose, and a relocalization without a prior would invite look-alike places (twin corridors).
  int relocalize_every_frames = 1;

  // Seed 001's appearance detector at the end of the run (slam/pipeline/appearance_pass.h):
  // sequences over the keyframes' left images, their loops verified by the 5-point + stereo
  // geometry, then one pose graph over every keyframe with those loop edges. It needs no pose
  // estimate, so it closes loops that voting cannot after a large drift. false = voting only.
  bool appearance_enabled = false;
  // Its vocabulary file (`loopbench-slam vocab train`; scenes/vocab/default.vocab ships);
  // `run --vocab FILE` sets it. Required when appearance_enabled.
  std::string appearance_vocabulary;
  // Standard deviations of an appearance loop edge in that pose graph: the 5-point + stereo
  // alignment is good to a few centimetres (its 3-D inlier gate is 3 cm + 3 % of the depth),
  // far looser than a P3P loop against the map's own landmarks (closing.loop_sigma_*).
  double appearance_loop_sigma_m = 0.02;
  double appearance_loop_sigma_deg = 0.5;
  // The pass moves the map only when its accepted loops ask for more than their own noise: the
  // median correction over them (the loop pose against the keyframe's pose in the map) must
  // exceed this many appearance_loop_sigma_m in position or appearance_loop_sigma_deg in
  // rotation (0 = always close). Where voting has closed the map already, the loops' median
  // correction is their error (office 5 laps, no injected drift: 4.1 cm / 0.52 deg, p90 13 cm /
  // 2.3 deg), and pulling a good map onto them raised the closed ATE from 0.024 to 0.040 m; after
  // 1 deg/m of drift it is 0.44 m / 16 deg.
  double appearance_min_correction_sigmas = 3.0;
  loop::SequenceDetectorOptions appearance;  // "loop.appearance", as for `loopbench-slam appearance`
  loop::VoteOptions voting;             // "loop.vote"
  // "loop.verify": the verifier's defaults except min_inliers = guided_ncc_min_inliers = 12. A
  // loop with fewer than weak_loop_inliers (20) inliers must then show the larger view overlap of
  // min_view_overlap_searched, and is not closed (min_closing_inliers). The revisits along bare
  // walls (the office's reversed lap) share 20-45 corners with their keyframe and verify with
  // 12-19 inliers. Office 5 laps, recall of revisit frames at precision 1.0, renders with seed 0 /
  // seed 2 / 1 spp: 90.4 / 89.9 / 85.8 % against 87.8 / 87.1 / 85.0 % with 20; with 12 and no
  // overlap bound for weak loops, seed 0 accepted one false loop (precision 0.999).
  // Relocalization keeps its own bound (loop.localize.min_inliers 20).
  loop::VerifyOptions verify = LoopVerifyDefaults();
  // "loop.corner": the matcher's defaults except corroborate_circles = false, klt_warp =
  // "similarity" and klt_max_forward_backward_px = 0.5. Here P3P in RANSAC against the
  // keyframe's 3-D landmarks checks every correspondence, a test that planar groups cannot fool,
  // and dropping uncorroborated circle pairs only cost correct loops (office 5 laps: voting recall
  // 44.1 % without, 41.9 % with). The affine warp, which gains the matcher its Table I
  // correspondences at large yaw, accepted one false loop on the office 5 laps here (with
  // forward-backward 0.5: precision 0.9991, so recall at full precision 38.3 % instead of 95.3 %).
  loop::CornerMatcherOptions corner = VerifierMatcherDefaults();
  loop::LocalizeOptions localize;       // "loop.localize"

  void Check() const;
  // The view-overlap estimate's options with the occlusion tolerances above.
  loop::ViewOverlapOptions ViewOverlap() const;
};

// Path "loop" (the object, not the whole config); null keeps the defaults; unknown keys are
// errors; checked. The flags above sit in "loop" beside the stage objects:
// {"vote_enabled": true, "vote": {...}, "verify": {...}, ...}.
LoopOptions ReadLoopOptions(const nlohmann::json& object, const std::string& source);
nlohmann::json ToJson(const LoopOptions& options);

}  // namespace loopbench::pipeline
