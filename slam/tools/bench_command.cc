// loopbench-slam bench DATASET [--frames N] [--scale S] [--out FILE.json]
// Time per frame of each front-end stage on a dataset's frames (held in memory, so disk reads
// do not count), side by side with the reference "OpenCV Harris (goodFeaturesToTrack) + 500-point
// pyramidal LK" on the same frames. Single-threaded: cv::setNumThreads(1).
#include <chrono>
#include <cstdio>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include "slam/features/harris.h"
#include "slam/features/klt_tracker.h"
#include "slam/features/stereo_matcher.h"
#include "slam/io/dataset.h"
#include "slam/io/error.h"
#include "slam/io/json_file.h"
#include "slam/pipeline/slam_system.h"
#include "slam/tools/command_registry.h"

namespace loopbench::slam {
namespace {

struct BenchArgs {
  std::string dataset, out, config;
  std::vector<std::string> overrides;
  int frames = 100;
  double scale = 1.0;
};

using Clock = std::chrono::steady_clock;
double Ms(Clock::time_point start) { return std::chrono::duration<double, std::milli>(Clock::now() - start).count(); }

int RunBench(const BenchArgs& args) {
  if (args.frames < 2) throw InputError("--frames", "", "expected at least 2 frames");
  if (!(args.scale > 0 && args.scale <= 4)) throw InputError("--scale", "", "expected a scale in (0, 4]");
  const nlohmann::json config = io::LoadConfig(args.config, args.overrides);
  const pipeline::SlamOptions options = pipeline::ReadSlamOptions(config, args.config.empty() ? "--set" : args.config);
  const io::Dataset dataset = io::Dataset::Open(args.dataset);
  const int n = std::min(args.frames, dataset.num_frames());
  geometry::StereoRig rig = dataset.info().rig;
  std::vector<cv::Mat> lefts, rights;
  for (int i = 0; i < n; ++i) {
    cv::Mat l = dataset.Left(i), r = dataset.Right(i);
    if (args.scale != 1.0) {
      // Scaled copies stand in for a higher-resolution render of the same views.
      cv::resize(l, l, cv::Size(), args.scale, args.scale, cv::INTER_LINEAR);
      cv::resize(r, r, cv::Size(), args.scale, args.scale, cv::INTER_LINEAR);
    }
    lefts.push_back(l);
    rights.push_back(r);
  }
  if (args.scale != 1.0) {
    auto& c = rig.camera;
    c.width_px = lefts[0].cols;
    c.height_px = lefts[0].rows;
    c.fx_px *= args.scale;
    c.fy_px *= args.scale;
    c.cx_px = (c.cx_px + 0.5) * args.scale - 0.5;
    c.cy_px = (c.cy_px + 0.5) * args.scale - 0.5;
  }
  cv::setNumThreads(1);
  const auto& o = options.odometry;
  nlohmann::json stages;
  double harris_ms = 0, corners = 0;
  std::vector<std::vector<cv::Point2f>> all_corners;
  for (int i = 0; i < n; ++i) {
    const auto start = Clock::now();
    all_corners.push_back(features::DetectHarrisCorners(lefts[static_cast<size_t>(i)], o.harris));
    harris_ms += Ms(start);
    corners += static_cast<double>(all_corners.back().size());
  }
  stages["harris"] = {{"ms_per_frame", harris_ms / n}, {"corners_per_frame", corners / n}};
  for (const char* method : {"klt1d", "klt2d", "ncc"}) {
    features::StereoMatchOptions stereo = o.stereo;
    stereo.method = method;
    double ms = 0, valid = 0;
    for (int i = 0; i < n; ++i) {
      const auto start = Clock::now();
      const auto matches = features::MatchStereo(lefts[static_cast<size_t>(i)], rights[static_cast<size_t>(i)],
                                                 all_corners[static_cast<size_t>(i)], stereo);
      ms += Ms(start);
      for (const auto& m : matches) valid += m.valid;
    }
    stages[std::string("stereo_") + method] = {{"ms_per_frame", ms / n}, {"matched_per_frame", valid / n}};
  }
  {
    double ms = 0, tracked = 0;
    features::TrackingImage previous = features::PrepareTrackingImage(lefts[0], o.tracking);
    for (int i = 1; i < n; ++i) {
      const auto start = Clock::now();
      features::TrackingImage current = features::PrepareTrackingImage(lefts[static_cast<size_t>(i)], o.tracking);
      tracked += features::TrackPoints(previous, current, all_corners[static_cast<size_t>(i - 1)], o.tracking).num_valid;
      ms += Ms(start);
      previous = std::move(current);
    }
    stages["tracking_fb"] = {{"ms_per_frame", ms / (n - 1)}, {"tracked_per_frame", tracked / (n - 1)}};
  }
  {
    // The front end alone: the loop stage has its own figures (run.json's vote/verify/closing).
    pipeline::SlamOptions frontend_options = options;
    frontend_options.loop.vote_enabled = false;
    frontend_options.loop.relocalize_every_frames = 0;
    pipeline::SlamSystem system(rig, frontend_options, geometry::Rigid3d::Identity());
    double ms = 0;
    int keyframes = 0;
    for (int i = 0; i < n; ++i) {
      const auto start = Clock::now();
      keyframes += system.ProcessFrame(i, i, lefts[static_cast<size_t>(i)], rights[static_cast<size_t>(i)]).odometry.is_keyframe;
      ms += Ms(start);
    }
    stages["frontend_total"] = {{"ms_per_frame", ms / n}, {"frames_per_s", 1e3 * n / ms}, {"keyframes", keyframes}};
  }
  {
    // Reference: OpenCV Harris corners (goodFeaturesToTrack, 500) + pyramidal LK of 500 points
    // (21x21 window, 3 levels: OpenCV's defaults) into the next frame.
    double ms = 0;
    for (int i = 1; i < n; ++i) {
      const auto start = Clock::now();
      std::vector<cv::Point2f> points, next;
      cv::goodFeaturesToTrack(lefts[static_cast<size_t>(i - 1)], points, 500, 0.001, 7, cv::noArray(), 3, true, 0.04);
      std::vector<unsigned char> status;
      std::vector<float> error;
      cv::calcOpticalFlowPyrLK(lefts[static_cast<size_t>(i - 1)], lefts[static_cast<size_t>(i)], points, next, status,
                               error);
      ms += Ms(start);
    }
    stages["opencv_harris_plus_lk500"] = {{"ms_per_frame", ms / (n - 1)}};
  }
  const double ratio = stages["frontend_total"]["ms_per_frame"].get<double>() /
                       stages["opencv_harris_plus_lk500"]["ms_per_frame"].get<double>();
  nlohmann::json report = {{"dataset", args.dataset},
                           {"frames", n},
                           {"width", lefts[0].cols},
                           {"height", lefts[0].rows},
                           {"threads", 1},
                           {"stages", stages},
                           {"frontend_over_reference", ratio}};
  std::printf("%dx%d, %d frames, one thread\n", lefts[0].cols, lefts[0].rows, n);
  for (const auto& [name, value] : stages.items()) {
    std::printf("  %-26s %8.3f ms/frame\n", name.c_str(), value["ms_per_frame"].get<double>());
  }
  std::printf("  front end / reference      %8.2f x\n", ratio);
  if (!args.out.empty()) io::WriteJsonFileAtomic(args.out, report);
  return 0;
}

std::function<int()> SetupBench(CLI::App& app) {
  auto args = std::make_shared<BenchArgs>();
  app.add_option("dataset", args->dataset, "dataset folder")->required();
  app.add_option("--frames", args->frames, "frames to time (default 100)");
  app.add_option("--scale", args->scale, "resize the images by this factor first (2 = 640x480 from 320x240)");
  app.add_option("--out", args->out, "write the timings as JSON");
  app.add_option("--config", args->config, "options JSON file");
  app.add_option("--set", args->overrides, "override one option: dotted.key=value (repeatable)");
  return [args]() { return RunBench(*args); };
}

const bool kRegistered =
    RegisterSlamCommand({"bench", "time each front-end stage per frame, beside OpenCV Harris + 500-point LK", SetupBench});

}  // namespace
}  // namespace loopbench::slam
