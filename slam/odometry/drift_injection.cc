#include "slam/odometry/drift_injection.h"

#include <cmath>

#include "slam/io/error.h"
#include "slam/io/json_file.h"

namespace loopbench::odometry {
namespace {
constexpr const char* kPath = "odometry.drift";
}  // namespace

void DriftInjectionOptions::Check() const {
  auto fail = [](const char* field, const std::string& expected) {
    throw InputError("options", std::string(kPath) + "." + field, "expected " + expected);
  };
  if (!std::isfinite(yaw_deg_per_m) || std::abs(yaw_deg_per_m) > 90) fail("yaw_deg_per_m", "a rate in [-90, 90] deg/m");
  if (!(std::isfinite(axis_x) && std::isfinite(axis_y) && std::isfinite(axis_z)) ||
      std::hypot(axis_x, axis_y, axis_z) < 1e-9) {
    fail("axis_x", "a finite, non-zero axis (axis_x, axis_y, axis_z)");
  }
}

DriftInjectionOptions ReadDriftInjectionOptions(const nlohmann::json& object, const std::string& source) {
  DriftInjectionOptions options;
  if (object.is_null()) return options;
  io::JsonFields fields(object, kPath, source);
  fields.Read("yaw_deg_per_m", &options.yaw_deg_per_m);
  fields.Read("axis_x", &options.axis_x);
  fields.Read("axis_y", &options.axis_y);
  fields.Read("axis_z", &options.axis_z);
  fields.Finish();
  io::CheckOptionsFrom(options, source);
  return options;
}

nlohmann::json ToJson(const DriftInjectionOptions& o) {
  return {{"yaw_deg_per_m", o.yaw_deg_per_m}, {"axis_x", o.axis_x}, {"axis_y", o.axis_y}, {"axis_z", o.axis_z}};
}

geometry::Rigid3d DriftStep(const DriftInjectionOptions& options, const geometry::Rigid3d& world_from_cam,
                            double distance_m) {
  const double angle_rad = options.yaw_deg_per_m * distance_m * M_PI / 180.0;
  const Eigen::Vector3d axis = Eigen::Vector3d(options.axis_x, options.axis_y, options.axis_z).normalized();
  const Eigen::Quaterniond rotation(Eigen::AngleAxisd(angle_rad, axis));
  // x' = R (x - c) + c: the camera centre c stays where it is.
  const Eigen::Vector3d& centre = world_from_cam.translation;
  return geometry::Rigid3d(rotation, centre - rotation * centre);
}

}  // namespace loopbench::odometry
