#include "eval/oracle/correspondence_oracle.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "slam/io/error.h"

namespace loopbench::eval {
namespace {

// The 4 pixels around a sub-pixel position, for the bilinear lookup and the neighbourhood test.
struct Neighbours {
  double depth_m[2][2];  // [row y0, y1][column x0, x1]
  double ax = 0, ay = 0;  // position within the cell, in [0, 1]
};

// nullopt outside [0, w-1] x [0, h-1].
std::optional<Neighbours> NeighboursOf(const cv::Mat& depth_m, const Eigen::Vector2d& pixel) {
  const double x = pixel.x(), y = pixel.y();
  if (!(x >= 0 && y >= 0 && x <= depth_m.cols - 1 && y <= depth_m.rows - 1)) return std::nullopt;
  const int x0 = std::min(static_cast<int>(x), depth_m.cols - 2 < 0 ? 0 : depth_m.cols - 2);
  const int y0 = std::min(static_cast<int>(y), depth_m.rows - 2 < 0 ? 0 : depth_m.rows - 2);
  const int x1 = std::min(x0 + 1, depth_m.cols - 1), y1 = std::min(y0 + 1, depth_m.rows - 1);
  Neighbours n;
  n.depth_m[0][0] = depth_m.at<float>(y0, x0);
  n.depth_m[0][1] = depth_m.at<float>(y0, x1);
  n.depth_m[1][0] = depth_m.at<float>(y1, x0);
  n.depth_m[1][1] = depth_m.at<float>(y1, x1);
  n.ax = x - x0;
  n.ay = y - y0;
  return n;
}

}  // namespace

void OracleOptions::Check() const {
  if (!(depth_tolerance_rel >= 0) || !std::isfinite(depth_tolerance_rel)) {
    throw InputError("oracle.depth_tolerance_rel", "", std::to_string(depth_tolerance_rel) + "; expected >= 0");
  }
  if (!(depth_tolerance_abs_m >= 0) || !std::isfinite(depth_tolerance_abs_m)) {
    throw InputError("oracle.depth_tolerance_abs_m", "", std::to_string(depth_tolerance_abs_m) + "; expected >= 0 m");
  }
}

CorrespondenceOracle::CorrespondenceOracle(const geometry::PinholeCamera& camera, const OracleOptions& options)
    : camera_(camera), options_(options) {
  options_.Check();
}

std::optional<double> CorrespondenceOracle::LookupDepth(const cv::Mat& depth_m, const Eigen::Vector2d& pixel) const {
  LB_CHECK(depth_m.type() == CV_32FC1, "depth maps are CV_32FC1 metres");
  const std::optional<Neighbours> n = NeighboursOf(depth_m, pixel);
  if (!n) return std::nullopt;
  const double nearest = n->depth_m[n->ay < 0.5 ? 0 : 1][n->ax < 0.5 ? 0 : 1];
  if (!std::isfinite(nearest) || !(nearest > 0)) return std::nullopt;
  for (const auto& row : n->depth_m) {
    for (const double d : row) {
      if (!std::isfinite(d) || !DepthAgrees(nearest, d)) return nearest;  // an edge: do not blend surfaces
    }
  }
  const auto& d = n->depth_m;
  return (1 - n->ay) * ((1 - n->ax) * d[0][0] + n->ax * d[0][1]) + n->ay * ((1 - n->ax) * d[1][0] + n->ax * d[1][1]);
}

bool CorrespondenceOracle::WithinNeighbourDepths(const cv::Mat& depth_m, const Eigen::Vector2d& pixel,
                                                 double expected_m) const {
  const std::optional<Neighbours> n = NeighboursOf(depth_m, pixel);
  if (!n) return false;
  double lowest = std::numeric_limits<double>::infinity(), highest = -lowest;
  for (const auto& row : n->depth_m) {
    for (const double d : row) {
      if (!std::isfinite(d) || !(d > 0)) continue;
      lowest = std::min(lowest, d);
      highest = std::max(highest, d);
    }
  }
  if (!(highest >= lowest)) return false;
  const double tolerance_m = options_.depth_tolerance_rel * expected_m + options_.depth_tolerance_abs_m;
  return expected_m >= lowest - tolerance_m && expected_m <= highest + tolerance_m;
}

bool CorrespondenceOracle::SnapIntoImage(Eigen::Vector2d* pixel) const {
  const double max_x = camera_.width_px - 1, max_y = camera_.height_px - 1;
  if (!(pixel->x() >= -kBorderSlackPx && pixel->y() >= -kBorderSlackPx && pixel->x() <= max_x + kBorderSlackPx &&
        pixel->y() <= max_y + kBorderSlackPx)) {
    return false;
  }
  *pixel = Eigen::Vector2d(std::clamp(pixel->x(), 0.0, max_x), std::clamp(pixel->y(), 0.0, max_y));
  return true;
}

Transfer CorrespondenceOracle::TransferPixel(const cv::Mat& depth_i, const geometry::Rigid3d& j_from_i,
                                             const cv::Mat& depth_j, const Eigen::Vector2d& u) const {
  Transfer t;
  const std::optional<double> z_i = LookupDepth(depth_i, u);
  if (!z_i) return t;
  t.source_valid = true;
  const Eigen::Vector3d point_in_j = j_from_i * camera_.Backproject(u, *z_i);
  if (!(point_in_j.z() > 0)) return t;
  t.depth_in_j_m = point_in_j.z();
  t.pixel_in_j = Eigen::Vector2d(camera_.fx_px * point_in_j.x() / point_in_j.z() + camera_.cx_px,
                                 camera_.fy_px * point_in_j.y() / point_in_j.z() + camera_.cy_px);
  if (!SnapIntoImage(&t.pixel_in_j)) return t;
  t.in_image = true;
  const std::optional<double> z_j = LookupDepth(depth_j, t.pixel_in_j);
  t.visible = (z_j && DepthAgrees(t.depth_in_j_m, *z_j)) ||
              WithinNeighbourDepths(depth_j, t.pixel_in_j, t.depth_in_j_m);
  return t;
}

Transfer CorrespondenceOracle::TransferPixel(const OracleFrame& i, const OracleFrame& j, const Eigen::Vector2d& u) const {
  return TransferPixel(i.depth_m, j.world_from_cam.Inverse() * i.world_from_cam, j.depth_m, u);
}

bool CorrespondenceOracle::IsCorrect(const OracleFrame& i, const OracleFrame& j, const Eigen::Vector2d& u,
                                     const Eigen::Vector2d& v, double eps_px) const {
  const Transfer t = TransferPixel(i, j, u);
  return t.visible && (t.pixel_in_j - v).norm() <= eps_px;
}

}  // namespace loopbench::eval
