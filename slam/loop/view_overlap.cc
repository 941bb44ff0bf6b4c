#include "slam/loop/view_overlap.h"

#include <algorithm>
#include <cmath>

#include "slam/geometry/pixel_grid.h"
#include "slam/io/error.h"

namespace loopbench::loop {

void ViewOverlapOptions::Check() const {
  if (grid_cols < 1 || grid_cols > 1024) throw InputError("options", "grid_cols", "expected 1..1024 samples");
  if (grid_rows < 1 || grid_rows > 1024) throw InputError("options", "grid_rows", "expected 1..1024 samples");
  if (!(occlusion_tolerance_rel >= 0 && occlusion_tolerance_rel <= 10)) {
    throw InputError("options", "occlusion_tolerance_rel", "expected a fraction of the depth in [0, 10]");
  }
  if (!(occlusion_tolerance_abs_m >= 0 && occlusion_tolerance_abs_m <= 100)) {
    throw InputError("options", "occlusion_tolerance_abs_m", "expected metres in [0, 100]");
  }
}

std::optional<double> SurfaceDepthNearM(const GridDepth& grid_depth, const geometry::PinholeCamera& camera,
                                        const Eigen::Vector2d& pixel, const ViewOverlapOptions& options) {
  const int cols = options.grid_cols, rows = options.grid_rows;
  if (grid_depth.points_in_cam.size() != static_cast<size_t>(cols) * static_cast<size_t>(rows)) return std::nullopt;
  if (!(pixel.x() >= -0.5 && pixel.y() >= -0.5 && pixel.x() <= camera.width_px - 0.5 &&
        pixel.y() <= camera.height_px - 0.5)) {
    return std::nullopt;
  }
  // Grid column k sits at about (k + 0.5) * width / cols - 0.5 (geometry::RegularPixelGrid), so
  // the pixel lies between columns floor(g) and floor(g) + 1 of g = (x + 0.5) * cols / width - 0.5.
  const auto bracket = [](double g, int count) {
    const int low = std::clamp(static_cast<int>(std::floor(g)), 0, count - 1);
    return std::pair<int, int>(low, std::min(low + 1, count - 1));
  };
  const auto [c0, c1] = bracket((pixel.x() + 0.5) * cols / camera.width_px - 0.5, cols);
  const auto [r0, r1] = bracket((pixel.y() + 0.5) * rows / camera.height_px - 0.5, rows);
  double farthest_m = 0;
  for (const int r : {r0, r1}) {
    for (const int c : {c0, c1}) {
      farthest_m = std::max(farthest_m, grid_depth.points_in_cam[static_cast<size_t>(r * cols + c)].z());
    }
  }
  return farthest_m;
}

std::vector<cv::Point2f> OverlapGridPixels(const geometry::PinholeCamera& camera, const ViewOverlapOptions& options) {
  options.Check();
  std::vector<cv::Point2f> pixels;
  for (const Eigen::Vector2d& p : geometry::RegularPixelGrid(camera, options.grid_cols, options.grid_rows)) {
    pixels.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()));
  }
  return pixels;
}

