// Guided matching by scale-compensated NCC search (not in the seeds): every landmark of a
// keyframe is projected into the current image with a pose prior; the keyframe's patch around the
// landmark's corner is resampled by the scale the prior predicts (the landmark's depth in the
// keyframe over its depth in the current view) and searched by normalised cross-correlation
// around the projection.
//
// Why: the loop verifier's guided KLT tracks each landmark from its keyframe pixel with a
// translation-only window, which fails once a revisit sees the place from much nearer or farther
// (an exit leg looking through a door the first lap saw from across the room, a reversed lap
// close to a wall the first lap passed at a distance). The corner matcher's 7x7 NCC is not scale
// invariant either. On the office 5 laps these views were where the matcher failed on every
// keyframe it tried; with the prior, each landmark only has to be found within a few pixels of its
// projection, at a known scale.
#pragma once

#include <opencv2/core.hpp>
#include <vector>

#include "slam/geometry/pinhole_camera.h"
#include "slam/geometry/rigid3.h"
#include "slam/loop/match_types.h"
#include "slam/odometry/map.h"

namespace loopbench::loop {

struct GuidedNccOptions {
  // Side of the template (px, odd) in the current image's scale.
  int window_px = 11;
  // The search covers the projection +- this (px): the prior's pose error (a few centimetres and
  // a degree at 1-4 m) moves a projection by up to about ten pixels at 320 x 240.
  int search_radius_px = 12;
  // Lowest NCC of a match (zero-mean, normalised).
  double min_score = 0.8;
  // Predicted scales (current over keyframe) outside [1 / max_scale, max_scale] are skipped.
  double max_scale = 4.0;

  void Check() const;  // InputError naming loop.verify.guided_ncc_* fields
};

// Matches (a = the keyframe corner, b = the current pixel, origin kGuided) of the keyframe's
// landmarks that project inside the current image, in front of it, from `world_from_cam`.
std::vector<PointMatch> GuidedNccMatches(const cv::Mat& current_left, const odometry::Keyframe& keyframe,
                                         const odometry::GlobalMap& map, const geometry::PinholeCamera& camera,
                                         const geometry::Rigid3d& world_from_cam, const GuidedNccOptions& options);

}  // namespace loopbench::loop
