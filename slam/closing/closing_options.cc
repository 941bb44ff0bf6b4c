#include "slam/closing/closing_options.h"

#include "slam/io/error.h"
#include "slam/io/json_file.h"

namespace loopbench::closing {
namespace {

constexpr const char* kPath = "closing";

}  // namespace

void ClosingOptions::Check() const {
  auto fail = [](const char* field, const std::string& expected) {
    throw InputError("options", std::string(kPath) + "." + field, "expected " + expected);
  };
  if (method != "cycle" && method != "pose_graph" && method != "constrained") {
    fail("method", "\"cycle\", \"pose_graph\" or \"constrained\"");
  }
  if (ring_start != "since_last_closing" && ring_start != "revisited" && ring_start != "auto") {
    fail("ring_start", "\"since_last_closing\", \"revisited\" or \"auto\"");
  }
  if (!(odometry_sigma_m > 0)) fail("odometry_sigma_m", "a distance > 0");
  if (!(odometry_sigma_deg > 0)) fail("odometry_sigma_deg", "an angle > 0");
  if (!(loop_sigma_m > 0)) fail("loop_sigma_m", "a distance > 0");
  if (!(loop_sigma_deg > 0)) fail("loop_sigma_deg", "an angle > 0");
  if (max_iterations < 1) fail("max_iterations", "at least 1");
}

std::string ClosingOptions::ResolvedRingStart() const {
  if (ring_start != "auto") return ring_start;
  return method == "constrained" ? "revisited" : "since_last_closing";
}

ClosingOptions ReadClosingOptions(const nlohmann::json& object, const std::string& source) {
  ClosingOptions options;
  if (object.is_null()) return options;
  io::JsonFields fields(object, kPath, source);
  fields.Read("enabled", &options.enabled);
  fields.Read("method", &options.method);
  fields.Read("ring_start", &options.ring_start);
  fields.Read("odometry_sigma_m", &options.odometry_sigma_m);
  fields.Read("odometry_sigma_deg", &options.odometry_sigma_deg);
  fields.Read("loop_sigma_m", &options.loop_sigma_m);
  fields.Read("loop_sigma_deg", &options.loop_sigma_deg);
  fields.Read("max_iterations", &options.max_iterations);
  fields.Finish();
  io::CheckOptionsFrom(options, source);
  return options;
}

nlohmann::json ToJson(const ClosingOptions& o) {
  return {{"enabled", o.enabled},
          {"method", o.method},
          {"ring_start", o.ring_start},
          {"odometry_sigma_m", o.odometry_sigma_m},
          {"odometry_sigma_deg", o.odometry_sigma_deg},
          {"loop_sigma_m", o.loop_sigma_m},
          {"loop_sigma_deg", o.loop_sigma_deg},
          {"max_iterations", o.max_iterations}};
}

}  // namespace loopbench::closing
