// Localization against the keyframe database, seed 000 §II-D: after tracking loss or a kidnap the
// incoming image is compared with every keyframe by a cheap global score (NCC of small, blurred
// thumbnails), the best few are verified with the corner matcher + P3P (LoopVerifier, without a
// prior pose), and the pose with the most inliers wins.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "slam/loop/loop_verifier.h"
#include "slam/odometry/map.h"

namespace loopbench::loop {

struct LocalizeOptions {
  // Width of the thumbnails the cheap score compares (px; the height follows the aspect ratio):
  // small enough that a frame compares with thousands of keyframes in a millisecond, large
  // enough to tell places apart.
  int thumbnail_width_px = 32;
  // This many keyframes with the best thumbnail score are verified.
  int num_candidates = 3;
  // Keyframes scoring below this NCC are not verified (in [-1, 1]; -1 = always verify the best
  // num_candidates: after a kidnap any place may be the right one, and the score only orders).
  double min_thumbnail_ncc = -1.0;
  // A relocalized pose needs this many inliers, whatever the verifier accepts for a loop (0 = the
  // verifier's own min_inliers): voting's loops may be weaker because the pipeline tests them
  // further (view overlap, drift bound, a consistent pair), while a relocalization has no prior
  // and nothing after it.
  int min_inliers = 20;

  // InputError naming the field for a value out of range.
  void Check() const;
};

// Path "loop.localize"; null keeps the defaults; unknown keys are errors; checked.
LocalizeOptions ReadLocalizeOptions(const nlohmann::json& object, const std::string& source);
nlohmann::json ToJson(const LocalizeOptions& options);

struct LocalizeResult {
  bool success = false;
  std::string message;
  int keyframe_index = -1;   // the keyframe whose landmarks gave the pose
  double thumbnail_ncc = 0;  // its cheap score
  VerifyResult verification; // of that keyframe (best by inliers when none passed)
  // Every candidate tried, best thumbnail score first.
  std::vector<int> candidates;
  std::vector<double> candidate_scores;
};

class Localizer {
 public:
  Localizer(LocalizeOptions options, const LoopVerifier* verifier);

  // Thumbnails of keyframes added since the last call are computed here, so call it with the
  // same (growing) map; keyframe images never change. Only keyframes [0, num_keyframes) are
  // candidates (-1 = all): after a tracking loss the keyframes made since belong to the lost
  // segment, whose poses are in the wrong frame.
  LocalizeResult Localize(const cv::Mat& left, const odometry::GlobalMap& map, std::uint64_t stream,
                          int num_keyframes = -1);

  // The thumbnail the cheap score uses: grey, area-resized, zero mean, unit norm (CV_32F).
  cv::Mat Thumbnail(const cv::Mat& image) const;

 private:
  LocalizeOptions options_;
  const LoopVerifier* verifier_;
  std::vector<cv::Mat> thumbnails_;
};

}  // namespace loopbench::loop
