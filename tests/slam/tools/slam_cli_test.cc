// Runs the built loopbench-slam as a user would: `run` on a small exact synthetic dataset (a
// textured wall, written through io::DatasetWriter), `stereo` on a pair of PNGs, and the bad
// inputs of issue 4 (no dataset.json, a missing frame, mismatched left/right sizes: one line,
// exit 2). When the built loopbench-sim is present, also checks stereo disparities of a
// rendered dataset against its ground-truth depth.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <sstream>

#include "slam/features/harris.h"
#include "slam/features/stereo_matcher.h"
#include "slam/io/dataset.h"
#include "slam/io/image_io.h"
#include "slam/io/json_file.h"
#include "slam/io/trajectory_io.h"
#include "tests/slam/features/stereo_texture.h"
#include "tests/testing/paths.h"
#include "tests/testing/run_tool.h"

namespace loopbench::slam {
namespace {

namespace fs = std::filesystem;
using loopbench::testing::BinaryDir;
using loopbench::testing::ScratchDir;
using loopbench::testing::SourceDir;

using testing::CommandResult;
using testing::RunTool;

std::string ReadFile(const fs::path& file) { return testing::ReadTextFile(file); }

CommandResult RunSlam(const std::string& arguments, const fs::path& scratch) {
  return RunTool(BinaryDir() / "slam" / "loopbench-slam", arguments, scratch);
}

geometry::StereoRig Rig() {
  geometry::StereoRig rig;
  rig.camera = geometry::PinholeCamera::FromHorizontalFov(160, 120, 60);
  rig.baseline_m = 0.12;
  return rig;
}

// The textured wall at z = 1.5 m seen from (x, 0, 0).
cv::Mat Wall(const geometry::PinholeCamera& camera, double camera_x_m) {
  static const auto waves = testing::TextureWaves(31);
  return testing::RenderWall(waves, camera, camera_x_m, 1.5);
}

// A complete dataset of `frames` frames moving 2 cm per frame along x.
void WriteWallDataset(const fs::path& folder, int frames) {
  const auto rig = Rig();
  io::DatasetWriter writer(folder, io::DatasetWriter::Mode::kNew, nlohmann::json{{"tool", "slam_cli_test"}});
  io::StampedTrajectory truth;
  for (int i = 0; i < frames; ++i) {
    const double x = 0.02 * i;
    writer.WriteFrame(i, Wall(rig.camera, x), Wall(rig.camera, x + rig.baseline_m),
                      cv::Mat(rig.camera.height_px, rig.camera.width_px, CV_32FC1, cv::Scalar(1.5f)));
    truth.push_back({i * 100'000'000LL, geometry::Rigid3d(Eigen::Quaterniond::Identity(), Eigen::Vector3d(x, 0, 0))});
  }
  io::DatasetInfo info;
  info.generator = {{"tool", "slam_cli_test"}};
  info.rig = rig;
  info.num_frames = frames;
  writer.Finish(info, truth);
}

TEST(SlamCli, RunWritesTheRunFolder) {
  ScratchDir scratch;
  WriteWallDataset(scratch.path() / "data", 12);
  const fs::path run = scratch.path() / "run";
  const auto result = RunSlam("run " + (scratch.path() / "data").string() + " --out " + run.string() +
                                  " --set odometry.keyframe.min_inliers=30",
                              scratch.path());
  ASSERT_EQ(result.exit_code, 0) << result.err;
  const nlohmann::json info = io::ReadJsonFile(run / "run.json");
  EXPECT_EQ(info["status"], "ok");
  EXPECT_EQ(info["num_frames"], 12);
  EXPECT_TRUE(info["timings"].contains("stereo"));
  EXPECT_EQ(info["tracking_lost"]["frames"], 0);
  const nlohmann::json config = io::ReadJsonFile(run / "config.json");
  EXPECT_EQ(config["odometry"]["keyframe"]["min_inliers"], 30);
  const auto trajectory = io::ReadTumTrajectory(run / "trajectory.txt");
  ASSERT_EQ(trajectory.size(), 12u);
  EXPECT_NEAR(trajectory.back().world_from_cam.translation.x(), 0.22, 0.01);
  EXPECT_EQ(trajectory[3].timestamp_ns, 300'000'000LL);
  EXPECT_GE(io::ReadTumTrajectory(run / "keyframes.txt").size(), 1u);
  // frames.csv: a header and one row per frame; the first frame is a keyframe, later ones track.
  std::ifstream frames_file(run / "frames.csv");
  std::vector<std::string> rows;
  for (std::string line; std::getline(frames_file, line);) rows.push_back(line);
  ASSERT_EQ(rows.size(), 13u);
  EXPECT_EQ(rows[0].rfind("frame,timestamp_s,keyframe,tracking_lost,tracked,inliers,", 0), 0u) << rows[0];
  EXPECT_EQ(rows[1].rfind("0,0.000000000,1,0,0,0,", 0), 0u) << rows[1];
  EXPECT_EQ(rows[4].rfind("3,0.300000000,", 0), 0u) << rows[4];
  size_t keyframe_rows = 0;
  for (size_t r = 1; r < rows.size(); ++r) {
    std::istringstream fields(rows[r]);
    std::string frame, stamp, keyframe;
    std::getline(fields, frame, ',');
    std::getline(fields, stamp, ',');
    std::getline(fields, keyframe, ',');
    keyframe_rows += keyframe == "1";
  }
  EXPECT_EQ(keyframe_rows, io::ReadTumTrajectory(run / "keyframes.txt").size());
  // The loop stage's files: no revisit in 12 frames along a wall, so no loop is accepted and the
  // closed trajectory is the online one.
  const auto closed = io::ReadTumTrajectory(run / "trajectory_closed.txt");
  ASSERT_EQ(closed.size(), trajectory.size());
  EXPECT_LT((closed.back().world_from_cam.translation - trajectory.back().world_from_cam.translation).norm(), 1e-9);
  const auto loops = io::ReadJsonFile(run / "loops.json");
  EXPECT_EQ(loops["schema"], "loopbench.loops/1");
  for (const auto& c : loops["candidates"]) EXPECT_FALSE(c["accepted"].get<bool>());
  const auto details = io::ReadJsonFile(run / "loop_candidates.json")["candidates"];
  EXPECT_EQ(details.size(), loops["candidates"].size());
  // The stage that gave a loop pose is named exactly when one was reached.
  for (const auto& c : details) {
    const std::string stage = c.at("verified_by").get<std::string>();
    if (c.at("inliers").get<int>() > 0) {
      EXPECT_TRUE(stage == "matcher" || stage == "guided_klt" || stage == "guided_ncc") << stage;
    } else {
      EXPECT_EQ(stage, "");
    }
  }
  EXPECT_EQ(info["loops"]["closings"], 0);
  EXPECT_TRUE(info["timings"].contains("verify"));
}

TEST(SlamCli, BadInputIsOneLineAndExitTwo) {
  ScratchDir scratch;
  const fs::path data = scratch.path() / "data";
  WriteWallDataset(data, 3);
  // Unknown option key.
  auto result = RunSlam("run " + data.string() + " --out " + (scratch.path() / "r0").string() + " --set odometry.keyframe.min_inlier=3",
                        scratch.path());
  EXPECT_EQ(result.exit_code, 2);
  EXPECT_NE(result.err.find("odometry.keyframe.min_inlier"), std::string::npos) << result.err;
  EXPECT_EQ(io::ReadJsonFile(scratch.path() / "r0" / "run.json")["status"], "failed");
  // Missing frame.
  fs::remove(data / "right" / "000001.png");
  result = RunSlam("run " + data.string() + " --out " + (scratch.path() / "r1").string(), scratch.path());
  EXPECT_EQ(result.exit_code, 2);
  EXPECT_NE(result.err.find("000001.png"), std::string::npos) << result.err;
  EXPECT_EQ(std::count(result.err.begin(), result.err.end(), '\n'), 1) << result.err;
  const nlohmann::json failed = io::ReadJsonFile(scratch.path() / "r1" / "run.json");
  EXPECT_EQ(failed["status"], "failed");
  EXPECT_NE(failed["message"].get<std::string>().find("000001.png"), std::string::npos);
  // Mismatched left/right size.
  io::WritePngAtomic(data / "right" / "000001.png", cv::Mat(60, 80, CV_8UC1, cv::Scalar(3)));
  result = RunSlam("run " + data.string() + " --out " + (scratch.path() / "r2").string(), scratch.path());
  EXPECT_EQ(result.exit_code, 2);
  EXPECT_EQ(std::count(result.err.begin(), result.err.end(), '\n'), 1) << result.err;
  // A truncated PNG (the images are read a frame ahead, on another thread: the error still names
  // the file, on one line, and the run is marked failed).
  fs::copy_file(data / "right" / "000000.png", data / "right" / "000001.png", fs::copy_options::overwrite_existing);
  {
    std::ifstream in(data / "left" / "000002.png", std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::ofstream(data / "left" / "000002.png", std::ios::binary | std::ios::trunc) << bytes.substr(0, bytes.size() / 2);
  }
  result = RunSlam("run " + data.string() + " --out " + (scratch.path() / "r4").string(), scratch.path());
  EXPECT_EQ(result.exit_code, 2);
  EXPECT_NE(result.err.find("000002.png"), std::string::npos) << result.err;
  EXPECT_EQ(std::count(result.err.begin(), result.err.end(), '\n'), 1) << result.err;
  EXPECT_EQ(io::ReadJsonFile(scratch.path() / "r4" / "run.json")["status"], "failed");
  // No dataset.json.
  fs::remove(data / "dataset.json");
  result = RunSlam("run " + data.string() + " --out " + (scratch.path() / "r3").string(), scratch.path());
  EXPECT_EQ(result.exit_code, 2);
  EXPECT_NE(result.err.find("dataset.json"), std::string::npos) << result.err;
  EXPECT_EQ(std::count(result.err.begin(), result.err.end(), '\n'), 1) << result.err;
}

TEST(SlamCli, StereoWritesDisparityCsv) {
  ScratchDir scratch;
  const auto rig = Rig();
  io::WritePngAtomic(scratch.path() / "l.png", Wall(rig.camera, 0));
  io::WritePngAtomic(scratch.path() / "r.png", Wall(rig.camera, rig.baseline_m));
  const double truth_px = rig.DisparityPx(1.5);
  for (const char* method : {"klt1d", "klt2d", "ncc"}) {
    const fs::path csv = scratch.path() / (std::string(method) + ".csv");
    const auto result = RunSlam("stereo " + (scratch.path() / "l.png").string() + " " + (scratch.path() / "r.png").string() +
                                    " --method " + method + " --out " + csv.string(),
                                scratch.path());
    ASSERT_EQ(result.exit_code, 0) << result.err;
    std::ifstream in(csv);
    std::string line;
    std::getline(in, line);
    EXPECT_EQ(line, "x,y,disparity_px");
    int rows = 0, close = 0;
    while (std::getline(in, line)) {
      double x, y, d;
      ASSERT_EQ(std::sscanf(line.c_str(), "%lf,%lf,%lf", &x, &y, &d), 3) << line;
      close += std::abs(d - truth_px) < 0.5;
      ++rows;
    }
    // The wall's finest waves alias at 160x120, so the baselines may keep a stray match.
    EXPECT_GT(rows, 10) << method;
    EXPECT_GE(close, 0.9 * rows) << method;
  }
  io::WritePngAtomic(scratch.path() / "small.png", cv::Mat(50, 60, CV_8UC1, cv::Scalar(0)));
  auto result = RunSlam("stereo " + (scratch.path() / "l.png").string() + " " + (scratch.path() / "small.png").string() +
                            " --out " + (scratch.path() / "x.csv").string(),
                        scratch.path());
  EXPECT_EQ(result.exit_code, 2);
  EXPECT_NE(result.err.find("small.png"), std::string::npos);
  result = RunSlam("stereo " + (scratch.path() / "l.png").string() + " " + (scratch.path() / "r.png").string() +
                       " --method sgm --out " + (scratch.path() / "x.csv").string(),
                   scratch.path());
  EXPECT_EQ(result.exit_code, 2);
}

// Rendered office (3 frames): klt1d disparities at Harris corners against the ground-truth depth.
TEST(SlamCli, RenderedDisparitiesMatchGroundTruthDepth) {
  const fs::path sim = BinaryDir() / "sim" / "loopbench-sim";
  if (!fs::exists(sim)) GTEST_SKIP() << "loopbench-sim not built at " << sim;
  ScratchDir scratch;
  const fs::path data = scratch.path() / "box";
  const auto rendered =
      RunTool(sim,
          "render --scene " + (SourceDir() / "scenes/office.json").string() + " --trajectory " +
              (SourceDir() / "scenes/trajectories/office.json").string() + " --out " + data.string() +
              " --frames 3 --set rig.width=320 --set rig.height=240",
          scratch.path());
  ASSERT_EQ(rendered.exit_code, 0) << rendered.err;
  const io::Dataset dataset = io::Dataset::Open(data);
  features::HarrisOptions harris;
  std::vector<double> errors;
  for (int i = 0; i < dataset.num_frames(); ++i) {
    const cv::Mat left = dataset.Left(i), right = dataset.Right(i), depth = dataset.Depth(i);
    for (const auto& m : features::MatchStereo(left, right, features::DetectHarrisCorners(left, harris),
                                               features::StereoMatchOptions{})) {
      const float z = depth.at<float>(static_cast<int>(m.left_px.y), static_cast<int>(m.left_px.x));
      if (!m.valid || !std::isfinite(z)) continue;
      errors.push_back(std::abs(m.disparity_px - dataset.info().rig.DisparityPx(z)));
    }
  }
  ASSERT_GT(errors.size(), 30u);
  std::sort(errors.begin(), errors.end());
  double mean = 0;
  for (double e : errors) mean += e;
  mean /= static_cast<double>(errors.size());
  const double p95 = errors[static_cast<size_t>(0.95 * static_cast<double>(errors.size() - 1))];
  std::printf("rendered office: %zu matches, disparity error mean %.3f px, p95 %.3f px\n", errors.size(), mean, p95);
  EXPECT_LT(mean, 0.5);
  EXPECT_LT(p95, 1.5);
}

}  // namespace
}  // namespace loopbench::slam
