#include "slam/closing/pose_graph.h"

#include <ceres/ceres.h>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <memory>

#include "slam/io/error.h"

namespace loopbench::closing {
namespace {

struct RelativePoseCost {
  RelativePoseCost(const geometry::Rigid3d& measured, const Eigen::Matrix<double, 6, 6>& sqrt_information)
      : t_meas(measured.translation), q_meas(measured.rotation.normalized()), sqrt_info(sqrt_information) {}

  template <typename T>
  bool operator()(const T* p_a_ptr, const T* q_a_ptr, const T* p_b_ptr, const T* q_b_ptr, T* residuals_ptr) const {
    Eigen::Map<const Eigen::Matrix<T, 3, 1>> p_a(p_a_ptr), p_b(p_b_ptr);
    Eigen::Map<const Eigen::Quaternion<T>> q_a(q_a_ptr), q_b(q_b_ptr);
    const Eigen::Quaternion<T> q_a_inverse = q_a.conjugate();
    const Eigen::Quaternion<T> q_ab = q_a_inverse * q_b;
    const Eigen::Matrix<T, 3, 1> p_ab = q_a_inverse * (p_b - p_a);
    const Eigen::Quaternion<T> delta = q_meas.template cast<T>().conjugate() * q_ab;
    Eigen::Matrix<T, 6, 1> r;
    r.template head<3>() = p_ab - t_meas.template cast<T>();
    // The sign of a quaternion is free; keep the residual on the short side.
    const T sign = delta.w() < T(0) ? T(-1) : T(1);
    r.template tail<3>() = T(2) * sign * delta.vec();
    Eigen::Map<Eigen::Matrix<T, 6, 1>> residuals(residuals_ptr);
    residuals = sqrt_info.template cast<T>() * r;
    return true;
  }

  Eigen::Vector3d t_meas;
  Eigen::Quaterniond q_meas;
  Eigen::Matrix<double, 6, 6> sqrt_info;
};

}  // namespace

Eigen::Matrix<double, 6, 1> EdgeResidual(const geometry::Rigid3d& a, const geometry::Rigid3d& b,
                                         const geometry::Rigid3d& measured) {
  RelativePoseCost cost(measured, Eigen::Matrix<double, 6, 6>::Identity());
  const Eigen::Quaterniond qa = a.rotation.normalized(), qb = b.rotation.normalized();
  Eigen::Matrix<double, 6, 1> r;
  cost(a.translation.data(), qa.coeffs().data(), b.translation.data(), qb.coeffs().data(), r.data());
  return r;
}

std::vector<PoseGraphEdge> ChainEdges(const std::vector<geometry::Rigid3d>& world_from_cam,
                                      const Eigen::Matrix<double, 6, 6>& information) {
  std::vector<PoseGraphEdge> edges;
  for (size_t k = 0; k + 1 < world_from_cam.size(); ++k) {
    edges.push_back({static_cast<int>(k), static_cast<int>(k + 1), world_from_cam[k].Inverse() * world_from_cam[k + 1],
                     information});
  }
  return edges;
}

Eigen::Matrix<double, 6, 6> DiagonalInformation(double sigma_translation_m, double sigma_rotation_rad) {
  LB_CHECK(sigma_translation_m > 0 && sigma_rotation_rad > 0, "sigmas must be positive");
  Eigen::Matrix<double, 6, 1> d;
  const double it = 1 / (sigma_translation_m * sigma_translation_m), ir = 1 / (sigma_rotation_rad * sigma_rotation_rad);
  d << it, it, it, ir, ir, ir;
  return d.asDiagonal();
}

PoseGraphResult OptimizePoseGraph(const std::vector<geometry::Rigid3d>& world_from_cam,
                                  const std::vector<PoseGraphEdge>& edges, const std::vector<int>& fixed,
                                  const PoseGraphSolverOptions& options) {
  PoseGraphResult result;
  const int n = static_cast<int>(world_from_cam.size());
  if (n == 0 || edges.empty()) {
    result.message = "empty pose graph";
    return result;
  }
  if (fixed.empty()) {
    result.message = "no fixed node (gauge freedom)";
    return result;
  }
  std::vector<Eigen::Vector3d> positions(static_cast<size_t>(n));
  std::vector<Eigen::Quaterniond> rotations(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) {
    positions[static_cast<size_t>(i)] = world_from_cam[static_cast<size_t>(i)].translation;
    rotations[static_cast<size_t>(i)] = world_from_cam[static_cast<size_t>(i)].rotation.normalized();
  }
  ceres::Problem problem;
  for (const auto& edge : edges) {
    LB_CHECK(edge.from >= 0 && edge.from < n && edge.to >= 0 && edge.to < n && edge.from != edge.to, "bad edge nodes");
    const Eigen::LLT<Eigen::Matrix<double, 6, 6>> llt(edge.information);
    LB_CHECK(llt.info() == Eigen::Success, "information matrix is not positive definite");
    const Eigen::Matrix<double, 6, 6> sqrt_info = llt.matrixU();  // U^T U = I, so |U r|^2 = r^T I r
    auto* cost = new ceres::AutoDiffCostFunction<RelativePoseCost, 6, 3, 4, 3, 4>(
        new RelativePoseCost(edge.from_from_to, sqrt_info));
    const auto a = static_cast<size_t>(edge.from), b = static_cast<size_t>(edge.to);
    problem.AddResidualBlock(cost, nullptr, positions[a].data(), rotations[a].coeffs().data(), positions[b].data(),
                             rotations[b].coeffs().data());
  }
  for (int i = 0; i < n; ++i) {
    double* q = rotations[static_cast<size_t>(i)].coeffs().data();
    if (problem.HasParameterBlock(q)) problem.SetManifold(q, new ceres::EigenQuaternionManifold);
  }
  for (int i : fixed) {
    LB_CHECK(i >= 0 && i < n, "bad fixed node");
    double* p = positions[static_cast<size_t>(i)].data();
    double* q = rotations[static_cast<size_t>(i)].coeffs().data();
    if (problem.HasParameterBlock(p)) problem.SetParameterBlockConstant(p);
    if (problem.HasParameterBlock(q)) problem.SetParameterBlockConstant(q);
  }
  ceres::Solver::Options solver;
  solver.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  solver.max_num_iterations = options.max_iterations;
  solver.function_tolerance = options.function_tolerance;
  solver.gradient_tolerance = options.gradient_tolerance;
  solver.parameter_tolerance = options.parameter_tolerance;
  solver.num_threads = 1;  // bit-identical results
  solver.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(solver, &problem, &summary);
  result.initial_cost = summary.initial_cost;
  result.final_cost = summary.final_cost;
  result.iterations = static_cast<int>(summary.iterations.size());
  result.message = summary.BriefReport();
  result.success = summary.IsSolutionUsable();
  result.world_from_cam.resize(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) {
    result.world_from_cam[static_cast<size_t>(i)] =
        geometry::Rigid3d(rotations[static_cast<size_t>(i)].normalized(), positions[static_cast<size_t>(i)]);
  }
  return result;
}

}  // namespace loopbench::closing
