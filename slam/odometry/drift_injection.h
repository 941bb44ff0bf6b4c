// Injected odometry drift, for experiments on loop detection under a known error: the seed's
// voting needs a pose estimate good enough for the map's projections to land, seed 001's
// appearance detector needs none. With a yaw rate set, every tracked frame turns the current pose
// and the local map together about the world's vertical axis through the camera by
// yaw_deg_per_m times the distance moved, as if the odometry had mis-measured that rotation:
// the error is consistent (the map built afterwards agrees with it), so it accumulates as real
// drift does, and only loop closing can remove it.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "slam/geometry/rigid3.h"

namespace loopbench::odometry {

struct DriftInjectionOptions {
  // Heading error added per metre travelled (deg/m); 0 (the default) injects nothing. The office
  // odometry drifts about 0.3 deg/m by itself; voting stops finding loops beyond ~20 deg of error.
  double yaw_deg_per_m = 0;
  // World axis the heading turns about (the datasets' worlds are z-up).
  double axis_x = 0, axis_y = 0, axis_z = 1;

  bool active() const { return yaw_deg_per_m != 0; }
  void Check() const;
};

// Path "odometry.drift"; unknown keys are errors; checked.
DriftInjectionOptions ReadDriftInjectionOptions(const nlohmann::json& object, const std::string& source);
nlohmann::json ToJson(const DriftInjectionOptions& options);

// The world motion that injects the drift of a step of `distance_m` ending at `world_from_cam`:
// a rotation by yaw_deg_per_m * distance_m about the axis through the camera centre.
geometry::Rigid3d DriftStep(const DriftInjectionOptions& options, const geometry::Rigid3d& world_from_cam,
                            double distance_m);

}  // namespace loopbench::odometry
