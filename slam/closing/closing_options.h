// Options of loop closing (JSON path "closing").
#pragma once

#include <nlohmann/json.hpp>
#include <string>

namespace loopbench::closing {

struct ClosingOptions {
  // false = loops are detected and verified (loops.json) but the map is never corrected.
  bool enabled = true;
  // "cycle": seed 000's equal distribution of the cycle error (eq. 10-11, cycle_distribution.h);
  // "pose_graph": Ceres optimisation of the ring with the loop edge (pose_graph.h);
  // "constrained": seed 001's constrained optimisation (constrained_closure.h). The sigmas below
  // weigh the edges of both.
  std::string method = "cycle";
  // Where the ring of a closing starts: "since_last_closing" = at the later of the revisited
  // keyframe and the newest keyframe at the previous closing, so that only the drift gathered
  // since then is spread and the map already made consistent stays fixed (closing at every
  // revisit frame otherwise re-warps earlier laps by each loop's centimetres of noise);
  // "revisited" = seed 000's ring, from the revisited keyframe to now; "auto" = since_last_closing
  // for cycle and pose_graph, revisited for constrained, the better of the two for each on the
  // office 5 laps at 4 spp with the loop sigmas below (closed ATE / recall of revisit frames:
  // cycle 0.026 m / 82 % against 0.033 m; pose_graph 0.046 m / 52 % against 0.096 m / 54 %;
  // constrained 0.039 m / 71 % against 0.150 m / 23 %).
  std::string ring_start = "auto";
  // ring_start with "auto" resolved for `method`.
  std::string ResolvedRingStart() const;
  // Pose graph and constrained: standard deviation of each odometry edge between consecutive
  // ring nodes (m, deg), used as its information matrix while the odometry reports no
  // covariance; equal on every edge, so the error spreads evenly as in the seed. The ratio
  // decides how a loop error is split between turning and shifting the ring: on the office run
  // 5 mm / 0.5 deg gave an ATE after closing of 0.082 m, 10 mm / 0.1 deg 0.16 m (the office
  // odometry drifts more in heading than in position).
  double odometry_sigma_m = 0.005;
  double odometry_sigma_deg = 0.5;
  // Pose graph and constrained: standard deviation of the loop edge (m, deg): what the accepted
  // loop poses achieve against ground truth on the office 5 laps (median error 0.017 m and
  // 0.22 deg, 90th percentile 0.037 m and 0.61 deg). The earlier 1 mm / 0.01 deg treated each
  // loop pose as exact and pinned the ring to its error: pose_graph 0.081 m and 47 %, constrained
  // 0.048 m and 62 % (closed ATE, recall), against 0.046 m / 52 % and 0.039 m / 71 % now.
  double loop_sigma_m = 0.02;
  double loop_sigma_deg = 0.25;
  // Pose graph: Levenberg-Marquardt iterations at most.
  int max_iterations = 100;

  // InputError naming the field for a value out of range.
  void Check() const;
};

// Path "closing"; null keeps the defaults; unknown keys are errors; checked.
ClosingOptions ReadClosingOptions(const nlohmann::json& object, const std::string& source);
nlohmann::json ToJson(const ClosingOptions& options);

}  // namespace loopbench::closing
