// Geometric verification of a loop candidate, seed 000 §IV: the current left image is matched
// against the candidate keyframe's image with the corner matcher of §III; matched keyframe corners
// that are landmarks give 2-D/3-D correspondences; P3P inside RANSAC gives the pose (R_b, t_b) of
// the current camera in the map. The loop is accepted only with enough inliers, a small residual
// and, when a prior pose (R_f, t_f) from the odometry is given, a correction within bounds.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "slam/geometry/pinhole_camera.h"
#include "slam/geometry/rigid3.h"
#include "slam/loop/corner_matcher.h"
#include "slam/loop/guided_ncc.h"
#include "slam/loop/match_types.h"
#include "slam/odometry/map.h"
#include "slam/odometry/pose_ransac.h"

namespace loopbench::loop {

struct VerifyOptions {
  // The matcher takes the keyframe's landmark pixels as the keyframe image's corners, so every
  // match is a 2-D/3-D correspondence. false = the seed's literal order: the matcher detects its
  // own Harris corners and a match counts when its keyframe corner lies within
  // max_corner_distance_px of a landmark (most land elsewhere: tracked landmarks sit at KLT
  // positions, not at Harris maxima of the keyframe).
  bool match_landmark_pixels = true;
  // A matched keyframe corner stands for the keyframe's landmark within this distance of it (px):
  // the matcher detects its own Harris corners, which coincide with the keyframe's up to the
  // tracker's sub-pixel offsets.
  double max_corner_distance_px = 1.5;
  // P3P + RANSAC (odometry::PoseRansacOptions): inlier threshold (px), minimal solver, seed.
  double max_reprojection_px = 2.0;
  std::string minimal_solver = "ap3p";
  int max_iterations = 1000;
  std::uint64_t seed = 7;
  // Accept only with at least this many inliers ...
  int min_inliers = 20;
  // ... that are at least this fraction of the correspondences ...
  double min_inlier_ratio = 0.4;
  // ... whose RMS reprojection error is at most this (px).
  double max_rms_px = 1.5;
  // Consistency with the odometry's pose (R_f, t_f), when one is given: the correction may move
  // the camera by at most this much (m; 0 = no bound) ... Voting needs a pose good enough for the
  // projections to land, so a true loop never needs a large jump, while a look-alike place that
  // agrees with itself (a repeated desk, a twin corridor) does: 1 m is 2 % of the 50 m office run.
  double max_position_jump_m = 1.0;
  // ... and turn it by at most this much (deg; 0 = no bound).
  double max_rotation_jump_deg = 15;

  // Guided stage (not in the seed): after the corner matcher, every landmark of the keyframe is
  // projected into the current image with a pose -- the matcher's loop pose when it found one,
  // else the odometry's prior -- and tracked there by pyramidal KLT from its keyframe pixel,
  // started at the projection; the pose is then estimated again from these correspondences and
  // kept when it has more inliers. The corner matcher needs distinctive corners on both sides of
  // a wide baseline; with a pose to predict from, each landmark only has to be found near where
  // it should be, which works on repetitive bricks and bare walls too.
  bool guided_klt = true;
  // KLT window (px, odd) and pyramid levels of the guided stage.
  int guided_window_px = 21;
  int guided_pyramid_levels = 3;
  // A track may end at most this far from its projection (px): the pose it was predicted from
  // is good to a few pixels, so a far track is a wrong one.
  double guided_max_offset_px = 25;
  // Forward-backward check of each guided track (px).
  double guided_max_forward_backward_px = 1.0;

