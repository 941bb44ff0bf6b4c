#include "slam/odometry/window_bundle.h"

#include <ceres/ceres.h>
#include <ceres/normal_prior.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <memory>
#include <unordered_map>

#include "slam/io/error.h"
#include "slam/io/json_file.h"

namespace loopbench::odometry {
namespace {

constexpr const char* kPath = "odometry.window";
// Observations this close to the camera plane (m, in the camera frame) would make the
// projection ill-conditioned; they are left out of the window.
constexpr double kMinDepthM = 1e-3;

// Left (u, v) and, with `stereo`, right u of a world point seen from cam_from_world (px).
struct StereoProjectionCost {
  double u_px, v_px, right_u_px;
  double fx, fy, cx, cy, baseline_m;
  template <typename T>
  bool Project(const T* rotation, const T* translation, const T* point, T* projected) const {
    const Eigen::Map<const Eigen::Quaternion<T>> q(rotation);
    const Eigen::Map<const Eigen::Matrix<T, 3, 1>> t(translation), x(point);
    const Eigen::Matrix<T, 3, 1> p = q * x + t;
    if (!(p.z() > T(kMinDepthM))) return false;
    const T inv_z = T(1) / p.z();
    projected[0] = T(fx) * p.x() * inv_z + T(cx);
    projected[1] = T(fy) * p.y() * inv_z + T(cy);
    projected[2] = T(fx) * (p.x() - T(baseline_m)) * inv_z + T(cx);
    return true;
  }
};

// kResiduals = 3: left (u, v) and right u; 2: left only (the right image did not match).
template <int kResiduals>
struct ProjectionResidual : StereoProjectionCost {
  template <typename T>
  bool operator()(const T* rotation, const T* translation, const T* point, T* residual) const {
    T projected[3];
    if (!Project(rotation, translation, point, projected)) return false;
    const double observed[3] = {u_px, v_px, right_u_px};
    for (int k = 0; k < kResiduals; ++k) residual[k] = projected[k] - T(observed[k]);
    return true;
  }
};

bool HasDisparity(const WindowObservation& observation) {
  return std::isfinite(observation.disparity_px) && observation.disparity_px > 0;
}

// The projection's residual (projected - observed) and Jacobian with respect to the world point.
// Rows: left u, left v, right u; `rows` is 3 with a disparity, else 2.
struct Linearization {
  Eigen::Matrix3d jacobian = Eigen::Matrix3d::Zero();
  Eigen::Vector3d residual = Eigen::Vector3d::Zero();
  int rows = 0;
};

bool Linearize(const geometry::StereoRig& rig, const geometry::Rigid3d& cam_from_world,
               const WindowObservation& observation, const Eigen::Vector3d& point_in_world, Linearization* out) {
  const Eigen::Vector3d p = cam_from_world * point_in_world;
  if (!(p.z() > kMinDepthM)) return false;
  const geometry::PinholeCamera& camera = rig.camera;
  const double inv_z = 1.0 / p.z();
  Eigen::Matrix3d d_projection_d_point;
  d_projection_d_point << camera.fx_px * inv_z, 0, -camera.fx_px * p.x() * inv_z * inv_z,  //
      0, camera.fy_px * inv_z, -camera.fy_px * p.y() * inv_z * inv_z,                       //
      camera.fx_px * inv_z, 0, -camera.fx_px * (p.x() - rig.baseline_m) * inv_z * inv_z;
  out->jacobian = d_projection_d_point * cam_from_world.RotationMatrix();
  out->residual << camera.fx_px * p.x() * inv_z + camera.cx_px - observation.left_px.x,
      camera.fy_px * p.y() * inv_z + camera.cy_px - observation.left_px.y,
      camera.fx_px * (p.x() - rig.baseline_m) * inv_z + camera.cx_px -
          (observation.left_px.x - observation.disparity_px);
  out->rows = HasDisparity(observation) ? 3 : 2;
  if (out->rows == 2) {
    out->jacobian.row(2).setZero();
    out->residual[2] = 0;
  }
  return true;
}

// The prior (H, b) as a residual A (x - x0) with A^T A = H and H x0 = b on H's range (H may
// be rank-deficient when only left-image observations formed it); nullptr for no prior.
ceres::CostFunction* MakePrior(const Landmark& landmark) {
  const Eigen::Matrix3d& information = landmark.prior_information;
  if (information.isZero(0)) return nullptr;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(information);
  const Eigen::Vector3d& values = eigen.eigenvalues();  // ascending
  const double largest = values[2];
  if (!(largest > 0)) return nullptr;
  int kept = 0;
  Eigen::Matrix3d a = Eigen::Matrix3d::Zero();
  Eigen::Vector3d x0 = Eigen::Vector3d::Zero();
  for (int k = 2; k >= 0; --k) {
    if (!(values[k] > 1e-9 * largest)) break;
    const Eigen::Vector3d v = eigen.eigenvectors().col(k);
    a.row(kept) = std::sqrt(values[k]) * v.transpose();
    x0 += v * (v.dot(landmark.prior_information_vector) / values[k]);  // pseudo-inverse
    ++kept;
  }
  return new ceres::NormalPrior(a.topRows(kept), x0);
}

// The prior of one linearised observation (Linearize at the landmark's current point).
void AddLinearizationToPrior(const Linearization& linear, Landmark* landmark) {
  // Gauss-Newton on this one observation about the current point x0: the residual
  // r(x) ~ r0 + J (x - x0), so its quadratic is (x - x0)^T J^T J (x - x0) + 2 r0^T J (x - x0),
  // i.e. information J^T J and information vector J^T J x0 - J^T r0.
  const Eigen::Matrix3d jtj = linear.jacobian.transpose() * linear.jacobian;
  landmark->prior_information += jtj;
  landmark->prior_information_vector +=
      jtj * landmark->point_in_world - linear.jacobian.transpose() * linear.residual;
}

}  // namespace

void WindowBundleOptions::Check() const {
  auto fail = [](const char* field, const std::string& expected) {
    throw InputError("options", std::string(kPath) + "." + field, "expected " + expected);
  };
  if (num_frames < 2 || num_frames > 50) fail("num_frames", "a frame count in [2, 50]");
  if (max_iterations < 1) fail("max_iterations", "at least 1");
  if (!(huber_px > 0)) fail("huber_px", "a scale > 0");
  if (!(max_prior_error_px > 0)) fail("max_prior_error_px", "a distance > 0");
}

WindowBundleOptions ReadWindowBundleOptions(const nlohmann::json& object, const std::string& source) {
  WindowBundleOptions options;
  if (object.is_null()) return options;
  io::JsonFields fields(object, kPath, source);
  fields.Read("enabled", &options.enabled);
  fields.Read("num_frames", &options.num_frames);
  fields.Read("max_iterations", &options.max_iterations);
  fields.Read("huber_px", &options.huber_px);
  fields.Read("max_prior_error_px", &options.max_prior_error_px);
  fields.Finish();
  io::CheckOptionsFrom(options, source);
  return options;
}

nlohmann::json ToJson(const WindowBundleOptions& o) {
  return {{"enabled", o.enabled},
          {"num_frames", o.num_frames},
          {"max_iterations", o.max_iterations},
          {"huber_px", o.huber_px},
          {"max_prior_error_px", o.max_prior_error_px}};
}

void AddObservationToPrior(const geometry::StereoRig& rig, const geometry::Rigid3d& cam_from_world,
                           const WindowObservation& observation, Landmark* landmark) {
  Linearization linear;
  if (Linearize(rig, cam_from_world, observation, landmark->point_in_world, &linear)) {
    AddLinearizationToPrior(linear, landmark);
  }
}

WindowBundle::WindowBundle(const geometry::StereoRig& rig, const WindowBundleOptions& options)
    : rig_(rig), options_(options) {
  options_.Check();
}

void WindowBundle::AddFrame(WindowFrame frame, LocalMap* local) {
  LB_CHECK(local != nullptr, "no local map");
  if (static_cast<int>(frames_.size()) >= options_.num_frames) {
    const WindowFrame& oldest = frames_.front();
    std::unordered_map<std::int64_t, size_t> local_index;
    for (size_t i = 0; i < local->landmarks.size(); ++i) local_index[local->landmarks[i].id] = i;
    const geometry::Rigid3d cam_from_world = oldest.world_from_cam.Inverse();
    const double max_error_sq = options_.max_prior_error_px * options_.max_prior_error_px;
    for (const WindowObservation& observation : oldest.observations) {
      const auto found = local_index.find(observation.landmark_id);
      if (found == local_index.end()) continue;
      Landmark& landmark = local->landmarks[found->second];
      Linearization linear;
      if (!Linearize(rig_, cam_from_world, observation, landmark.point_in_world, &linear)) continue;
      if (linear.residual.squaredNorm() > max_error_sq) continue;
      AddLinearizationToPrior(linear, &landmark);
    }
    frames_.erase(frames_.begin());
  }
  frames_.push_back(std::move(frame));
}

WindowBundleResult WindowBundle::Optimize(LocalMap* local, GlobalMap* global) {
  LB_CHECK(local != nullptr && global != nullptr, "no map");
  WindowBundleResult result;
  result.num_frames = static_cast<int>(frames_.size());
  if (frames_.size() < 2) return result;

  // Parameters: per frame cam_from_world as quaternion (x, y, z, w) and translation.
  struct PoseBlock {
    Eigen::Quaterniond rotation;
    Eigen::Vector3d translation;
  };
  std::vector<PoseBlock> poses(frames_.size());
  for (size_t f = 0; f < frames_.size(); ++f) {
    const geometry::Rigid3d cam_from_world = frames_[f].world_from_cam.Inverse();
    poses[f] = {cam_from_world.rotation, cam_from_world.translation};
  }
  std::unordered_map<std::int64_t, size_t> local_index;
  for (size_t i = 0; i < local->landmarks.size(); ++i) local_index[local->landmarks[i].id] = i;
  // Points, one block per landmark seen in the window: free when in the local map, else fixed.
  std::unordered_map<std::int64_t, size_t> point_index;
  std::vector<Eigen::Vector3d> points;
  std::vector<std::int64_t> point_ids;
  const auto& global_landmarks = global->landmarks();

  ceres::Problem::Options problem_options;
  problem_options.manifold_ownership = ceres::TAKE_OWNERSHIP;
  ceres::Problem problem(problem_options);
  const geometry::PinholeCamera& camera = rig_.camera;
  std::vector<std::pair<size_t, size_t>> pending;  // (frame, observation) accepted into the problem
  for (size_t f = 0; f < frames_.size(); ++f) {
    const geometry::Rigid3d cam_from_world = frames_[f].world_from_cam.Inverse();
    for (size_t o = 0; o < frames_[f].observations.size(); ++o) {
      const WindowObservation& observation = frames_[f].observations[o];
      const std::int64_t id = observation.landmark_id;
      if (!point_index.contains(id)) {
        const auto in_local = local_index.find(id);
        Eigen::Vector3d point;
        if (in_local != local_index.end()) {
          point = local->landmarks[in_local->second].point_in_world;
        } else if (id >= 0 && id < static_cast<std::int64_t>(global_landmarks.size())) {
          point = global_landmarks[static_cast<size_t>(id)].point_in_world;
        } else {
          continue;
        }
        point_index[id] = points.size();
        points.push_back(point);
        point_ids.push_back(id);
      }
      if (!((cam_from_world * points[point_index[id]]).z() > kMinDepthM)) continue;
      pending.emplace_back(f, o);
    }
  }
  if (points.empty()) return result;
  // `points` no longer grows: the blocks' addresses are stable from here on.
  for (const auto& [f, o] : pending) {
    const WindowObservation& observation = frames_[f].observations[o];
    double* point = points[point_index[observation.landmark_id]].data();
    StereoProjectionCost base{observation.left_px.x, observation.left_px.y,
                              observation.left_px.x - observation.disparity_px,
                              camera.fx_px, camera.fy_px, camera.cx_px, camera.cy_px, rig_.baseline_m};
    ceres::CostFunction* cost =
        HasDisparity(observation)
            ? static_cast<ceres::CostFunction*>(
                  new ceres::AutoDiffCostFunction<ProjectionResidual<3>, 3, 4, 3, 3>(new ProjectionResidual<3>{base}))
            : new ceres::AutoDiffCostFunction<ProjectionResidual<2>, 2, 4, 3, 3>(new ProjectionResidual<2>{base});
    problem.AddResidualBlock(cost, new ceres::HuberLoss(options_.huber_px), poses[f].rotation.coeffs().data(),
                             poses[f].translation.data(), point);
    ++result.num_observations;
  }
  for (size_t f = 0; f < frames_.size(); ++f) {
    double* rotation = poses[f].rotation.coeffs().data();
    if (!problem.HasParameterBlock(rotation)) continue;
    problem.SetManifold(rotation, new ceres::EigenQuaternionManifold);
    if (f == 0) {  // the gauge
      problem.SetParameterBlockConstant(rotation);
      problem.SetParameterBlockConstant(poses[f].translation.data());
    }
  }
  for (size_t p = 0; p < points.size(); ++p) {
    double* point = points[p].data();
    if (!problem.HasParameterBlock(point)) continue;
    const auto in_local = local_index.find(point_ids[p]);
    if (in_local == local_index.end()) {
      problem.SetParameterBlockConstant(point);
      continue;
    }
    ++result.num_landmarks;
    if (ceres::CostFunction* prior = MakePrior(local->landmarks[in_local->second])) {
      problem.AddResidualBlock(prior, nullptr, point);
    }
  }

  ceres::Solver::Options solver;
  solver.linear_solver_type = ceres::DENSE_SCHUR;
  solver.max_num_iterations = options_.max_iterations;
  solver.num_threads = 1;  // deterministic, and the window is small
  solver.logging_type = ceres::SILENT;
  solver.minimizer_progress_to_stdout = false;
  ceres::Solver::Summary summary;
  ceres::Solve(solver, &problem, &summary);
  result.initial_cost = summary.initial_cost;
  result.final_cost = summary.final_cost;
  if (!summary.IsSolutionUsable() || !(summary.final_cost <= summary.initial_cost)) return result;

  for (size_t f = 1; f < frames_.size(); ++f) {
    const geometry::Rigid3d cam_from_world(poses[f].rotation.normalized(), poses[f].translation);
    frames_[f].world_from_cam = cam_from_world.Inverse();
    const int k = frames_[f].keyframe_index;
    if (k >= 0 && k < static_cast<int>(global->keyframes().size())) {
      global->mutable_keyframes()[static_cast<size_t>(k)].world_from_cam = frames_[f].world_from_cam;
    }
  }
  for (size_t p = 0; p < points.size(); ++p) {
    const auto in_local = local_index.find(point_ids[p]);
    if (in_local == local_index.end()) continue;
    local->landmarks[in_local->second].point_in_world = points[p];
    global->UpdatePoint(point_ids[p], points[p]);
  }
  result.optimized = true;
  return result;
}

}  // namespace loopbench::odometry
