#include "slam/geometry/pixel_grid.h"

#include <cmath>

namespace loopbench::geometry {

std::vector<Eigen::Vector2d> RegularPixelGrid(const PinholeCamera& camera, int cols, int rows) {
  std::vector<Eigen::Vector2d> grid;
  grid.reserve(static_cast<size_t>(cols) * static_cast<size_t>(rows));
  for (int r = 0; r < rows; ++r) {
    const double y = std::round((r + 0.5) * camera.height_px / rows - 0.5);
    for (int k = 0; k < cols; ++k) grid.emplace_back(std::round((k + 0.5) * camera.width_px / cols - 0.5), y);
  }
  return grid;
}

}  // namespace loopbench::geometry
