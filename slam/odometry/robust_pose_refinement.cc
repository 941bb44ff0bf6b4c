#include "slam/odometry/robust_pose_refinement.h"

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <cmath>

namespace loopbench::odometry {

geometry::Rigid3d RefinePoseRobust(const geometry::Rigid3d& start, const std::vector<cv::Point3d>& points,
                                   const std::vector<cv::Point2d>& pixels, const geometry::PinholeCamera& camera,
                                   const RobustRefineSettings& settings) {
  geometry::Rigid3d pose = start;
  for (int iteration = 0; iteration < settings.iterations; ++iteration) {
    Eigen::Matrix<double, 6, 6> H = Eigen::Matrix<double, 6, 6>::Zero();
    Eigen::Matrix<double, 6, 1> g = Eigen::Matrix<double, 6, 1>::Zero();
    int used = 0;
    const Eigen::Matrix3d R = pose.RotationMatrix();
    for (size_t i = 0; i < points.size(); ++i) {
      const Eigen::Vector3d p = R * Eigen::Vector3d(points[i].x, points[i].y, points[i].z) + pose.translation;
      if (!(p.z() > 1e-6)) continue;
      const double inv_z = 1.0 / p.z();
      const double u = camera.fx_px * p.x() * inv_z + camera.cx_px, v = camera.fy_px * p.y() * inv_z + camera.cy_px;
      const Eigen::Vector2d r(pixels[i].x - u, pixels[i].y - v);
      const double norm = r.norm();
      if (norm > settings.max_residual_px) continue;
      const double w = norm <= settings.huber_px ? 1.0 : settings.huber_px / norm;
      // d(u, v)/d(point in camera), then the point's derivative under the left perturbation
      // exp(omega) * pose + delta_t: d p = -[p]x omega + delta_t.
      Eigen::Matrix<double, 2, 3> dproj;
      dproj << camera.fx_px * inv_z, 0, -camera.fx_px * p.x() * inv_z * inv_z, 0, camera.fy_px * inv_z,
          -camera.fy_px * p.y() * inv_z * inv_z;
      Eigen::Matrix3d skew;
      skew << 0, -p.z(), p.y(), p.z(), 0, -p.x(), -p.y(), p.x(), 0;
      Eigen::Matrix<double, 2, 6> J;
      J.leftCols<3>() = -dproj * skew;
      J.rightCols<3>() = dproj;
      H += w * J.transpose() * J;
      g += w * J.transpose() * r;
      ++used;
    }
    if (used < 6) break;
    const Eigen::LDLT<Eigen::Matrix<double, 6, 6>> solver(H);
    if (solver.info() != Eigen::Success) break;
    const Eigen::Matrix<double, 6, 1> delta = solver.solve(g);
    if (!delta.allFinite()) break;
    const Eigen::Vector3d omega = delta.head<3>();
    const double angle = omega.norm();
    const Eigen::Quaterniond turn =
        angle > 0 ? Eigen::Quaterniond(Eigen::AngleAxisd(angle, omega / angle)) : Eigen::Quaterniond::Identity();
    pose = geometry::Rigid3d((turn * pose.rotation).normalized(), turn * pose.translation + delta.tail<3>());
    if (delta.norm() < 1e-10) break;
  }
  return pose;
}

}  // namespace loopbench::odometry
