#include "slam/closing/loop_closer.h"

#include <algorithm>
#include <cmath>
#include <unordered_map>

#include "slam/closing/constrained_closure.h"
#include "slam/closing/cycle_distribution.h"
#include "slam/closing/pose_graph.h"
#include "slam/io/error.h"

namespace loopbench::closing {

ClosingResult CloseLoop(odometry::GlobalMap* map, int revisited, const geometry::Rigid3d& world_from_current_vo,
                        const geometry::Rigid3d& world_from_current_loop, const ClosingOptions& options,
                        bool current_is_last_keyframe) {
  LB_CHECK(map != nullptr, "no map");
  options.Check();
  ClosingResult result;
  result.method = options.method;
  const int num_keyframes = static_cast<int>(map->keyframes().size());
  if (revisited < 0 || revisited >= num_keyframes) {
    result.message = "revisited keyframe " + std::to_string(revisited) + " not in the map";
    return result;
  }
  std::vector<geometry::Rigid3d> ring;
  for (int k = revisited; k < num_keyframes; ++k) {
    LB_CHECK(map->keyframes()[static_cast<size_t>(k)].keyframe_index == k, "keyframe index differs from its position");
    result.ring_keyframes.push_back(k);
    ring.push_back(map->keyframes()[static_cast<size_t>(k)].world_from_cam);
  }
  if (current_is_last_keyframe) {
    if (ring.size() < 2) {
      result.message = "the revisited keyframe is the current one";
      return result;
    }
  } else {
    ring.push_back(world_from_current_vo);
  }
  const size_t num_ring_keyframes = result.ring_keyframes.size();
  result.world_from_keyframe_before.assign(ring.begin(), ring.begin() + static_cast<long>(num_ring_keyframes));
  result.rotation_error_deg =
      geometry::RotationAngleRad(world_from_current_loop.rotation * world_from_current_vo.rotation.inverse()) * 180 / M_PI;
  result.translation_error_m = (world_from_current_loop.translation - world_from_current_vo.translation).norm();

  std::vector<geometry::Rigid3d> corrected;
  if (options.method == "cycle") {
    const CycleDistributionResult cycle = DistributeCycleError(ring, world_from_current_loop);
    if (!cycle.success) {
      result.message = cycle.message;
      return result;
    }
    corrected = cycle.world_from_cam;
  } else if (options.method == "constrained") {
    // Seed 001: the ring's relative transforms change as little as their covariances allow,
    // subject to the ring (with the loop's measurement) composing to identity.
    const std::vector<Covariance6d> odometry_covariance(
        ring.size() - 1, DiagonalCovariance(options.odometry_sigma_m, options.odometry_sigma_deg * M_PI / 180));
    const Covariance6d loop_covariance = DiagonalCovariance(options.loop_sigma_m, options.loop_sigma_deg * M_PI / 180);
    const ConstrainedClosureResult constrained =
        ConstrainedClosure(ring, world_from_current_loop, odometry_covariance, loop_covariance, ConstrainedClosureOptions{});
    if (!constrained.success) {
      result.message = "constrained: " + constrained.message;
      return result;
    }
    corrected = constrained.world_from_cam;
  } else {
    std::vector<PoseGraphEdge> edges =
        ChainEdges(ring, DiagonalInformation(options.odometry_sigma_m, options.odometry_sigma_deg * M_PI / 180));
    edges.push_back({0, static_cast<int>(ring.size() - 1), ring[0].Inverse() * world_from_current_loop,
                     DiagonalInformation(options.loop_sigma_m, options.loop_sigma_deg * M_PI / 180)});
    PoseGraphSolverOptions solver;
    solver.max_iterations = options.max_iterations;
    const PoseGraphResult graph = OptimizePoseGraph(ring, edges, {0}, solver);
    result.initial_cost = graph.initial_cost;
    result.final_cost = graph.final_cost;
    if (!graph.success) {
      result.message = "pose graph: " + graph.message;
      return result;
    }
    corrected = graph.world_from_cam;
  }
  result.world_from_keyframe_after.assign(corrected.begin(), corrected.begin() + static_cast<long>(num_ring_keyframes));
  result.world_from_current = corrected.back();

  result.landmarks_moved = ApplyClosing(result, map);
  result.success = true;
  return result;
}

int ApplyClosing(const ClosingResult& closing, odometry::GlobalMap* map) {
  LB_CHECK(map != nullptr, "no map");
  const int moved = CorrectLandmarks(closing, &map->mutable_landmarks());
  auto& keyframes = map->mutable_keyframes();
  for (size_t i = 0; i < closing.ring_keyframes.size(); ++i) {
    keyframes[static_cast<size_t>(closing.ring_keyframes[i])].world_from_cam = closing.world_from_keyframe_after[i];
  }
  return moved;
}


int MoveSegment(odometry::GlobalMap* map, int first_keyframe, const geometry::Rigid3d& world_from_segment,
                std::vector<odometry::Landmark>* local_landmarks) {
  LB_CHECK(map != nullptr, "no map");
  auto& keyframes = map->mutable_keyframes();
  for (size_t k = static_cast<size_t>(std::max(0, first_keyframe)); k < keyframes.size(); ++k) {
    keyframes[k].world_from_cam = world_from_segment * keyframes[k].world_from_cam;
  }
  int moved = 0;
  auto move_all = [&](std::vector<odometry::Landmark>* landmarks) {
    for (auto& landmark : *landmarks) {
      if (landmark.keyframe_index < first_keyframe) continue;
      MoveLandmark(world_from_segment, &landmark);
      ++moved;
    }
  };
  move_all(&map->mutable_landmarks());
  if (local_landmarks != nullptr) move_all(local_landmarks);
  return moved;
}

int CorrectLandmarks(const ClosingResult& closing, std::vector<odometry::Landmark>* landmarks) {
  LB_CHECK(landmarks != nullptr, "no landmarks");
  if (closing.ring_keyframes.empty()) return 0;
  const int first = closing.ring_keyframes.front();
  std::vector<geometry::Rigid3d> after_from_before(closing.ring_keyframes.size());
  for (size_t i = 0; i < closing.ring_keyframes.size(); ++i) {
    LB_CHECK(closing.ring_keyframes[i] == first + static_cast<int>(i), "ring keyframes are not consecutive");
    after_from_before[i] = closing.world_from_keyframe_after[i] * closing.world_from_keyframe_before[i].Inverse();
  }
  int moved = 0;
  for (auto& landmark : *landmarks) {
    const int i = landmark.keyframe_index - first;
    if (i < 0 || i >= static_cast<int>(after_from_before.size())) continue;
    MoveLandmark(after_from_before[static_cast<size_t>(i)], &landmark);
    ++moved;
  }
  return moved;
}

}  // namespace loopbench::closing
