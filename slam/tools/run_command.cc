// loopbench-slam run DATASET --out RUN [--config FILE] [--set key=value ...]
// Runs the SLAM system over a dataset folder and writes the run folder of DESIGN.md:
// config.json, trajectory.txt (TUM, every frame, online), trajectory_closed.txt (TUM, every frame
// as the map holds it after the last closing), keyframes.txt (TUM, final keyframe poses),
// loops.json (every voting candidate, eval/README.md), frames.csv (one row per frame: what the
// odometry and the loop stage did there, for finding where a run went wrong), run.json; with
// loop.appearance_enabled
// (or --vocab FILE) also seed 001's appearance pass over the keyframes after the last frame,
// its loops in loops.json (detector "sequence"), similarity.png / similarity_clean.png and
// appearance_frames.txt (TUM: the keyframes of its matrix, the frames it queried).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <future>
#include <map>
#include <optional>
#include <utility>
#include <opencv2/core/version.hpp>

#include "slam/io/dataset.h"
#include "slam/io/version.h"
#include "slam/io/error.h"
#include "slam/io/file_bytes.h"
#include "slam/io/json_file.h"
#include "slam/io/progress.h"
#include "slam/io/trajectory_io.h"
#include "slam/loop/similarity_matrix.h"
#include "slam/loop/vocabulary.h"
#include "slam/pipeline/slam_system.h"
#include "slam/tools/command_registry.h"

