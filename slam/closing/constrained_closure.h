// Enforcing the loop by constrained non-linear optimisation, seed 001 ("Enforcing loop closure:
// better method: constrained non-linear optimisation ... [x_v1 ... x_vn] -> [T_12 ... T_n-1,n,
// T_n,1] with [S_12 ... S_n,1]; want new [T*_12 ... T*_n,1] subject to the ring composing to
// identity, minimising the change weighted by the covariances").
//
// Each relative transform of the ring changes by a perturbation delta_k = (dt_k, dr_k) applied on
// the right, T*_k = T_k (exp(dr_k), dt_k) (translation first, then rotation, the order of
// pose_graph.h's information matrices). We solve
//   min  sum_k delta_k^T S_k^-1 delta_k    subject to   g(delta) = log(T*_1 T*_2 ... T*_m) = 0
// (g: translation and rotation vector of the composed ring) by sequential quadratic programming:
// at each iterate the constraint is linearised, g0 + J (delta - delta0) = 0, and the weighted
// minimum-norm solution delta = S J^T (J S J^T)^-1 (J delta0 - g0) is exact for the linear
// problem. It stops when the ring composes to identity within `tolerance`; a low-covariance
// edge moves little and equal covariances spread the change evenly.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "slam/geometry/rigid3.h"

namespace loopbench::closing {

using Covariance6d = Eigen::Matrix<double, 6, 6>;

struct ConstrainedClosureOptions {
  // SQP iterations at most; the constraint is only mildly non-linear for drift of a few degrees,
  // so 3-5 iterations reach 1e-12.
  int max_iterations = 50;
  // Stop when |translation| (m) and |rotation vector| (rad) of the composed ring are both below this.
  double tolerance = 1e-12;
  // Step of the central-difference Jacobian of the constraint (in delta's units: m and rad).
  double jacobian_step = 1e-6;

  // InputError naming the field for a value out of range.
  void Check() const;
};

struct ConstrainedClosureResult {
  bool success = false;
  std::string message;
  std::vector<geometry::Rigid3d> relative;      // T*_k, parallel to the input transforms
  std::vector<Eigen::Matrix<double, 6, 1>> delta;  // (dt, dr) of each T*_k against T_k
  std::vector<geometry::Rigid3d> world_from_cam;   // ring form only: corrected v_0 ... v_n
  double initial_translation_error_m = 0;      // |translation| of the composed ring before ...
  double initial_rotation_error_rad = 0;       // ... and its rotation angle
  double final_translation_error_m = 0;        // after
  double final_rotation_error_rad = 0;
  double cost = 0;                             // sum_k delta_k^T S_k^-1 delta_k
  int iterations = 0;
};

// The seed's form: `ring` T_1 ... T_m (m >= 2) should compose to identity, T_1 T_2 ... T_m = I;
// `covariance[k]` (symmetric positive definite, (t, r) order) is T_k's uncertainty.
ConstrainedClosureResult EnforceLoopConstraint(const std::vector<geometry::Rigid3d>& ring,
                                               const std::vector<Covariance6d>& covariance,
                                               const ConstrainedClosureOptions& options);

// Parallel to DistributeCycleError (cycle_distribution.h): `ring_world_from_cam` v_0 ... v_n as
// estimated (n >= 1), `world_from_last_measured` (R_b, t_b) the loop's pose of v_n.
// `odometry_covariance[k]` is that of v_k^-1 v_{k+1} (n of them), `loop_covariance` that of the
// loop edge v_n^-1 v_0 as measured. v_0 stays fixed; the other poses are re-chained from the
// corrected relative transforms (v_n lands on the measurement as far as the loop covariance
// is small compared with the odometry's).
ConstrainedClosureResult ConstrainedClosure(const std::vector<geometry::Rigid3d>& ring_world_from_cam,
                                            const geometry::Rigid3d& world_from_last_measured,
                                            const std::vector<Covariance6d>& odometry_covariance,
                                            const Covariance6d& loop_covariance, const ConstrainedClosureOptions& options);

// Diagonal covariance with these standard deviations (m, rad), (t, r) order.
Covariance6d DiagonalCovariance(double sigma_translation_m, double sigma_rotation_rad);

}  // namespace loopbench::closing
