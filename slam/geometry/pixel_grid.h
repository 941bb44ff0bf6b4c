// A regular grid of integer pixel centres over an image: the sample points of eval's Overlap
// (DESIGN.md) and of the SLAM's online estimate of it (slam/loop/view_overlap.h), defined once
// so that both sample the same pixels.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "slam/geometry/pinhole_camera.h"

namespace loopbench::geometry {

// Row by row, column k at round((k + 0.5) * width / cols - 0.5) (halves away from zero), rows
// alike. cols and rows must be >= 1 (the callers check their options).
std::vector<Eigen::Vector2d> RegularPixelGrid(const PinholeCamera& camera, int cols, int rows);

}  // namespace loopbench::geometry
