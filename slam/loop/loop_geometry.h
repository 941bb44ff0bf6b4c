// Loop closure geometry of seed 001 ("Better solution: projective model - essential matrix, 5
// point algorithm with RANSAC; use lasers to remove scale ambiguity and fine-tune with iterative
// scan matching; quality of the final scan match is another quality check"). Our rig has no
// laser: the stereo depth of the matched points takes its place, both for the metric scale and
// for the 3-D alignment that refines the pose.
#pragma once

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "slam/features/stereo_matcher.h"
#include "slam/geometry/pinhole_camera.h"
#include "slam/geometry/rigid3.h"
#include "slam/geometry/stereo_rig.h"
#include "slam/loop/bow_features.h"

namespace loopbench::loop {

struct LoopGeometryOptions {
  // Lowe's ratio for the SIFT matches between the two left images.
  double ratio = 0.8;
  // 5-point RANSAC: inlier distance to the epipolar line (px) and confidence.
  double ransac_threshold_px = 1.0;
  double ransac_confidence = 0.999;
  // Fewer essential-matrix inliers than this: no geometry.
  int min_essential_inliers = 15;
  // Stereo points closer / farther than this are not used for scale or alignment (m); far points
  // have large depth error (it grows with Z^2).
  double min_depth_m = 0.3;
  double max_depth_m = 20.0;
  // 3-D alignment: a pair is an inlier when |p_query - T p_match| <= inlier_base_m + inlier_per_m * Z.
  // 0.06 per m (was 0.03): the exit leg's and the lobby's revisits match walls 5-8 m away, whose
  // stereo depth alone is off by decimetres. Measured at 320x240 (recall of accepted loops):
  // office 0.698 -> 0.707 (1 spp) and 0.769 -> 0.773 (4 spp), lobby 0.520 -> 0.536,
  // twin_corridors still no false loop; at 4 spp it needed the neighbour test's margin
  // (SequenceDetectorOptions::near_min_displacement_m 2.5). A term in Z^2 (the stereo error
  // model) instead was worse: the lobby's inliers then fail max_rms_m (recall 0.30).
  double inlier_base_m = 0.03;
  double inlier_per_m = 0.06;
  // Re-fits of the 3-D alignment on its inliers.
  int alignment_iterations = 5;
  // Where the 5-point geometry fails, the stereo points alone are tried: a 3-point RANSAC with
  // this many hypotheses over every match with stereo depth in both images (0 = off, the seed's
  // geometry only), refined like the 5-point pose, with the same counts and RMS test, and with
  // the pose's own epipolar support (matches within ransac_threshold_px of its epipolar lines,
  // at least min_essential_inliers) in place of the essential matrix's inliers and rotation.
  // Why: the reversed lap's bare walls are nearly planar, where the 5-point solution is
  // degenerate: on office_320 (1 spp) 62 significant pairs with 18-69 essential inliers had 0-2
  // aligned ones from the essential matrix's pose, and 14-20 from a 3-point start, whose
  // rotation was 40-60 deg from the essential matrix's. Deterministic: a fixed-seed generator.
  // Measured at 320x240, 1 spp (recall of accepted loops, precision 1.0 unless said): office
  // 0.707 -> 0.715 (at 4 spp 0.773 -> 0.826), lobby 0.536 -> 0.567, twin_corridors (10 Hz) 0
  // false, twin ablation (2 Hz) 221 -> 245 accepted, 0 false; without the
  // uniqueness test below (or at a rival ratio of 0.5) office 0.760 but lobby 0.573 at
  // precision 0.994-0.997 (poses 3-5 m off on the lobby's repeated walls).
  int stereo_fallback_hypotheses = 200;
  // The fallback's pose must be unique: a hypothesis whose camera is more than
  // stereo_fallback_distinct_m from it with more than stereo_fallback_max_rival_ratio times its
  // inliers of its own (points the fallback's pose does not explain) rejects it. Why: a
  // repeated pattern aligns at several poses, while a pose a metre off the right one still
  // aligns the far points (the tolerance grows with depth), so shared inliers say nothing.
  double stereo_fallback_distinct_m = 1.0;
  double stereo_fallback_max_rival_ratio = 0.25;
  // Quality check of the final alignment: enough 3-D inliers, a small RMS residual, and a
  // refined rotation that agrees with the essential matrix's. 0.2 m and 15 deg (were 0.1 m and
  // 10 deg): the lobby's revisits see walls 5-15 m away, whose stereo depth error alone is
  // decimetres, and 42 of its true significant pairs failed the RMS test, 30 the rotation test;
  // with both loosened lobby's recall of accepted loops rose 0.377 -> 0.439 (office 0.640 -> 0.645),
  // and the view-overlap test of the sequence detector (min_view_overlap) rejects the
  // geometrically right pairs that are not revisits.
  int min_aligned_inliers = 12;
  double max_rms_m = 0.2;
  // The essential matrix's rotation is the less reliable of the two: revisits 0.1-0.3 m apart
  // at 2-4 m depth are a short baseline, where the 5-point solution blurs R with t. At 5 deg,
  // 41 of the 238 true office_320 candidates failed here although their 3-D alignment was good
  // (median error 1.3 deg, 8 cm against ground truth); at 10 deg the office recall of accepted
  // loops rises 0.43 -> 0.49 and lobby's 0.16 -> 0.19, while the two badly aligned twin_corridors
  // pairs this test exists for (17 deg apart, 14-18 deg off ground truth) are still rejected, at
  // 15 deg too (above).
  double max_rotation_disagreement_deg = 15.0;
  // Guided matching (slam/loop/guided_loop_matches.h) where the ratio-test matches fail: a pose
  // hypothesis from the same geometry with relaxed counts (guided_min_hypothesis_inliers
  // essential inliers, 3 aligned points, no RMS or rotation test) predicts where each match
  // feature with depth lands in the query image; the nearest query feature in descriptor space
  // within guided_radius_px is its partner when below guided_ratio times the second nearest
  // there (guided_max_distance when alone; OpenCV's SIFT descriptors have norm 512), and the
  // geometry runs again, with every count and test as above, on those pairs. 0 = off. The
  // sequence detector lets such a pair neither confirm its sequence nor count without a
  // neighbour that the ratio-test geometry verified (SequenceDetectorOptions::corner_pose_neighbour_pairs).
  // Measured with the appearance detector (precision 1.0 unless said), off -> 10 px: office
  // 320x240 0.798 -> 0.814, lobby 0.607 -> 0.607, twin_corridors 0.546 -> 0.550 with no false
  // loop, office 640x480 0.777 -> 0.781 (precision 0.997 both); at 6 and 16 px the office gains
  // less (0.802) and the lobby accepts one pair of eval overlap 0.26, just under the 0.3 of a loop.
  double guided_radius_px = 10;
  double guided_ratio = 0.9;
  double guided_max_distance = 250;
  int guided_min_hypothesis_inliers = 6;
  // Features per image for the geometry (0 = all).
  BowFeatureOptions features = {1000, 0.03};
  // How the right image is matched for depth (seed 000's 1-D KLT by default).
  features::StereoMatchOptions stereo;

