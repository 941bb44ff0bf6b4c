// A loop pose from seed 000's corner matcher, for the appearance pairs whose SIFT geometry
// (loop_geometry.h) fails: the corner matcher (circles, affine KLT, growth) between the two left
// images, the match frame's matched corners triangulated by the 1-D KLT into its right image,
// and P3P + RANSAC on those 2-D/3-D correspondences give the query camera's pose in the match
// camera.
// Why: under the lobby's 30 deg revisit yaw and on the office's bare walls the SIFT ratio matches
// are too few for the 5-point solution, while the matcher's affine KLT follows the view change
// (Table I). Probe on office_320 / lobby_320: of the failed pairs inside accepted sequences, the
// matcher matched 41 / 49 true ones at >= 90 % correct (8 / 16 revisit frames without any loop),
// but also gave all-wrong match sets on repeated texture, which a pose agrees with too: hence
// the detector accepts such a pose only next to a pair its own geometry verified, and never lets
// it confirm a sequence (SequenceDetectorOptions::corner_pose).
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "slam/features/stereo_matcher.h"
#include "slam/geometry/rigid3.h"
#include "slam/geometry/stereo_rig.h"
#include "slam/loop/corner_matcher_options.h"

namespace loopbench::loop {

// The matcher's own defaults (the affine warp) with KLT on the base level only
// (klt_pyramid_levels 0) and no extra budget for a lone circle pair (as measured). The P3P below
// rejects what the base level adds wrong on repeated texture, and it gains the right tracks that
// the coarse levels of a circle's small patch lose: appearance recall at precision 1.0 (320x240)
// office 0.814 -> 0.818, lobby 0.607 -> 0.617, twin_corridors 0.550 -> 0.557. The standalone
// matcher keeps two levels: with none it matched 14 % more right corners on Table I's pairs, but
// more wrong ones too (table1.py's 60 pairs, seeds 0-2: 84.1 % correct against 91.5 %).
CornerMatcherOptions CornerPoseMatcherDefaults();

struct CornerLoopPoseOptions {
  // Off = the SIFT geometry only.
  bool enabled = true;
  // Depth of the matched corners of the match frame: the odometry's 1-D KLT defaults; corners
  // without a valid disparity are not used.
  features::StereoMatchOptions stereo;
  // Corners nearer / farther than this are not used (m), as the SIFT geometry's depth bounds.
  double min_depth_m = 0.3;
  double max_depth_m = 20.0;
  // The corner matcher: CornerPoseMatcherDefaults(), not read from JSON (loop.corner is the
  // standalone matcher's and the verifier's) except its klt_pyramid_levels (JSON
  // "klt_pyramid_levels").
  CornerMatcherOptions matcher = CornerPoseMatcherDefaults();
  // P3P + RANSAC: inlier threshold (px) and sample stream seed.
  double max_reprojection_px = 2.0;
  std::uint64_t seed = 11;
  // The pose counts when it has at least min_inliers inliers, at least min_inlier_ratio of the
  // correspondences, and an RMS reprojection error of at most max_rms_px over them (the loop
  // verifier's bounds for the same evidence).
  int min_inliers = 20;
  double min_inlier_ratio = 0.5;
  double max_rms_px = 1.5;

  void Check() const;
};

// Path `path` (e.g. "loop.appearance.corner_pose"); null keeps the defaults; unknown keys are
// errors; checked.
CornerLoopPoseOptions ReadCornerLoopPoseOptions(const nlohmann::json& object, const std::string& path,
                                                const std::string& source);
nlohmann::json ToJson(const CornerLoopPoseOptions& options);

struct CornerLoopPose {
  bool success = false;
  std::string message;  // "ok (corner pose)", or the test it failed
  geometry::Rigid3d query_from_match;
  int matches = 0;  // corner matcher correspondences
  int inliers = 0;  // RANSAC inliers
  double inlier_ratio = 0;
  double rms_px = 0;
};

// The query camera's pose in the match camera: the corner matcher between the two left images,
// the matched corners of the match frame triangulated from its right image, P3P + RANSAC.
// `stream` selects the RANSAC samples (deterministic for a given pair).
CornerLoopPose EstimateCornerLoopPose(const cv::Mat& match_left, const cv::Mat& match_right, const cv::Mat& query_left,
                                      const geometry::StereoRig& rig, const CornerLoopPoseOptions& options,
                                      std::uint64_t stream);

}  // namespace loopbench::loop
