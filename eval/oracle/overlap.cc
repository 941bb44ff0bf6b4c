#include "eval/oracle/overlap.h"

#include <string>

#include "slam/geometry/pixel_grid.h"
#include "slam/io/error.h"

namespace loopbench::eval {
namespace {

// The valid grid pixels of one frame, their depths and world points, and their bounding sphere.
struct FrameSamples {
  std::vector<Eigen::Vector2d> pixels;
  std::vector<Eigen::Vector3d> points_in_world;
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  double radius_m = 0;
};

FrameSamples Sample(const CorrespondenceOracle& oracle, const OracleFrame& frame, const std::vector<Eigen::Vector2d>& grid) {
  FrameSamples s;
  for (const Eigen::Vector2d& u : grid) {
    const std::optional<double> z = oracle.LookupDepth(frame.depth_m, u);
    if (!z) continue;
    s.pixels.push_back(u);
    s.points_in_world.push_back(frame.world_from_cam * oracle.camera().Backproject(u, *z));
  }
  if (s.points_in_world.empty()) return s;
  for (const Eigen::Vector3d& p : s.points_in_world) s.centre += p;
  s.centre /= static_cast<double>(s.points_in_world.size());
  for (const Eigen::Vector3d& p : s.points_in_world) s.radius_m = std::max(s.radius_m, (p - s.centre).norm());
  return s;
}

// Inward unit normals of the 5 frustum planes (through the camera centre; near plane z = 0).
std::vector<Eigen::Vector3d> FrustumNormals(const geometry::PinholeCamera& c) {
  const double w = c.width_px - 1, h = c.height_px - 1;
  std::vector<Eigen::Vector3d> normals = {
      {c.fx_px, 0, c.cx_px}, {-c.fx_px, 0, w - c.cx_px}, {0, c.fy_px, c.cy_px}, {0, -c.fy_px, h - c.cy_px}, {0, 0, 1}};
  for (Eigen::Vector3d& n : normals) n.normalize();
  return normals;
}

double CountVisible(const CorrespondenceOracle& oracle, const FrameSamples& s, const OracleFrame& j) {
  if (s.pixels.empty()) return 0;
  const geometry::Rigid3d j_from_world = j.world_from_cam.Inverse();
  const geometry::PinholeCamera& c = oracle.camera();
  int visible = 0;
  for (const Eigen::Vector3d& p : s.points_in_world) {
    const Eigen::Vector3d q = j_from_world * p;
    if (!(q.z() > 0)) continue;
    Eigen::Vector2d pixel(c.fx_px * q.x() / q.z() + c.cx_px, c.fy_px * q.y() / q.z() + c.cy_px);
    if (!oracle.SnapIntoImage(&pixel)) continue;
    const std::optional<double> z_j = oracle.LookupDepth(j.depth_m, pixel);
    if (z_j && oracle.DepthAgrees(q.z(), *z_j)) ++visible;
  }
  return static_cast<double>(visible) / static_cast<double>(s.pixels.size());
}

}  // namespace

void OverlapOptions::Check() const {
  if (grid_cols < 1) throw InputError("overlap.grid_cols", "", std::to_string(grid_cols) + "; expected >= 1");
  if (grid_rows < 1) throw InputError("overlap.grid_rows", "", std::to_string(grid_rows) + "; expected >= 1");
}

std::vector<Eigen::Vector2d> OverlapGrid(const geometry::PinholeCamera& camera, const OverlapOptions& options) {
  options.Check();
  return geometry::RegularPixelGrid(camera, options.grid_cols, options.grid_rows);
}

double Overlap(const CorrespondenceOracle& oracle, const OracleFrame& i, const OracleFrame& j,
               const OverlapOptions& options) {
  return CountVisible(oracle, Sample(oracle, i, OverlapGrid(oracle.camera(), options)), j);
}

cv::Mat OverlapMatrix(const CorrespondenceOracle& oracle, const std::vector<OracleFrame>& frames,
                      const OverlapOptions& options) {
  const std::vector<Eigen::Vector2d> grid = OverlapGrid(oracle.camera(), options);
  std::vector<FrameSamples> samples;
  samples.reserve(frames.size());
  for (const OracleFrame& frame : frames) samples.push_back(Sample(oracle, frame, grid));
  const std::vector<Eigen::Vector3d> normals = FrustumNormals(oracle.camera());
  const int n = static_cast<int>(frames.size());
  cv::Mat overlap(n, n, CV_32FC1, cv::Scalar(0));
  for (int j = 0; j < n; ++j) {
    const geometry::Rigid3d j_from_world = frames[j].world_from_cam.Inverse();
    for (int i = 0; i < n; ++i) {
      if (i == j) {
        overlap.at<float>(i, i) = samples[i].pixels.empty() ? 0.0f : 1.0f;
        continue;
      }
      const FrameSamples& s = samples[i];
      if (s.pixels.empty()) continue;
      const Eigen::Vector3d centre_in_j = j_from_world * s.centre;
      bool outside = false;
      for (const Eigen::Vector3d& normal : normals) outside = outside || normal.dot(centre_in_j) < -s.radius_m;
      if (outside) continue;
      overlap.at<float>(i, j) = static_cast<float>(CountVisible(oracle, s, frames[j]));
    }
  }
  return overlap;
}

}  // namespace loopbench::eval
