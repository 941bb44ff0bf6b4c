// KLT tracking of the corner matcher (seed 000 §III step 5): corners of image 1 tracked into image
// 2 from a local map's prediction, inside an accepted circle pair and in growth over the rest of
// the image, and the global fundamental-matrix filter over the final correspondences.
#pragma once

#include <opencv2/core.hpp>
#include <vector>

#include "slam/loop/corner_matcher.h"
#include "slam/loop/local_image_map.h"

namespace loopbench::loop {

// A corner of image 1 (index into its corners) and where it was tracked to in image 2.
struct CornerTrack {
  int corner = -1;
  cv::Point2f b;
};

// The patch of image 1 around the centre of `map` (region_radius_px plus the KLT window), and
// image 2 resampled by `map` (eq. (7)'s similarity: centre offset scaled by s2/s1, here optionally
// rotated too; or an affine map, which also follows the foreshortening of a large view change).
// The `corners` (indices into corners_a) are then tracked by KLT from their own position in the
// resampled patch, i.e. from the prediction of the map, and mapped back to image 2. A track is kept
// when it stays within klt_max_shift_px of the prediction, its way back lands within
// klt_max_forward_backward_px and the NCC of its two windows reaches klt_min_ncc.
std::vector<CornerTrack> TrackInsideCircle(const cv::Mat& grey_a, const cv::Mat& grey_b, const LocalImageMap& map,
                                           double region_radius_px, const std::vector<int>& corners,
                                           const std::vector<cv::Point2f>& corners_a, const CornerMatcherOptions& options);

// Growth: step 5 carried on over the whole image (CornerMatcherOptions::grow_rounds). Unmatched
// corners of image 1 (matched_a 0) are binned into cells; each cell takes the local map of its
// nearest matches (from the start of the round, so the order of cells does not matter) and tracks
// its corners by KLT from that prediction; the tracks join result->matches (kGrow).
void GrowMatches(const cv::Mat& grey_a, const cv::Mat& grey_b, const CornerMatcherOptions& options,
                 std::vector<char>* matched_a, CornerMatchResult* result);

// Global consistency: only the correspondences that agree with one fundamental matrix are kept
// (RANSAC; OpenCV seeds its own generator, so the result is deterministic). Fewer than 12, or
// fundamental_max_error_px 0: all are kept.
void FilterByFundamental(const CornerMatcherOptions& options, CornerMatchResult* result);

}  // namespace loopbench::loop
