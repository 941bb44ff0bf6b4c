// Robust corner matching under view change, seed 000 §III: Harris corners, NCC initial matches
// (winner-take-all), circles through random triples of them (eq. 4-5), the angle test (eq. 6), a
// SIFT descriptor of each circle, and KLT tracking of the corners inside accepted circle pairs
// from the prediction of eq. (7).
#pragma once

#include <cstdint>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "slam/loop/circle.h"
#include "slam/loop/corner_matcher_options.h"
#include "slam/loop/match_types.h"
#include "slam/loop/ncc_matrix.h"

namespace loopbench::loop {

struct CirclePair {
  Circle a;
  Circle b;
  // Indices into CornerMatchResult::initial_matches of x1, x2, x3.
  int triple[3] = {-1, -1, -1};
  double descriptor_distance = 0;
  // Mean rotation of the triple about the circle centres (rad): with the radii's ratio and the
  // centres, the similarity that takes circle a onto circle b.
  double rotation_rad = 0;
  // Correspondences this circle pair added to `matches`.
  int num_matches = 0;
};

// Wall time of each stage of one Match call (s), for benchmarks: where the time goes.
struct CornerMatchTimings {
  double corners_s = 0;   // grey conversion and Harris on both images
  double ncc_s = 0;       // patches, NCC matrix, mutual top-k
  double circles_s = 0;   // triples, angle test, descriptors, KLT inside accepted circles
  double grow_s = 0;      // growth over the image
  double filter_s = 0;    // fundamental-matrix filter
  CornerMatchTimings& operator+=(const CornerMatchTimings& other) {
    corners_s += other.corners_s;
    ncc_s += other.ncc_s;
    circles_s += other.circles_s;
    grow_s += other.grow_s;
    filter_s += other.filter_s;
    return *this;
  }
};

struct CornerMatchResult {
  // True when at least one circle pair was accepted and at least min_matches correspondences
  // remain; `message` says why not otherwise (and `matches` is then empty).
  bool success = false;
  std::string message;
  std::vector<cv::Point2f> corners_a;
  std::vector<cv::Point2f> corners_b;
  // Step 1: mutual top-k NCC candidates (indices into corners_a / corners_b; k = ncc_candidates,
  // 1 = the paper's mutual best).
  std::vector<IndexMatch> initial_matches;
  // The final correspondences: corners of accepted triples (kCircle), KLT tracks inside accepted
  // circles (kKlt) and grown tracks (kGrow), each corner of image 1 at most once, at the KLT
  // position in image 2, after the fundamental-matrix filter.
  std::vector<PointMatch> matches;
  std::vector<CirclePair> circles;
  int trials = 0;
  int angle_tests_passed = 0;
  int descriptor_pairs = 0;
  // Accepted circle pairs dropped because no other circle agreed with them (their matches too).
  int uncorroborated_circles = 0;
  // Correspondences added by growth and removed by the fundamental-matrix filter.
  int grown = 0;
  int fundamental_rejected = 0;
  // Which of the independent searches (CornerMatcherOptions::hypotheses) this result is, from 0;
  // the counts above are its own, the timings are those of all searches.
  int hypothesis = 0;
  CornerMatchTimings timings;
};

// The seed of search `hypothesis` (CornerMatcherOptions::hypotheses): the seed itself for the
// first, so one search is the matcher with that seed; a hash of both for the others.
std::uint64_t HypothesisSeed(std::uint64_t seed, int hypothesis);

class CornerMatcher {
 public:
  // Checks the options (InputError naming the field).
  explicit CornerMatcher(CornerMatcherOptions options);

  // Images of any size, CV_8UC1 grey or CV_8UC3 BGR. Never throws for lack of texture, tiny or
  // identical images: it returns success = false with a message instead.
  CornerMatchResult Match(const cv::Mat& image_a, const cv::Mat& image_b) const;
  // The same with image a's corners given instead of detected (e.g. a keyframe's landmark
  // pixels, so that every match lands on a landmark); those within the Harris border are used.
  CornerMatchResult Match(const cv::Mat& image_a, const std::vector<cv::Point2f>& corners_a, const cv::Mat& image_b) const;

  const CornerMatcherOptions& options() const { return options_; }

 private:
  CornerMatchResult MatchWith(const cv::Mat& image_a, const std::vector<cv::Point2f>* given_corners_a,
                              const cv::Mat& image_b) const;

  CornerMatcherOptions options_;
};

}  // namespace loopbench::loop
