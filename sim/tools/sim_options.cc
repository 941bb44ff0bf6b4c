#include "sim/tools/sim_options.h"

#include "slam/io/json_file.h"

namespace loopbench::sim {

SimOptions ReadSimOptions(const nlohmann::json& config, const std::string& source) {
  SimOptions options;
  io::JsonFields fields(config, "", source);
  fields.Read("seed", &options.seed);
  options.rig = ReadRigOptions(fields.Child("rig"), source);
  options.render = ReadRenderOptions(fields.Child("render"), source);
  options.sensor = ReadSensorOptions(fields.Child("sensor"), source);
  // Grey images need only the luminance from the renderer (one channel instead of three).
  options.render.grey_radiance = !options.sensor.rgb;
  fields.Finish();
  return options;
}

nlohmann::json ToJson(const SimOptions& options) {
  return {{"seed", options.seed},
          {"rig", ToJson(options.rig)},
          {"render", ToJson(options.render)},
          {"sensor", ToJson(options.sensor)}};
}

}  // namespace loopbench::sim
