#include "slam/closing/constrained_closure.h"

#include <Eigen/Cholesky>
#include <Eigen/Dense>
#include <cmath>

#include "slam/closing/cycle_distribution.h"
#include "slam/io/error.h"

namespace loopbench::closing {
namespace {

using Vector6d = Eigen::Matrix<double, 6, 1>;

geometry::Rigid3d Perturb(const geometry::Rigid3d& transform, const Vector6d& delta) {
  return transform * geometry::Rigid3d(ExpRotation(delta.tail<3>()), delta.head<3>());
}

// g(delta): translation and rotation vector of T*_1 ... T*_m.
Vector6d Constraint(const std::vector<geometry::Rigid3d>& ring, const std::vector<Vector6d>& delta) {
  geometry::Rigid3d product;
  for (size_t k = 0; k < ring.size(); ++k) product = product * Perturb(ring[k], delta[k]);
  Vector6d g;
  g << product.translation, LogRotation(product.rotation);
  return g;
}

bool Converged(const Vector6d& g, double tolerance) {
  return g.head<3>().norm() < tolerance && g.tail<3>().norm() < tolerance;
}

}  // namespace

void ConstrainedClosureOptions::Check() const {
  if (max_iterations < 1) throw InputError("options", "closing.constrained.max_iterations", "expected an integer >= 1");
  if (!(tolerance > 0)) throw InputError("options", "closing.constrained.tolerance", "expected a value > 0");
  if (!(jacobian_step > 0 && jacobian_step < 0.1)) {
    throw InputError("options", "closing.constrained.jacobian_step", "expected a value in (0, 0.1)");
  }
}

Covariance6d DiagonalCovariance(double sigma_translation_m, double sigma_rotation_rad) {
  Vector6d d;
  d << Eigen::Vector3d::Constant(sigma_translation_m * sigma_translation_m),
      Eigen::Vector3d::Constant(sigma_rotation_rad * sigma_rotation_rad);
  return d.asDiagonal();
}

ConstrainedClosureResult EnforceLoopConstraint(const std::vector<geometry::Rigid3d>& ring,
                                               const std::vector<Covariance6d>& covariance,
                                               const ConstrainedClosureOptions& options) {
  options.Check();
  ConstrainedClosureResult result;
  const int m = static_cast<int>(ring.size());
  if (m < 2) {
    result.message = "a ring needs at least two transforms";
    return result;
  }
  if (covariance.size() != ring.size()) {
    result.message = "one covariance per transform expected";
    return result;
  }
  std::vector<Eigen::Matrix<double, 6, 6>> information(m);
  for (int k = 0; k < m; ++k) {
    Eigen::LLT<Covariance6d> llt(0.5 * (covariance[k] + covariance[k].transpose()));
    if (llt.info() != Eigen::Success) {
      result.message = "covariance " + std::to_string(k) + " is not positive definite";
      return result;
    }
    information[k] = llt.solve(Covariance6d::Identity());
  }
  std::vector<Vector6d> delta(m, Vector6d::Zero());
  Vector6d g = Constraint(ring, delta);
  result.initial_translation_error_m = g.head<3>().norm();
  result.initial_rotation_error_rad = g.tail<3>().norm();
  const int dims = 6 * m;
  Eigen::MatrixXd jacobian(6, dims);
  for (result.iterations = 0; result.iterations < options.max_iterations && !Converged(g, options.tolerance);
       ++result.iterations) {
    // Central differences, one coordinate of one transform at a time.
    for (int k = 0; k < m; ++k) {
      for (int c = 0; c < 6; ++c) {
        const double saved = delta[k](c);
        delta[k](c) = saved + options.jacobian_step;
        const Vector6d plus = Constraint(ring, delta);
        delta[k](c) = saved - options.jacobian_step;
        const Vector6d minus = Constraint(ring, delta);
        delta[k](c) = saved;
        jacobian.col(6 * k + c) = (plus - minus) / (2 * options.jacobian_step);
      }
    }
    // delta = S J^T (J S J^T)^-1 (J delta0 - g0), with S block-diagonal.
    Eigen::MatrixXd s_jt(dims, 6);
    Eigen::VectorXd delta0(dims);
    for (int k = 0; k < m; ++k) {
      s_jt.middleRows<6>(6 * k) = covariance[k] * jacobian.middleCols<6>(6 * k).transpose();
      delta0.segment<6>(6 * k) = delta[k];
    }
    const Eigen::Matrix<double, 6, 6> jsjt = jacobian * s_jt;
    const Vector6d rhs = jacobian * delta0 - g;
    const Eigen::VectorXd next = s_jt * jsjt.ldlt().solve(rhs);
    if (!next.allFinite()) {
      result.message = "the linearised constraint is singular";
      return result;
    }
    for (int k = 0; k < m; ++k) delta[k] = next.segment<6>(6 * k);
    g = Constraint(ring, delta);
  }
  result.final_translation_error_m = g.head<3>().norm();
  result.final_rotation_error_rad = g.tail<3>().norm();
  for (int k = 0; k < m; ++k) {
    result.relative.push_back(Perturb(ring[k], delta[k]));
    result.cost += delta[k].dot(information[k] * delta[k]);
  }
  result.delta = std::move(delta);
  result.success = Converged(g, options.tolerance);
  result.message = result.success ? "the ring composes to identity"
                                  : "no convergence in " + std::to_string(options.max_iterations) + " iterations";
  return result;
}

ConstrainedClosureResult ConstrainedClosure(const std::vector<geometry::Rigid3d>& ring_world_from_cam,
                                            const geometry::Rigid3d& world_from_last_measured,
                                            const std::vector<Covariance6d>& odometry_covariance,
                                            const Covariance6d& loop_covariance, const ConstrainedClosureOptions& options) {
  ConstrainedClosureResult result;
  const size_t n = ring_world_from_cam.size() > 0 ? ring_world_from_cam.size() - 1 : 0;
  if (n < 1) {
    result.message = "a ring needs at least two poses";
    return result;
  }
  if (odometry_covariance.size() != n) {
    result.message = "one odometry covariance per ring edge expected";
    return result;
  }
  std::vector<geometry::Rigid3d> ring;
  for (size_t k = 0; k < n; ++k) ring.push_back(ring_world_from_cam[k].Inverse() * ring_world_from_cam[k + 1]);
  ring.push_back(world_from_last_measured.Inverse() * ring_world_from_cam[0]);  // the loop edge v_n -> v_0
  std::vector<Covariance6d> covariance = odometry_covariance;
  covariance.push_back(loop_covariance);
  result = EnforceLoopConstraint(ring, covariance, options);
  if (!result.success) return result;
  result.world_from_cam = {ring_world_from_cam[0]};
  for (size_t k = 0; k < n; ++k) result.world_from_cam.push_back(result.world_from_cam.back() * result.relative[k]);
  return result;
}

}  // namespace loopbench::closing
