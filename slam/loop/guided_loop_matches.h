// Guided matching for the loop geometry: the SIFT features of the match frame that have stereo
// depth are moved into the query camera by a pose hypothesis and projected; each is paired with
// the query feature nearest in descriptor space among those within a radius of its projection.
// Why: under a 25-30 deg view change (the lobby's revisits) Lowe's ratio test over the whole
// image keeps only a few dozen matches, and the 5-point RANSAC then finds 6-11 inliers, too few
// to trust; restricted to the neighbourhood where the hypothesis predicts the feature, the
// ratio test competes with a handful of features instead of a thousand.
#pragma once

#include <opencv2/core.hpp>
#include <vector>

#include "slam/geometry/pinhole_camera.h"
#include "slam/geometry/rigid3.h"
#include "slam/loop/loop_geometry.h"

namespace loopbench::loop {

// One correspondence: feature `query` of the query frame and feature `match` of the match frame.
struct FeaturePair {
  int query = -1;
  int match = -1;
};

// The guided pairs under `query_from_match`: per match feature with usable depth
// (options.min_depth_m..max_depth_m) projected in front of the query camera, the query feature
// with the smallest descriptor distance within options.guided_radius_px of the projection,
// kept when that distance is below options.guided_ratio times the second smallest there (or,
// when it is the only one there, below options.guided_max_distance). A query feature claimed
// by several match features keeps the closest in descriptor space. Ordered by match feature.
std::vector<FeaturePair> GuidedMatches(const geometry::PinholeCamera& camera, const StereoFeatures& match,
                                       const StereoFeatures& query, const geometry::Rigid3d& query_from_match,
                                       const LoopGeometryOptions& options);

}  // namespace loopbench::loop
