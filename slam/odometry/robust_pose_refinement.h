// Robust refinement of an absolute pose over every correspondence: iteratively reweighted
// Gauss-Newton on the reprojection error with Huber weights, and weight 0 beyond a cut-off.
// RANSAC's inliers under a tight threshold are only a part of the tracked landmarks; many of the
// rest are good points whose landmark error pushes them just past the threshold, and a Huber
// loss lets them count with a weight that falls off with their error instead of not at all.
#pragma once

#include <opencv2/core.hpp>
#include <vector>

#include "slam/geometry/pinhole_camera.h"
#include "slam/geometry/rigid3.h"

namespace loopbench::odometry {

struct RobustRefineSettings {
  double huber_px = 1.0;        // residuals beyond this are down-weighted as huber / residual
  double max_residual_px = 4.0;  // residuals beyond this (at the current estimate) weigh 0
  int iterations = 8;
};

// Starts at `cam_from_world`; returns the refined pose (the start when the system is degenerate).
geometry::Rigid3d RefinePoseRobust(const geometry::Rigid3d& cam_from_world,
                                   const std::vector<cv::Point3d>& points_in_world,
                                   const std::vector<cv::Point2d>& pixels_px, const geometry::PinholeCamera& camera,
                                   const RobustRefineSettings& settings);

}  // namespace loopbench::odometry
