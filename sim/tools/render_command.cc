#include "sim/tools/render_command.h"

#include <cstdio>
#include <future>
#include <iostream>

#include "sim/render/stereo_renderer.h"
#include "sim/scene/scene_loader.h"
#include "sim/sensor/sensor_model.h"
#include "sim/tools/motion_blur.h"
#include "sim/tools/sim_options.h"
#include "slam/io/version.h"
#include "sim/trajectory/trajectory.h"
#include "slam/io/dataset.h"
#include "slam/io/error.h"
#include "slam/io/json_file.h"
#include "slam/io/progress.h"
#include "slam/io/sha256.h"

namespace loopbench::sim {
namespace {

// Precedence, lowest first: built-in defaults, the trajectory script's "rig" block, --config, --set.
SimOptions EffectiveOptions(const RenderCommandArgs& args, const nlohmann::json& rig_defaults) {
  nlohmann::json config = io::LoadConfig(args.config_file, args.overrides);
  std::string source = args.config_file.empty() ? std::string("--set") : args.config_file.string() + " / --set";
  if (!rig_defaults.is_null()) {
    nlohmann::json merged = {{"rig", rig_defaults}};
    merged.merge_patch(config);
    config = merged;
    source += " / " + args.trajectory_file.string() + " (rig)";
  }
  SimOptions options = ReadSimOptions(config, source);
  if (args.seed) options.seed = *args.seed;
  if (args.threads) {
    if (*args.threads < 0) throw InputError("--threads", "", "expected 0 (all cores) or a positive thread count");
    options.render.threads = *args.threads;
  }
  return options;
}

nlohmann::json FileIdentity(const std::filesystem::path& file) {
  return {{"file", file.string()}, {"sha256", io::Sha256HexOfFile(file)}};
}

}  // namespace

void RunRenderCommand(const RenderCommandArgs& args) {
  // Everything that can be wrong with the input is checked before the output folder is touched.
  // The seed does not depend on the rig, so a first read gives the seed the trajectory needs.
  const std::uint64_t seed = EffectiveOptions(args, nullptr).seed;
  Trajectory trajectory = LoadTrajectory(args.trajectory_file, seed);
  const SimOptions options = EffectiveOptions(args, trajectory.rig_defaults);
  const Scene scene = LoadScene(args.scene_file, options.seed);
  if (args.frames) {
    if (*args.frames < 1) throw InputError("--frames", "", "expected a positive frame count");
    if (static_cast<std::size_t>(*args.frames) < trajectory.frames.size()) trajectory.frames.resize(*args.frames);
  }
  const int num_frames = static_cast<int>(trajectory.frames.size());
  const geometry::StereoRig rig = options.rig.ToStereoRig();

  // The identity of a render: a resume must continue exactly this one. Thread count is left
  // out on purpose: it does not change a single output bit.
  nlohmann::json options_json = ToJson(options);
  options_json["render"].erase("threads");
  const nlohmann::json generator = {{"tool", "loopbench-sim"},
                                    {"version", kLoopbenchVersion},
                                    {"scene", FileIdentity(args.scene_file)},
                                    {"trajectory", FileIdentity(args.trajectory_file)},
                                    {"seed", options.seed},
                                    {"frames", num_frames},
                                    {"options", options_json}};
  const auto mode = args.force ? io::DatasetWriter::Mode::kForce
                    : args.resume ? io::DatasetWriter::Mode::kResume
                                  : io::DatasetWriter::Mode::kNew;
  io::DatasetWriter writer(args.out_folder, mode, generator);

  const StereoRenderer renderer(scene, rig, options.render);
  const SensorModel sensor(options.sensor);
  io::ProgressLine progress("render", num_frames);
  int rendered = 0, kept = 0;
  // A pipeline of two: while frame i is rendered (on all cores), frame i - 1 goes through the
  // sensor model and is encoded and written on another thread. Writing was about half of a
  // frame's time at 640x480 (PNG and EXR compression). Two view buffers alternate, so the
  // writer reads one while the renderer fills the other; frames are written in order, one at a
  // time, and a write error surfaces at the next frame or before dataset.json, never after it.
  StereoRenderer::StereoViews views[2];
  std::future<void> writing;
  int written_up_to = -1;  // the last frame whose write has been joined
  auto join_write = [&] {
    if (!writing.valid()) return;
    writing.get();  // rethrows the writer's error
    progress.Update(written_up_to + 1);
  };
  for (int i = 0; i < num_frames; ++i) {
    if (writer.HasFrame(i)) {
      ++kept;
      if (!writing.valid()) progress.Update(i + 1);
      continue;
    }
    const auto poses = ExposurePoses(trajectory, i, options.sensor);
    StereoRenderer::StereoViews& frame_views = views[rendered % 2];
    if (poses.size() == 1) {
      // Reuses the buffers across frames: fresh images every frame cost a quarter of the render in page faults.
      renderer.RenderStereo(poses.front(), &frame_views);
    } else {
      const geometry::Rigid3d left_from_right = rig.RightFromLeft().Inverse();
      std::vector<geometry::Rigid3d> right_poses;
      for (const auto& world_from_left : poses) right_poses.push_back(world_from_left * left_from_right);
      frame_views.left = renderer.RenderViewBlurred(poses);
      frame_views.right = renderer.RenderViewBlurred(right_poses);
    }
    join_write();
    writing = std::async(std::launch::async, [&writer, &sensor, &options, &frame_views, i] {
      writer.WriteFrame(i, sensor.Apply(frame_views.left.radiance, options.seed, i, 0),
                        sensor.Apply(frame_views.right.radiance, options.seed, i, 1), frame_views.left.depth_m);
    });
    written_up_to = i;
    ++rendered;
    if (args.stop_after_frames && rendered >= *args.stop_after_frames && i + 1 < num_frames) {
      join_write();
      std::printf("stopped after %d new frames as asked; %s is partial: continue with --resume\n", rendered,
                  args.out_folder.string().c_str());
      return;
    }
  }
  join_write();
  const double elapsed_s = progress.ElapsedS();

  io::DatasetInfo info;
  info.generator = generator;
  info.rig = rig;
  info.frame_rate_hz = trajectory.frame_rate_hz;
  info.num_frames = num_frames;
  info.rgb = options.sensor.rgb;
  io::StampedTrajectory groundtruth;
  for (const auto& frame : trajectory.frames) groundtruth.push_back({frame.timestamp_ns, frame.world_from_cam});
  writer.Finish(info, groundtruth);

  std::printf("rendered %d frames (%d kept from an earlier run) at %dx%d in %.1f s (%.2f stereo pairs/s)\n", rendered, kept,
              rig.camera.width_px, rig.camera.height_px, elapsed_s, elapsed_s > 0 ? rendered / elapsed_s : 0.0);
  std::printf("dataset: %s\n", args.out_folder.string().c_str());
}

}  // namespace loopbench::sim
