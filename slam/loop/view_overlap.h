// The overlap of two views as eval defines a loop (DESIGN.md "Definitions (eval)": Overlap(i, j),
// the fraction of a regular grid of i's pixels with depth that are visible in j), estimated
// online from what the SLAM has: the current frame's own stereo depth at the grid points and a
// verified pose of the current camera relative to the keyframe's.
//
// Why: a loop verifies when the two images share enough corners for a pose, which happens at
// overlaps well under the 0.3 that makes a ground-truth loop (a shelf seen from across the room
// and from beside it). Such a loop is geometrically right but, by the dataset's definition, not
// a revisit. With the verified pose the overlap itself can be estimated and tested, which the
// inlier count or the vote fraction cannot stand in for (both are high for a close, oblique view).
#pragma once

#include <opencv2/core.hpp>
#include <optional>
#include <vector>

#include "slam/features/stereo_matcher.h"
#include "slam/geometry/rigid3.h"
#include "slam/geometry/stereo_rig.h"

namespace loopbench::loop {

struct ViewOverlapOptions {
  // The grid of eval's Overlap (eval/oracle/overlap.h): samples across and down the image.
  int grid_cols = 32;
  int grid_rows = 24;
  // The occlusion test, when the other view's grid depth is given: a point that lands behind the
  // other view's surface by more than occlusion_tolerance_rel * that surface's depth +
  // occlusion_tolerance_abs_m is hidden there, as eval's Overlap counts it (a point must match the
  // other view's depth). Looser than eval's 0.01 * Z + 0.01 m because both depths here are the
  // stereo matcher's on a coarse grid, and the other view's depth at a point between its grid
  // points is taken as the farthest of the four around it, so that a surface edge between grid
  // points does not hide what lies beside it.
  double occlusion_tolerance_rel = 0.10;
  double occlusion_tolerance_abs_m = 0.05;
  // InputError naming the field for a value out of range.
  void Check() const;
};

// The current frame's side of the estimate, which does not depend on the other view: computed
// once per frame however many keyframes are then tested against it.
struct GridDepth {
  std::vector<Eigen::Vector3d> points_in_cam;  // every grid point, at its own or a neighbour's depth
  int with_depth = 0;                          // grid points the stereo matcher found a disparity for
};

// The surface depth a view sees around a pixel, from its GridDepth: the farthest of the (up to
// four) grid points around the pixel. nullopt for an empty grid depth or a pixel off the image.
std::optional<double> SurfaceDepthNearM(const GridDepth& grid_depth, const geometry::PinholeCamera& camera,
                                        const Eigen::Vector2d& pixel, const ViewOverlapOptions& options);

struct ViewOverlapEstimate {
  int grid_points = 0;      // grid_cols x grid_rows
  int with_depth = 0;       // grid points the stereo matcher found a disparity for
  int in_view = 0;          // grid points in front of the other camera and inside its image
  int occluded = 0;         // of those, the ones behind the other view's surface (occlusion test only)
  // (in_view - occluded) / grid_points (0 without depth anywhere). Without the other view's
  // depth there is no occlusion test, and the estimate is an upper bound where the other view
  // is occluded.
  double overlap = 0;
};

// The grid's pixel centres (geometry::RegularPixelGrid: eval's grid).
std::vector<cv::Point2f> OverlapGridPixels(const geometry::PinholeCamera& camera, const ViewOverlapOptions& options);

// The grid of the current left image matched into the current right image (`stereo`, the
// odometry's 1-D KLT by default) and back-projected; grid points without a match take the depth of
// the nearest grid point with one. Empty points_in_cam when no grid point has depth.
GridDepth EstimateGridDepth(const cv::Mat& current_left, const cv::Mat& current_right, const geometry::StereoRig& rig,
                            const features::StereoMatchOptions& stereo, const ViewOverlapOptions& options);

// Overlap(current, other) from the current frame's grid depth, moved into the other camera by
// `other_cam_from_current_cam`; with the occlusion test when `other_grid_depth` is given and not
// empty (the other view's own GridDepth, in its camera frame).
ViewOverlapEstimate OverlapFromGridDepth(const GridDepth& grid_depth, const geometry::PinholeCamera& camera,
                                         const geometry::Rigid3d& other_cam_from_current_cam,
                                         const ViewOverlapOptions& options,
                                         const GridDepth* other_grid_depth = nullptr);

// Both steps for one pair of views.
ViewOverlapEstimate EstimateViewOverlap(const cv::Mat& current_left, const cv::Mat& current_right,
                                        const geometry::StereoRig& rig,
                                        const geometry::Rigid3d& other_cam_from_current_cam,
                                        const features::StereoMatchOptions& stereo, const ViewOverlapOptions& options);

}  // namespace loopbench::loop