  // Scale-compensated guided search (guided_ncc.h), when neither the corner matcher nor the
  // guided KLT verified: each landmark's keyframe patch, resampled by its predicted scale
  // change, is searched by NCC around its projection from the same pose. Guided KLT follows a
  // translation-only window and loses landmarks seen from much nearer or farther; this does not,
  // so it verifies the revisits that come back at another distance. false = off.
  bool guided_ncc = true;
  GuidedNccOptions guided_ncc_options;  // keys guided_ncc_window_px, _search_px, _min_score, _max_scale
  // Its pose needs this many inliers (min_inliers if that is more): the search looks only near
  // the prior's projections, and smooth texture correlates somewhere in most windows, so a pose
  // near the prior gathers chance inliers more easily than one from the matcher's prior-free
  // matches. 20, the same as min_inliers, since the view overlap's occlusion test (pipeline
  // LoopOptions::view_overlap_occlusion) rejects the one false loop it gave on the office 5 laps
  // (22 inliers, constrained closing, a view into the next room through a door): recall of
  // revisit frames at precision 1.0 88.0 % (render seed 0, the default) and 84.8 % (seed 2),
  // against 83.2 / 82.7 % with 30 (loop.min_closing_inliers 0 in all four). Without that test,
  // keep 30. The loop stage sets 12 for both bounds (pipeline::LoopVerifyDefaults) and asks
  // its weak loops for a larger view overlap instead.
  int guided_ncc_min_inliers = 20;

  // InputError naming the field for a value out of range.
  void Check() const;
  odometry::PoseRansacOptions PoseOptions() const;
};

// Path "loop.verify"; null keeps the defaults; unknown keys are errors; checked.
// `defaults` for the keys the object does not set (the loop stage has its own, see
// pipeline::LoopVerifyDefaults).
VerifyOptions ReadVerifyOptions(const nlohmann::json& object, const std::string& source,
                                const VerifyOptions& defaults = VerifyOptions{});
nlohmann::json ToJson(const VerifyOptions& options);

struct VerifyResult {
  bool success = false;       // accepted
  std::string message;        // why not
  int keyframe_index = -1;
  int num_matches = 0;          // corner matcher correspondences
  int num_correspondences = 0;  // of them, keyframe corners that are landmarks (2-D/3-D pairs)
  int num_inliers = 0;          // RANSAC inliers
  bool guided = false;          // the pose came from a guided stage (KLT or the NCC search)
  bool searched = false;        // ... from the guided NCC search (guided_ncc.h)
  double inlier_ratio = 0;
  double rms_px = 0;
  geometry::Rigid3d world_from_cam;  // (R_b, t_b) as a pose, valid when RANSAC found consensus
  double position_jump_m = 0;        // |t_b - t_f| when a prior was given
  double rotation_jump_deg = 0;      // angle of R_f^-1 R_b when a prior was given
  // The inliers: landmark ids and their pixels in the current image (to be tracked onwards, §II-D).
  std::vector<std::int64_t> inlier_landmark_ids;
  std::vector<cv::Point2f> inlier_pixels_px;
};

class LoopVerifier {
 public:
  // Checks both options structs.
  LoopVerifier(VerifyOptions options, CornerMatcherOptions matcher_options, const geometry::PinholeCamera& camera);

  // Matches `current_left` against `keyframe.left` and estimates the pose from the keyframe's
  // landmarks (looked up in `map` by id). `stream` selects the RANSAC samples (e.g. the frame index).
  VerifyResult Verify(const cv::Mat& current_left, const odometry::Keyframe& keyframe, const odometry::GlobalMap& map,
                      const std::optional<geometry::Rigid3d>& world_from_cam_prior, std::uint64_t stream) const;

  // The second half of Verify, from given correspondences (`match.a` in the keyframe image,
  // `match.b` in the current image).
  VerifyResult VerifyMatches(const std::vector<PointMatch>& matches, const odometry::Keyframe& keyframe,
                             const odometry::GlobalMap& map,
                             const std::optional<geometry::Rigid3d>& world_from_cam_prior, std::uint64_t stream) const;

  const VerifyOptions& options() const { return options_; }

 private:
  // The guided stage's correspondences (`a` the keyframe pixel of a landmark, `b` its track).
  std::vector<PointMatch> GuidedMatches(const cv::Mat& current_left, const odometry::Keyframe& keyframe,
                                        const odometry::GlobalMap& map, const geometry::Rigid3d& world_from_cam) const;

  VerifyOptions options_;
  CornerMatcher matcher_;
  geometry::PinholeCamera camera_;
};

// The landmark with this id, or nullptr. O(1) when ids equal positions (as the odometry makes
// them), else a binary search over ids in ascending order, else a scan.
const odometry::Landmark* FindLandmark(const odometry::GlobalMap& map, std::int64_t id);

}  // namespace loopbench::loop