GridDepth EstimateGridDepth(const cv::Mat& current_left, const cv::Mat& current_right, const geometry::StereoRig& rig,
                            const features::StereoMatchOptions& stereo, const ViewOverlapOptions& options) {
  GridDepth out;
  if (current_left.empty() || current_right.empty()) return out;
  const std::vector<cv::Point2f> grid = OverlapGridPixels(rig.camera, options);
  const std::vector<features::StereoMatch> matches = features::MatchStereo(current_left, current_right, grid, stereo);
  // Depth per grid point: the stereo match's, else that of the nearest grid point with one. Stereo
  // finds depth only where there is horizontal texture, and the textured parts of a view are the
  // ones it shares with another view of the same furniture, while the bare walls around them are
  // not: the overlap over the matched points alone came out at 0.4-0.55 where eval measures
  // 0.13-0.3. Bare walls are planes between their textured borders, so a neighbour's depth
  // stands in for the missing one.
  const int cols = options.grid_cols;
  std::vector<double> depth_m(grid.size(), 0.0);
  std::vector<int> known;
  for (size_t k = 0; k < matches.size(); ++k) {
    if (!matches[k].valid || !(matches[k].disparity_px > 0)) continue;
    depth_m[k] = rig.DepthM(matches[k].disparity_px);
    known.push_back(static_cast<int>(k));
  }
  out.with_depth = static_cast<int>(known.size());
  if (known.empty()) return out;
  out.points_in_cam.reserve(grid.size());
  for (size_t k = 0; k < grid.size(); ++k) {
    if (!(depth_m[k] > 0)) {
      const int r = static_cast<int>(k) / cols, c = static_cast<int>(k) % cols;
      int best = known.front(), best_distance_sq = -1;
      for (const int q : known) {
        const int dr = q / cols - r, dc = q % cols - c;
        const int distance_sq = dr * dr + dc * dc;
        if (best_distance_sq < 0 || distance_sq < best_distance_sq) {
          best = q;
          best_distance_sq = distance_sq;
        }
      }
      depth_m[k] = depth_m[static_cast<size_t>(best)];
    }
    out.points_in_cam.push_back(rig.camera.Backproject(Eigen::Vector2d(grid[k].x, grid[k].y), depth_m[k]));
  }
  return out;
}

ViewOverlapEstimate OverlapFromGridDepth(const GridDepth& grid_depth, const geometry::PinholeCamera& camera,
                                         const geometry::Rigid3d& other_cam_from_current_cam,
                                         const ViewOverlapOptions& options, const GridDepth* other_grid_depth) {
  ViewOverlapEstimate estimate;
  const bool occlusion_test = other_grid_depth != nullptr && !other_grid_depth->points_in_cam.empty();
  estimate.grid_points = options.grid_cols * options.grid_rows;
  estimate.with_depth = grid_depth.with_depth;
  // Inside means on the image's area out to the outer edges of its border pixels, half a pixel
  // beyond eval's [0, w - 1] x [0, h - 1]: a small part of the estimate's upward bias.
  constexpr double kHalfPixel = 0.5;
  const double max_x = camera.width_px - 1 + kHalfPixel, max_y = camera.height_px - 1 + kHalfPixel;
  for (const Eigen::Vector3d& point_in_current : grid_depth.points_in_cam) {
    const Eigen::Vector3d point_in_other = other_cam_from_current_cam * point_in_current;
    const std::optional<Eigen::Vector2d> pixel = camera.Project(point_in_other);
    if (!pixel || pixel->x() < -kHalfPixel || pixel->y() < -kHalfPixel || pixel->x() > max_x || pixel->y() > max_y) {
      continue;
    }
    ++estimate.in_view;
    if (!occlusion_test) continue;
    const std::optional<double> surface_m = SurfaceDepthNearM(*other_grid_depth, camera, *pixel, options);
    if (surface_m && point_in_other.z() > *surface_m * (1 + options.occlusion_tolerance_rel) + options.occlusion_tolerance_abs_m) {
      ++estimate.occluded;
    }
  }
  if (estimate.grid_points > 0) {
    estimate.overlap = static_cast<double>(estimate.in_view - estimate.occluded) / estimate.grid_points;
  }
  return estimate;
}

ViewOverlapEstimate EstimateViewOverlap(const cv::Mat& current_left, const cv::Mat& current_right,
                                        const geometry::StereoRig& rig,
                                        const geometry::Rigid3d& other_cam_from_current_cam,
                                        const features::StereoMatchOptions& stereo, const ViewOverlapOptions& options) {
  options.Check();
  return OverlapFromGridDepth(EstimateGridDepth(current_left, current_right, rig, stereo, options), rig.camera,
                              other_cam_from_current_cam, options);
}

}  // namespace loopbench::loop
