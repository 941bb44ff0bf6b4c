// Loop closing by pose-graph optimisation (Ceres): nodes are camera poses world_from_cam, edges
// relative-pose measurements from_from_to with 6x6 information matrices (odometry edges along
// the ring, loop edges from verification). The residual of an edge is
//   sqrt(I) [ R_from^T (p_to - p_from) - t_meas ;  2 vec(q_meas^-1 q_from^-1 q_to) ]
// (translation first, then rotation), so the information matrix is ordered (t, r) too.
// Single-threaded with a fixed linear solver: the result is bit-identical run to run.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "slam/geometry/rigid3.h"

namespace loopbench::closing {

struct PoseGraphEdge {
  int from = -1;
  int to = -1;
  geometry::Rigid3d from_from_to;  // measured T_from^-1 T_to
  Eigen::Matrix<double, 6, 6> information = Eigen::Matrix<double, 6, 6>::Identity();
};

struct PoseGraphSolverOptions {
  int max_iterations = 100;
  double function_tolerance = 1e-14;
  double gradient_tolerance = 1e-14;
  double parameter_tolerance = 1e-12;
};

struct PoseGraphResult {
  bool success = false;
  std::string message;  // Ceres' brief report, or why it failed
  std::vector<geometry::Rigid3d> world_from_cam;
  double initial_cost = 0;  // Ceres cost: half the sum of squared weighted residuals
  double final_cost = 0;
  int iterations = 0;
};

// `fixed` nodes stay where they are (at least one, else the graph floats: gauge freedom).
PoseGraphResult OptimizePoseGraph(const std::vector<geometry::Rigid3d>& world_from_cam,
                                  const std::vector<PoseGraphEdge>& edges, const std::vector<int>& fixed,
                                  const PoseGraphSolverOptions& options);

// The 6-vector residual of one edge (unweighted), as the optimiser sees it.
Eigen::Matrix<double, 6, 1> EdgeResidual(const geometry::Rigid3d& world_from_from, const geometry::Rigid3d& world_from_to,
                                         const geometry::Rigid3d& from_from_to);

// Diagonal information of a relative pose with these standard deviations (m, rad).
Eigen::Matrix<double, 6, 6> DiagonalInformation(double sigma_translation_m, double sigma_rotation_rad);

// The odometry chain of a pose sequence: edges k -> k+1 measuring the relative poses as they
// are now, each with `information`.
std::vector<PoseGraphEdge> ChainEdges(const std::vector<geometry::Rigid3d>& world_from_cam,
                                      const Eigen::Matrix<double, 6, 6>& information);

}  // namespace loopbench::closing
