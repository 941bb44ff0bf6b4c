// Ground-truth correspondence from depth + poses, exactly as DESIGN.md "Definitions (eval)":
// pixel u of frame i with depth Z_i(u) is X = world_from_cam_i * backproject(u, Z); it is visible
// in frame j at u' = project(cam_j_from_world * X) when u' is inside the image and
// |z of X in j - Z_j(u')| <= rel * z + abs (0.01 z + 0.01 m), Z_j looked up bilinearly but never
// across a depth edge. Where the 4 neighbours of u' disagree (an edge, or a surface seen so
// obliquely that one pixel spans more depth than the tolerance: corridor walls 10 m away step by
// 0.4 m per pixel), X is also visible when its depth lies within the neighbours' range widened by
// the tolerance, because the nearest pixel's depth alone is then up to half a pixel's depth step
// off and would declare visible surface points occluded. A match (u, v) is correct when u is
// visible in j and |u' - v| <= eps px.
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <optional>

#include "slam/geometry/pinhole_camera.h"
#include "slam/geometry/rigid3.h"

namespace loopbench::eval {

struct OracleOptions {
  double depth_tolerance_rel = 0.01;    // DESIGN.md: 0.01 * Z
  double depth_tolerance_abs_m = 0.01;  // DESIGN.md: + 0.01 m
  void Check() const;                   // InputError naming the field
};

// One frame of a dataset as the oracle needs it: left depth (CV_32FC1 metres, +inf where no
// surface) and the ground-truth pose.
struct OracleFrame {
  cv::Mat depth_m;
  geometry::Rigid3d world_from_cam;
};

struct Transfer {
  bool source_valid = false;  // Z_i(u) finite and > 0
  bool in_image = false;      // u' inside [0, w-1] x [0, h-1] and in front of camera j
  bool visible = false;       // in_image and the depth test passes
  Eigen::Vector2d pixel_in_j = Eigen::Vector2d::Zero();
  double depth_in_j_m = 0;    // z of X in camera j
};

class CorrespondenceOracle {
 public:
  CorrespondenceOracle(const geometry::PinholeCamera& camera, const OracleOptions& options);

  // Depth at a subpixel position: bilinear among the 4 neighbours when all are finite and agree
  // within the tolerance of the nearest (no interpolation across an edge), else the nearest pixel's.
  // nullopt outside the image or where there is no surface.
  std::optional<double> LookupDepth(const cv::Mat& depth_m, const Eigen::Vector2d& pixel) const;

  // True when depth_m_expected lies within [min - tolerance, max + tolerance] of the finite depths
  // of the 4 neighbours of `pixel` (false outside the image or without a finite neighbour).
  bool WithinNeighbourDepths(const cv::Mat& depth_m, const Eigen::Vector2d& pixel, double expected_m) const;

  // Where pixel `u` of frame i lands in frame j and whether it is visible there. `j_from_i` is
  // cam_j_from_world * world_from_cam_i (pass it precomputed when transferring many pixels).
  Transfer TransferPixel(const cv::Mat& depth_i, const geometry::Rigid3d& j_from_i, const cv::Mat& depth_j,
                         const Eigen::Vector2d& u) const;
  Transfer TransferPixel(const OracleFrame& i, const OracleFrame& j, const Eigen::Vector2d& u) const;

  // A match u (in i) <-> v (in j) is correct within eps_px.
  bool IsCorrect(const OracleFrame& i, const OracleFrame& j, const Eigen::Vector2d& u, const Eigen::Vector2d& v,
                 double eps_px) const;

  // A projected pixel inside [0, w-1] x [0, h-1], or within kBorderSlackPx of it (then moved onto
  // the border): round-off must not push a border pixel seen from the same pose out of the image.
  bool SnapIntoImage(Eigen::Vector2d* pixel) const;
  static constexpr double kBorderSlackPx = 1e-6;

  const geometry::PinholeCamera& camera() const { return camera_; }
  const OracleOptions& options() const { return options_; }
  bool DepthAgrees(double expected_m, double found_m) const {
    return std::abs(expected_m - found_m) <= options_.depth_tolerance_rel * expected_m + options_.depth_tolerance_abs_m;
  }

 private:
  geometry::PinholeCamera camera_;
  OracleOptions options_;
};

}  // namespace loopbench::eval