namespace loopbench::slam {
namespace {

struct RunArgs {
  std::string dataset;
  std::string out;
  std::string config;
  std::vector<std::string> overrides;
  std::string vocab;  // --vocab: sets loop.appearance_vocabulary and turns the appearance pass on
  int max_frames = -1;
  bool quiet = false;
  std::vector<std::string> command_line;
};

bool ShowProgress(bool quiet) { return !quiet && io::ProgressLine::LiveOutputWanted(); }

std::string CommandLine(const RunArgs& args) {
  std::string line = "loopbench-slam run " + args.dataset + " --out " + args.out;
  if (!args.config.empty()) line += " --config " + args.config;
  for (const auto& o : args.overrides) line += " --set " + o;
  if (!args.vocab.empty()) line += " --vocab " + args.vocab;
  if (args.max_frames >= 0) line += " --frames " + std::to_string(args.max_frames);
  return line;
}

nlohmann::json BaseRunJson(const RunArgs& args) {
  return {{"schema", "loopbench.run/1"},
          {"command_line", CommandLine(args)},
          {"versions", {{"loopbench_slam", kLoopbenchVersion}, {"opencv", CV_VERSION}}},
          {"dataset", std::filesystem::absolute(args.dataset).string()}};
}

int Run(const RunArgs& args) {
  const std::filesystem::path out = args.out;
  std::error_code error;
  std::filesystem::create_directories(out, error);
  if (error) throw InputError(out.string(), "", "cannot create the run folder: " + error.message());
  nlohmann::json run = BaseRunJson(args);
  try {
    std::vector<std::string> overrides = args.overrides;
    if (!args.vocab.empty()) {
      overrides.push_back("loop.appearance_enabled=true");
      overrides.push_back("loop.appearance_vocabulary=" + args.vocab);
    }
    const nlohmann::json config = io::LoadConfig(args.config, overrides);
    const std::string source = args.config.empty() ? "--set" : args.config;
    const pipeline::SlamOptions options = pipeline::ReadSlamOptions(config, source);
    io::WriteJsonFileAtomic(out / "config.json", pipeline::ToJson(options));

    const io::Dataset dataset = io::Dataset::Open(args.dataset);
    const int num_frames = args.max_frames >= 0 ? std::min(args.max_frames, dataset.num_frames()) : dataset.num_frames();
    const bool has_groundtruth = !dataset.groundtruth().empty();
    const geometry::Rigid3d world_from_first_cam =
        has_groundtruth ? dataset.groundtruth().front().world_from_cam : geometry::Rigid3d::Identity();
    run["world_frame"] = has_groundtruth ? "first ground-truth pose (world = dataset world)" : "first camera (identity)";

    run["num_frames"] = num_frames;
    run["status"] = "running";
    io::WriteJsonFileAtomic(out / "run.json", run);

    // Loaded before the first frame, so that a missing or corrupt vocabulary fails at once.
    std::optional<loop::Vocabulary> vocabulary;
    if (options.loop.appearance_enabled) vocabulary = loop::Vocabulary::Load(options.loop.appearance_vocabulary);
    pipeline::SlamSystem system(dataset.info().rig, options, world_from_first_cam);
    io::StampedTrajectory trajectory;
    odometry::StageTimes totals;
    pipeline::LoopStageTimes loop_totals;
    int verifications = 0, closings = 0, relocalizations = 0, lost_now = 0;
    double max_closing_s = 0;
    nlohmann::json relocalization_events = nlohmann::json::array();
    double read_s = 0;
    int lost_frames = 0, keyframe_count = 0;
    long long inlier_sum = 0;
    nlohmann::json losses = nlohmann::json::array();
    const bool progress = ShowProgress(args.quiet);
    const auto run_start = std::chrono::steady_clock::now();
    std::string frames_csv =
        "frame,timestamp_s,keyframe,tracking_lost,tracked,inliers,spread,landmarks,refined,loop_keyframe,"
        "loop_inliers,loop_accepted,closed,relocalized,frontend_ms\n";
    // The next frame's images are decoded on another thread while this one is processed (PNG
    // decoding was 5 % of a run); a read error surfaces when that frame's turn comes, as before.
    auto read_frame = [&dataset](int index) { return std::make_pair(dataset.Left(index), dataset.Right(index)); };
    std::future<std::pair<cv::Mat, cv::Mat>> next_frame;
    if (num_frames > 0) next_frame = std::async(std::launch::async, read_frame, 0);
    for (int i = 0; i < num_frames; ++i) {
      const auto read_start = std::chrono::steady_clock::now();
      const auto [left, right] = next_frame.get();  // the time waited for the images is read_s
      if (i + 1 < num_frames) next_frame = std::async(std::launch::async, read_frame, i + 1);
      read_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - read_start).count();
      const std::int64_t stamp_ns =
          has_groundtruth ? dataset.groundtruth()[static_cast<size_t>(i)].timestamp_ns
                          : static_cast<std::int64_t>(i * 1e9 / dataset.info().frame_rate_hz);
      const pipeline::SlamFrameResult slam_frame = system.ProcessFrame(i, stamp_ns, left, right);
      const odometry::FrameResult& frame = slam_frame.odometry;
      trajectory.push_back({stamp_ns, slam_frame.world_from_cam});
      if (frame.is_keyframe) ++keyframe_count;
      loop_totals.vote_s += slam_frame.loop_times.vote_s;
      loop_totals.verify_s += slam_frame.loop_times.verify_s;
      loop_totals.closing_s += slam_frame.loop_times.closing_s;
      loop_totals.localize_s += slam_frame.loop_times.localize_s;
      max_closing_s = std::max(max_closing_s, slam_frame.loop_times.closing_s);
      verifications += slam_frame.loop.has_value();
      closings += slam_frame.closed;
      lost_now = slam_frame.lost;
      if (slam_frame.relocalized) {
        ++relocalizations;
        if (relocalization_events.size() < 100) relocalization_events.push_back({{"frame", i}});
        if (!args.quiet) std::fprintf(stderr, "%sloopbench-slam: frame %d: relocalized on the map\n", progress ? "\n" : "", i);
      }
      inlier_sum += frame.num_inliers;
      if (frame.tracking_lost) {
        ++lost_frames;
        if (losses.size() < 100) losses.push_back({{"frame", i}, {"message", frame.message}});
        std::fprintf(stderr, "%sloopbench-slam: frame %d: tracking lost (%s); restarting from a new local map\n",
                     progress ? "\n" : "", i, frame.message.c_str());
      }
      {
        char row[256];
        const auto& loop = slam_frame.loop;
        std::snprintf(row, sizeof(row), "%d,%.9f,%d,%d,%d,%d,%.4f,%d,%d,%d,%d,%d,%d,%d,%.3f\n", i, stamp_ns * 1e-9,
                      frame.is_keyframe ? 1 : 0, frame.tracking_lost ? 1 : 0, frame.num_tracked, frame.num_inliers,
                      frame.spread, frame.num_landmarks, frame.num_refined, loop ? loop->match_keyframe : -1,
                      loop ? loop->inliers : 0, loop && loop->accepted ? 1 : 0, slam_frame.closed ? 1 : 0,
                      slam_frame.relocalized ? 1 : 0, frame.times.total_s * 1e3);
        frames_csv += row;
      }
      totals.harris_s += frame.times.harris_s;
      totals.stereo_s += frame.times.stereo_s;
      totals.tracking_s += frame.times.tracking_s;
      totals.pose_s += frame.times.pose_s;
      totals.window_s += frame.times.window_s;
      totals.total_s += frame.times.total_s;
      if (progress && (i % 10 == 0 || i + 1 == num_frames)) {
        const double elapsed_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - run_start).count();
        const double rate = (i + 1) / std::max(1e-9, elapsed_s);
        std::fprintf(stderr, "\rframe %d/%d  keyframes %d  loops closed %d  %.0f frames/s  %.0f s left   ", i + 1,
                     num_frames, keyframe_count, closings, rate, (num_frames - i - 1) / rate);
      }
    }
    if (progress) std::fprintf(stderr, "\n");
    nlohmann::json appearance = nullptr;
    double appearance_s = 0;
    std::vector<int> appearance_frames;  // the dataset frames of the pass's matrix rows
    if (vocabulary) {
      const auto pass_start = std::chrono::steady_clock::now();
      if (!args.quiet) std::fprintf(stderr, "loopbench-slam: appearance pass over %zu keyframes\n", system.global_map().keyframes().size());
      const pipeline::AppearancePassResult pass = system.RunAppearancePass(dataset, *vocabulary);
      closings += pass.closed;
      appearance_frames = pass.detection.frames;
      loop::WriteSimilarityPng(pass.detection.similarity, out / "similarity.png");
      loop::WriteSimilarityPng(pass.detection.cleaned, out / "similarity_clean.png");
      int significant = 0, verified = 0;
      for (const auto& c : pass.detection.candidates) {
        significant += c.significant;
        verified += c.verified;
      }
      appearance_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - pass_start).count();
      appearance = {{"keyframes", pass.detection.frames.size()},
                    {"common_mode_removed", pass.detection.common_mode.removed},
                    {"sequences", pass.detection.sequences.size()},
                    {"significant_pairs", significant},
                    {"verified_pairs", verified},
                    {"loop_edges", pass.loop_edges},
                    {"closed", pass.closed},
                    {"median_correction_m", pass.median_correction_m},
                    {"median_correction_deg", pass.median_correction_deg},
                    {"map_already_agrees", pass.map_already_agrees},
                    {"landmarks_moved", pass.landmarks_moved},
                    {"pose_graph_initial_cost", pass.graph.initial_cost},
                    {"pose_graph_final_cost", pass.graph.final_cost},
                    {"seconds", appearance_s}};
    }
    const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - run_start).count();
    const std::string header = "world_from_left_cam, estimated online by loopbench-slam " + std::string(kLoopbenchVersion);
    io::WriteTumTrajectory(out / "trajectory.txt", trajectory, header);
    io::WriteTumTrajectory(out / "trajectory_closed.txt", system.ClosedTrajectory(),
                           "world_from_left_cam after the last loop closing, loopbench-slam " + std::string(kLoopbenchVersion));
    io::StampedTrajectory keyframes;
    for (const auto& keyframe : system.global_map().keyframes()) keyframes.push_back({keyframe.timestamp_ns, keyframe.world_from_cam});
    io::WriteTumTrajectory(out / "keyframes.txt", keyframes, "keyframe poses after the last loop closing, world_from_left_cam");
    if (!appearance_frames.empty()) {
      // The frames the appearance pass queried (one keyframe per frame_step frames), so that eval
      // can give every detector's recall over them (eval/README.md "Recall over query frames").
      std::map<int, io::StampedPose> keyframe_of_frame;
      for (const auto& keyframe : system.global_map().keyframes()) {
        keyframe_of_frame[keyframe.frame_index] = {keyframe.timestamp_ns, keyframe.world_from_cam};
      }
      io::StampedTrajectory rows;
      for (const int frame : appearance_frames) rows.push_back(keyframe_of_frame.at(frame));
      io::WriteTumTrajectory(out / "appearance_frames.txt", rows,
                             "the keyframes of the appearance pass's similarity matrix (its query frames), poses after the last "
                             "loop closing, world_from_left_cam");
    } else {
      // A file from an earlier run into this folder would give eval's recall over frames this run
      // did not query.
      std::filesystem::remove(out / "appearance_frames.txt");
    }
    io::WriteFileAtomic(out / "frames.csv", frames_csv);
    nlohmann::json candidates = nlohmann::json::array();
    for (const auto& c : system.loop_candidates()) {
      nlohmann::json candidate = {{"query_frame", c.query_frame}, {"match_frame", c.match_frame}, {"detector", c.detector},
                                  {"score", c.score}, {"verified", c.verified}, {"accepted", c.accepted}, {"inliers", c.inliers}};
      if (c.match_from_query) candidate["match_from_query"] = io::TumPoseValues(*c.match_from_query);
      candidates.push_back(std::move(candidate));
    }
    io::WriteJsonFileAtomic(out / "loops.json", {{"schema", "loopbench.loops/1"}, {"candidates", candidates}});
    // What loops.json (eval's format) has no room for: why a candidate was rejected, and the loop
    // pose in the map's frame.
    nlohmann::json details = nlohmann::json::array();
    for (const auto& c : system.loop_candidates()) {
      details.push_back({{"query_frame", c.query_frame}, {"match_frame", c.match_frame}, {"match_keyframe", c.match_keyframe},
                         {"votes", c.votes}, {"correspondences", c.correspondences}, {"inliers", c.inliers},
                         {"rms_px", c.rms_px}, {"position_jump_m", c.position_jump_m},
                         {"rotation_jump_deg", c.rotation_jump_deg}, {"view_overlap", c.view_overlap}, {"verified_by", c.verified_by},
                         {"accepted", c.accepted}, {"message", c.message},
                         {"world_from_cam_loop", io::TumPoseValues(c.world_from_cam_loop)}});
    }
    io::WriteJsonFileAtomic(out / "loop_candidates.json", {{"schema", "loopbench.loop_candidates/1"},
                                                           {"pose_layout", "tx ty tz qx qy qz qw (TUM)"},
                                                           {"candidates", details}});
    const double n = std::max(1, num_frames);
    auto stage = [n](double total_s) { return nlohmann::json{{"total_s", total_s}, {"mean_ms_per_frame", 1e3 * total_s / n}}; };
    run["status"] = "ok";
    run["timings"] = {{"read_images", stage(read_s)}, {"harris", stage(totals.harris_s)},
                      {"stereo", stage(totals.stereo_s)}, {"tracking", stage(totals.tracking_s)},
                      {"pose", stage(totals.pose_s)}, {"window", stage(totals.window_s)}, {"frontend_total", stage(totals.total_s)},
                      {"vote", stage(loop_totals.vote_s)}, {"verify", stage(loop_totals.verify_s)},
                      {"closing", stage(loop_totals.closing_s)}, {"localize", stage(loop_totals.localize_s)},
                      {"appearance_pass_s", appearance_s},
                      {"mean_ms_per_verification", verifications ? 1e3 * loop_totals.verify_s / verifications : 0.0},
                      {"mean_ms_per_closing", closings ? 1e3 * loop_totals.closing_s / closings : 0.0},
                      {"max_ms_per_closing", 1e3 * max_closing_s},
                      {"wall_s", wall_s}};
    int accepted = 0;
    for (const auto& c : system.loop_candidates()) accepted += c.accepted;
    run["loops"] = {{"method", options.closing.enabled ? options.closing.method : "none"},
                    {"candidates", system.loop_candidates().size()}, {"accepted", accepted},
                    {"closings", closings}, {"relocalizations", relocalizations},
                    {"relocalization_events", relocalization_events}, {"lost_at_end", lost_now != 0},
                    {"appearance", appearance}};
    run["keyframes"] = keyframe_count;
    run["landmarks"] = system.global_map().landmarks().size();
    run["mean_inliers"] = static_cast<double>(inlier_sum) / n;
    run["tracking_lost"] = {{"frames", lost_frames}, {"first_events", losses}};
    io::WriteJsonFileAtomic(out / "run.json", run);
    if (!args.quiet) {
      std::printf("%d frames, %d keyframes, %d lost, %d relocalized, %d loops accepted, %d closed; front end %.2f ms/frame "
                  "(%.0f frames/s) -> %s\n",
                  num_frames, keyframe_count, lost_frames, relocalizations, accepted, closings, 1e3 * totals.total_s / n,
                  n / std::max(1e-9, totals.total_s), out.string().c_str());
    }
    return 0;
  } catch (const InputError& e) {
    run["status"] = "failed";
    run["message"] = e.what();
    io::WriteJsonFileAtomic(out / "run.json", run);
    throw;
  }
}

std::function<int()> SetupRun(CLI::App& app) {
  auto args = std::make_shared<RunArgs>();
  app.add_option("dataset", args->dataset, "dataset folder (with dataset.json)")->required();
  app.add_option("--out", args->out, "run folder to write")->required();
  app.add_option("--config", args->config, "options JSON file");
  app.add_option("--set", args->overrides, "override one option: dotted.key=value (repeatable)");
  app.add_option("--frames", args->max_frames, "process only the first N frames");
  app.add_option("--vocab", args->vocab,
                 "vocabulary file: also run seed 001's appearance detector over the keyframes after the last frame");
  app.add_flag("--quiet", args->quiet, "no progress line");
  return [args]() { return Run(*args); };
}

const bool kRegistered = RegisterSlamCommand({"run", "run stereo SLAM over a dataset folder, write a run folder", SetupRun});

}  // namespace
}  // namespace loopbench::slam
