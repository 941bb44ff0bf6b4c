// Absolute pose from 2-D/3-D correspondences (seed 000 §II-C): the 3-point algorithm (OpenCV
// P3P or AP3P) inside RANSAC with local optimisation, then Levenberg-Marquardt refinement of the
// reprojection error on the inliers and a robust refinement over every correspondence. Samples come from counter-based hashing of (seed, frame, iteration), so the
// result does not depend on any global random state.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "slam/geometry/pinhole_camera.h"
#include "slam/geometry/rigid3.h"

namespace loopbench::odometry {

struct PoseRansacOptions {
  // Minimal solver: "ap3p" (Ke & Roumeliotis 2017) or "p3p" (Gao et al. 2003).
  std::string minimal_solver = "ap3p";
  // A correspondence is an inlier when its reprojection error is below this (px).
  double max_reprojection_px = 2.0;
  // RANSAC stops once a sample of inliers only has been drawn with this probability.
  double confidence = 0.999;
  // Bounds on the number of RANSAC samples.
  int min_iterations = 20;
  int max_iterations = 500;
  // Fewer inliers than this (count) is "no consensus": success = false.
  int min_inliers = 12;
  // Levenberg-Marquardt on the inliers, then inliers recomputed and refined once more.
  bool refine = true;
  // LO-RANSAC (Chum, Matas & Kittler 2003): a hypothesis within 80 % of the best inlier count
  // is refined (RefinePoseRobust) before it is scored. A minimal sample's pose carries its three
  // points' noise, so under a tight threshold a correct hypothesis can count fewer inliers than
  // a wrong one (office 5 laps: a 15 cm jump on a stretch with half the tracks outliers).
  bool local_optimization = true;
  // After the inlier refinement, robust refinement over every correspondence (RefinePoseRobust):
  // Huber weights from robust_huber_fraction * max_reprojection_px, weight 0 beyond
  // robust_max_fraction * max_reprojection_px; the inliers are recomputed at the result. The
  // tracks just past the threshold are mostly good, and weighing them in smoothly stops the pose
  // from jumping as they flicker in and out of the inlier set (office 5 laps, with the LO above:
  // KITTI drift 1.31 % -> 1.09 % median over seeds 1-4 at a 1 px threshold). false = inliers only.
  bool robust_refine = true;
  double robust_huber_fraction = 0.3;
  double robust_max_fraction = 1.2;
  // Seed of the sample stream (mixed with the frame index).
  std::uint64_t seed = 1;

  void Check() const;
};

// Path "odometry.pose"; unknown keys are errors; checked.
PoseRansacOptions ReadPoseRansacOptions(const nlohmann::json& object, const std::string& source);
nlohmann::json ToJson(const PoseRansacOptions& options);

struct PoseRansacResult {
  bool success = false;
  std::string message;  // why it failed
  geometry::Rigid3d cam_from_world;
  std::vector<unsigned char> inliers;  // one per correspondence
  int num_inliers = 0;
  int num_iterations = 0;
  double rms_reprojection_px = 0;  // over the inliers
};

// `points_in_world[i]` is seen at `pixels_px[i]`. `stream` (e.g. the frame index) selects the
// sample stream together with options.seed.
PoseRansacResult EstimatePoseRansac(const std::vector<cv::Point3d>& points_in_world,
                                    const std::vector<cv::Point2d>& pixels_px, const geometry::PinholeCamera& camera,
                                    const PoseRansacOptions& options, std::uint64_t stream);

// Counter-based 64-bit hash (SplitMix64 finaliser of a combination): the random source of the
// SLAM core.
std::uint64_t HashCounter(std::uint64_t seed, std::uint64_t stream, std::uint64_t counter);

}  // namespace loopbench::odometry
