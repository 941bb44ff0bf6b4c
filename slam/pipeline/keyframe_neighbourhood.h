// A candidate keyframe with the landmarks of its neighbours in time added, for loop verification
// (LoopOptions::verify_neighbour_keyframes). Along a bare wall the odometry makes a keyframe at
// nearly every frame and each creates a handful of landmarks, so one keyframe observes too few
// for the 12 inliers a loop needs, while the keyframes just before and after it saw more of the
// same wall. Their landmarks are projected into the candidate's image with its pose: keyframes of
// one pass agree to millimetres, so the projection is where the landmark appears in that image,
// and the verifier takes the patch there as it does for the keyframe's own landmarks.
#pragma once

#include "slam/geometry/pinhole_camera.h"
#include "slam/odometry/map.h"

namespace loopbench::pipeline {

struct NeighbourhoodOptions {
  int neighbours = 0;            // keyframes on each side (0 = the keyframe alone)
  int newest_keyframe = -1;      // no neighbour newer than this (the recent ones are the current pass)
  double border_px = 8;          // a projection must lie this far inside the image (a patch around it)
  double min_depth_m = 0.1;      // ... and this far in front of the camera
};

// The keyframe `keyframe_index` of `map` with the landmarks its neighbours observed appended
// (ids not already there, each once, in the order of the neighbours' lists, nearest neighbour
// first), at their projection into its image. Its own landmarks stay first and unchanged.
odometry::Keyframe WithNeighbourLandmarks(const odometry::GlobalMap& map, int keyframe_index,
                                          const geometry::PinholeCamera& camera, const NeighbourhoodOptions& options);

}  // namespace loopbench::pipeline