  void Check() const;
};

// A stereo depth the geometry uses: finite and within [min_depth_m, max_depth_m].
bool UsableDepth(double z_m, const LoopGeometryOptions& options);

// Path "loop.appearance.geometry"; null keeps defaults; unknown keys are errors; checked.
LoopGeometryOptions ReadLoopGeometryOptions(const nlohmann::json& object, const std::string& path, const std::string& source);
nlohmann::json ToJson(const LoopGeometryOptions& options);

// SIFT features of a left image with the stereo depth of each (NaN where the right image gave none).
struct StereoFeatures {
  SiftFeatures sift;
  std::vector<double> depth_m;
};
StereoFeatures ExtractStereoFeatures(const cv::Mat& left, const cv::Mat& right, const geometry::StereoRig& rig,
                                     const LoopGeometryOptions& options);

struct LoopGeometryResult {
  bool success = false;
  std::string message;
  // Maps points of the matched (earlier) left camera into the query left camera.
  geometry::Rigid3d query_from_match;
  int matches = 0;
  int essential_inliers = 0;
  int aligned_inliers = 0;
  double scale_m = 0;                    // |t| from the stereo scale of the essential matrix's unit t
  double rms_m = 0;                      // RMS 3-D residual of the final alignment's inliers
  double rotation_disagreement_deg = 0;  // essential vs refined rotation
  bool stereo_only = false;              // the pose is the stereo fallback's (stereo_fallback_hypotheses)
  bool guided = false;                   // from the guided pairs (guided_radius_px), not the ratio test's
};

// The core, on given correspondences (the 5-point geometry, then the stereo fallback where it
// fails and the option is on): pixel k of the match image with depth match_depth_m[k]
// (NaN = unknown) corresponds to pixel k of the query image.
LoopGeometryResult EstimateLoopGeometry(const geometry::PinholeCamera& camera, const std::vector<cv::Point2f>& match_px,
                                        const std::vector<double>& match_depth_m, const std::vector<cv::Point2f>& query_px,
                                        const std::vector<double>& query_depth_m, const LoopGeometryOptions& options);

// The stereo-only geometry (LoopGeometryOptions::stereo_fallback_hypotheses) on given correspondences;
// essential_inliers is the pose's epipolar support, rotation_disagreement_deg 0.
LoopGeometryResult EstimateStereoLoopGeometry(const geometry::PinholeCamera& camera, const std::vector<cv::Point2f>& match_px,
                                              const std::vector<double>& match_depth_m, const std::vector<cv::Point2f>& query_px,
                                              const std::vector<double>& query_depth_m, const LoopGeometryOptions& options);

// Matches the two feature sets (2-NN ratio test) and runs the core; where it fails and
// options.guided_radius_px > 0, again on the guided pairs of its own relaxed pose (see the option).
LoopGeometryResult EstimateLoopGeometry(const geometry::PinholeCamera& camera, const StereoFeatures& match,
                                        const StereoFeatures& query, const LoopGeometryOptions& options);

// The core on the guided pairs (slam/loop/guided_loop_matches.h) of a pose hypothesis from
// elsewhere (a neighbouring pair's loop pose carried over by each traversal's own motion, say);
// every count and test as the core's. guided = true.
LoopGeometryResult EstimateGuidedLoopGeometry(const geometry::PinholeCamera& camera, const StereoFeatures& match,
                                              const StereoFeatures& query, const geometry::Rigid3d& hypothesis_query_from_match,
                                              const LoopGeometryOptions& options);

}  // namespace loopbench::loop
