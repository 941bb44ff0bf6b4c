// Point correspondences between two images, as the matchers of slam/loop return them.
#pragma once

#include <opencv2/core.hpp>
#include <string>

namespace loopbench::loop {

// Where a correspondence comes from: an NCC initial match not confirmed by anything else, a
// corner of an accepted circle triple (seed 000 §III step 4), a corner tracked by KLT inside an
// accepted circle pair (step 5), a corner tracked by KLT from the local similarity of nearby
// matches (growth, step 5 carried on over the image), the SIFT baseline, or the loop verifier's
// scale-compensated NCC search around a pose prior's projection (guided_ncc.h).
enum class MatchOrigin { kInitial, kCircle, kKlt, kGrow, kSift, kGuided };

// "initial", "circle", "klt", "grow", "sift", "guided" (the `origin` column of matches.csv).
const char* OriginName(MatchOrigin origin);

// Pixel coordinates with pixel centres on integers, origin at the top-left pixel's centre.
struct PointMatch {
  cv::Point2f a;
  cv::Point2f b;
  MatchOrigin origin = MatchOrigin::kInitial;
};

}  // namespace loopbench::loop
