// Runs the built loopbench-eval (and loopbench-sim for the end-to-end check when it is built).
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>

#include "eval/loops/loops_file.h"
#include "slam/io/json_file.h"
#include "slam/io/trajectory_io.h"
#include "tests/eval/box_room_dataset.h"
#include "tests/testing/paths.h"

namespace loopbench::eval {
namespace {

struct Result {
  int exit_code = -1;
  std::string out;
  std::string err;
};

std::string Slurp(const std::filesystem::path& file) {
  std::ifstream in(file);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// The fields of one CSV line, empty ones included ("a,,b," gives 4).
std::vector<std::string> CsvFields(const std::string& line) {
  std::vector<std::string> fields(1);
  for (const char c : line) {
    if (c == ',') {
      fields.emplace_back();
    } else {
      fields.back() += c;
    }
  }
  return fields;
}

Result RunTool(const std::filesystem::path& exe, const std::string& args, const std::filesystem::path& scratch) {
  const std::filesystem::path out = scratch / "stdout.txt", err = scratch / "stderr.txt";
  const std::string command = "'" + exe.string() + "' " + args + " >'" + out.string() + "' 2>'" + err.string() + "'";
  const int status = std::system(command.c_str());
  Result r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = Slurp(out);
  r.err = Slurp(err);
  return r;
}

// LOOPBENCH_BINARY_DIR when ctest passes it; else the build tree this test binary sits in
// (<build>/tests/eval/eval_tools_test), so the test runs the executables of its own build.
std::filesystem::path BuildDir() {
  if (std::getenv("LOOPBENCH_BINARY_DIR")) return loopbench::testing::BinaryDir();
  std::error_code error;
  const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", error);
  return error ? loopbench::testing::BinaryDir() : self.parent_path().parent_path().parent_path();
}

std::filesystem::path EvalExe() { return BuildDir() / "eval" / "loopbench-eval"; }

class EvalCli : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!std::filesystem::exists(EvalExe())) GTEST_SKIP() << "no " << EvalExe();
    dataset_ = scratch_.path() / "dataset";
    room_.Write(dataset_);
  }
  std::string Quote(const std::filesystem::path& p) const { return "'" + p.string() + "'"; }
  loopbench::testing::ScratchDir scratch_;
  eval::testing::BoxRoom room_;
  std::filesystem::path dataset_;
};

TEST_F(EvalCli, BadLoopsFileExitsTwoWithOneLineNamingIt) {
  const std::filesystem::path loops = scratch_.path() / "loops.json";
  std::ofstream(loops) << R"({"schema": "loopbench.loops/1", "candidates": [{"query_frame": 30, "match_frame": 6,
      "detector": "vote", "score": "high", "verified": true, "accepted": true, "inliers": 3}]})";
  const std::filesystem::path out = scratch_.path() / "eval";
  const Result r = RunTool(EvalExe(), "loops --dataset " + Quote(dataset_) + " --loops " + Quote(loops) + " --out " + Quote(out),
                       scratch_.path());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err, "loopbench-eval: " + loops.string() + ": candidates[0].score: expected a number\n");
  EXPECT_EQ(io::ReadJsonFile(out / "run.json")["status"], "failed");

  // A frame beyond the dataset, and an unknown option.
  std::ofstream(loops) << R"({"schema": "loopbench.loops/1", "candidates": [{"query_frame": 48, "match_frame": 6,
      "detector": "vote", "score": 1, "verified": true, "accepted": true, "inliers": 3}]})";
  const Result beyond = RunTool(EvalExe(), "loops --dataset " + Quote(dataset_) + " --loops " + Quote(loops) + " --out " + Quote(out),
                            scratch_.path());
  EXPECT_EQ(beyond.exit_code, 2);
  EXPECT_NE(beyond.err.find(loops.string() + ": candidates[0].query_frame: 48; expected a frame index < 48"), std::string::npos)
      << beyond.err;
  const Result option = RunTool(EvalExe(), "loops --dataset " + Quote(dataset_) + " --loops " + Quote(loops) + " --out " +
                                           Quote(out) + " --set loops.min_overlp=0.5",
                            scratch_.path());
  EXPECT_EQ(option.exit_code, 2);
  EXPECT_EQ(option.err, "loopbench-eval: --set: loops.min_overlp: unknown key (a typo? keys are checked, not ignored)\n");
}

// (26, 25) overlaps but is 0.1 s apart; with the time and path bounds off it meets DESIGN.md's
// criteria, yet no frame between lost sight of 25: a continuous view, counted apart, unless
// require_view_loss is off.
TEST_F(EvalCli, LoopsLeavesContinuousViewsOutUnlessTold) {
  const std::filesystem::path loops = scratch_.path() / "loops.json";
  WriteLoopsFile(loops, {{26, 25, "vote", 1.0, true, true, 40}});
  const std::filesystem::path out = scratch_.path() / "eval";
  const std::string args = "loops --no-plots --dataset " + Quote(dataset_) + " --loops " + Quote(loops) + " --out " +
                           Quote(out) + " --set loops.min_time_s=0 --set loops.min_path_distance_m=0";
  const Result r = RunTool(EvalExe(), args, scratch_.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  nlohmann::json m = io::ReadJsonFile(out / "metrics.json");
  EXPECT_EQ(m["loops"]["vote"]["detections"], 0);
  EXPECT_EQ(m["loops"]["vote"]["continuous_view_detections"], 1);
  EXPECT_GT(m["loops_ground_truth"]["continuous_view_pairs"].get<int>(), 40);
  EXPECT_EQ(m["loops_ground_truth"]["require_view_loss"], true);
  std::string csv = Slurp(out / "candidates.csv");
  EXPECT_EQ(csv.substr(csv.size() - 3), ",1\n") << csv;

  const Result off = RunTool(EvalExe(), args + " --set loops.require_view_loss=false", scratch_.path());
  ASSERT_EQ(off.exit_code, 0) << off.err;
  m = io::ReadJsonFile(out / "metrics.json");
  EXPECT_EQ(m["loops"]["vote"]["detections"], 1);
  EXPECT_EQ(m["loops"]["vote"]["true_positives"], 1);
  EXPECT_EQ(m["loops"]["vote"]["continuous_view_detections"], 0);
  EXPECT_EQ(m["loops_ground_truth"]["continuous_view_pairs"], 0);
  csv = Slurp(out / "candidates.csv");
  EXPECT_EQ(csv.substr(csv.size() - 3), ",0\n") << csv;
}

// Loop poses against the dataset's ground truth: the exact relative pose scores 0, one shifted by
// 2 m scores 2 m and is beyond the 1 m tolerance (until the option widens it).
TEST_F(EvalCli, LoopsScoresTheLoopPoses) {
  const io::Dataset dataset = io::Dataset::Open(dataset_);
  const auto match_from_query = [&](int query, int match) {
    return dataset.groundtruth()[static_cast<size_t>(match)].world_from_cam.Inverse() *
           dataset.groundtruth()[static_cast<size_t>(query)].world_from_cam;
  };
  LoopCandidate exact{31, 6, "vote", 1.0, true, true, 40};  // 15 deg apart: not the identity
  exact.match_from_query = match_from_query(31, 6);
  ASSERT_GT(exact.match_from_query->translation.norm(), 0.3);
  LoopCandidate shifted{40, 16, "vote", 0.5, true, true, 30};
  shifted.match_from_query = match_from_query(40, 16);
  shifted.match_from_query->translation += Eigen::Vector3d(0, 2, 0);
  const LoopCandidate no_pose{30, 6, "vote", 0.7, true, true, 35};
  const std::filesystem::path loops = scratch_.path() / "loops.json";
  WriteLoopsFile(loops, {exact, shifted, no_pose});
  const std::filesystem::path out = scratch_.path() / "eval";
  const std::string args = "loops --no-plots --dataset " + Quote(dataset_) + " --loops " + Quote(loops) + " --out " + Quote(out);
  const Result r = RunTool(EvalExe(), args, scratch_.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;

  std::istringstream csv(Slurp(out / "candidates.csv"));
  std::vector<std::vector<std::string>> rows;
  for (std::string line; std::getline(csv, line);) rows.push_back(CsvFields(line));
  ASSERT_EQ(rows.size(), 4u);
  const auto column = std::find(rows[0].begin(), rows[0].end(), "pose_error_m") - rows[0].begin();
  ASSERT_EQ(static_cast<size_t>(column) + 3, rows[0].size());  // appended: pose_error_m, pose_error_deg, continuous_view
  EXPECT_EQ(rows[0][column + 1], "pose_error_deg");
  EXPECT_EQ(rows[0].back(), "continuous_view");
  EXPECT_NEAR(std::stod(rows[1][column]), 0.0, 1e-3);
  EXPECT_NEAR(std::stod(rows[1][column + 1]), 0.0, 1e-3);
  EXPECT_NEAR(std::stod(rows[2][column]), 2.0, 1e-3);
  EXPECT_NEAR(std::stod(rows[2][column + 1]), 0.0, 1e-3);
  EXPECT_EQ(rows[3][column], "");
  EXPECT_EQ(rows[3][column + 1], "");

  const nlohmann::json m = io::ReadJsonFile(out / "metrics.json");
  const nlohmann::json& pose = m["loops"]["vote"]["loop_pose"];
  ASSERT_TRUE(pose.is_object()) << m["loops"]["vote"].dump();
  EXPECT_EQ(pose["detections_with_pose"], 2);
  EXPECT_EQ(pose["within_tolerance"], 1);
  EXPECT_EQ(pose["true_positives_within_tolerance"], 1);  // (31, 6) and (40, 16) are ground-truth loops
  EXPECT_DOUBLE_EQ(pose["precision_with_pose"].get<double>(), 0.5);
  EXPECT_NEAR(pose["translation_error_m"]["max"].get<double>(), 2.0, 1e-9);
  EXPECT_EQ(m["loops"]["vote"]["true_positives"], 3);  // the pose does not change the label
  EXPECT_EQ(m["loops_ground_truth"]["pose_max_error_m"], 1.0);
  EXPECT_EQ(m["loops_ground_truth"]["pose_max_error_deg"], 10.0);
  EXPECT_NE(r.out.find("loop poses (vote): 2 accepted with a pose, median error 0.00 m 0.0 deg, p90 2.00 m 0.0 deg; "
                       "1 within 1 m and 10 deg (precision with pose 0.50)\n"),
            std::string::npos)
      << r.out;

  // The tolerance is an option, echoed in config.json.
  const Result wide = RunTool(EvalExe(), args + " --set loops.pose_max_error_m=2.5", scratch_.path());
  ASSERT_EQ(wide.exit_code, 0) << wide.err;
  EXPECT_EQ(io::ReadJsonFile(out / "metrics.json")["loops"]["vote"]["loop_pose"]["within_tolerance"], 2);
  EXPECT_EQ(io::ReadJsonFile(out / "config.json")["loops"]["pose_max_error_m"], 2.5);
  const Result bad_option = RunTool(EvalExe(), args + " --set loops.pose_max_error_deg=0", scratch_.path());
  EXPECT_EQ(bad_option.exit_code, 2);
  EXPECT_NE(bad_option.err.find("loops.pose_max_error_deg"), std::string::npos) << bad_option.err;
}

TEST_F(EvalCli, MalformedLoopPoseExitsTwoWithOneLineNamingIt) {
  const std::filesystem::path loops = scratch_.path() / "loops.json";
  std::ofstream(loops) << R"({"schema": "loopbench.loops/1", "candidates": [
      {"query_frame": 30, "match_frame": 6, "detector": "vote", "score": 1, "verified": true, "accepted": true,
       "inliers": 3, "match_from_query": [0, 0, 0, 0, 0, 0, 1]},
      {"query_frame": 31, "match_frame": 6, "detector": "vote", "score": 1, "verified": true, "accepted": true,
       "inliers": 3, "match_from_query": [0, 0, 0, 0, 0, 1]}]})";
  const std::filesystem::path out = scratch_.path() / "eval";
  const Result r = RunTool(EvalExe(), "loops --dataset " + Quote(dataset_) + " --loops " + Quote(loops) + " --out " + Quote(out),
                       scratch_.path());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err, "loopbench-eval: " + loops.string() +
                       ": candidates[1].match_from_query: expected 7 finite numbers [tx, ty, tz, qx, qy, qz, qw]\n");
  EXPECT_FALSE(std::filesystem::exists(out / "metrics.json"));
  EXPECT_EQ(io::ReadJsonFile(out / "run.json")["status"], "failed");
}

// The ground-truth query frames of gt_queries.csv (its first column).
std::vector<int> GroundTruthQueryFrames(const std::filesystem::path& csv_file) {
  std::istringstream csv(Slurp(csv_file));
  std::vector<int> frames;
  std::string line;
  std::getline(csv, line);  // header
  while (std::getline(csv, line)) frames.push_back(std::stoi(CsvFields(line).at(0)));
  return frames;
}

// Frames 0, 6, ..., 42 of the box room (two laps of 24 frames) as a TUM file, the way a run
// writes the frames its appearance pass queried (appearance_frames.txt).
void WriteEverySixthFrame(const std::filesystem::path& dataset, const std::filesystem::path& file) {
  const io::StampedTrajectory truth = io::ReadTumTrajectory(dataset / "groundtruth.txt");
  io::StampedTrajectory frames;
  for (std::size_t k = 0; k < truth.size(); k += 6) frames.push_back(truth[k]);
  io::WriteTumTrajectory(file, frames);
}

// Recall over query frames: a detector that queried only these frames can find loops only there,
// so the denominator is those with a ground-truth loop; precision and the all-frame recall are
// those without.
TEST_F(EvalCli, LoopsRecallOverQueryFramesCountsThoseFramesOnly) {
  const std::filesystem::path frames = scratch_.path() / "appearance_frames.txt";
  WriteEverySixthFrame(dataset_, frames);
  const std::filesystem::path loops = scratch_.path() / "loops.json";
  // 30 is a query frame, 33 is not; both revisit the first lap.
  WriteLoopsFile(loops, {{30, 6, "sequence", 1.0, true, true, 40}, {33, 9, "sequence", 1.0, true, true, 40}});
  const std::filesystem::path out = scratch_.path() / "eval";
  const std::string args = "loops --no-plots --dataset " + Quote(dataset_) + " --loops " + Quote(loops) + " --out " + Quote(out);
  const Result r = RunTool(EvalExe(), args + " --query-frames " + Quote(frames), scratch_.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json m = io::ReadJsonFile(out / "metrics.json");
  const std::vector<int> gt_frames = GroundTruthQueryFrames(out / "gt_queries.csv");
  ASSERT_EQ(static_cast<int>(gt_frames.size()), m["loops"]["sequence"]["gt_query_frames"].get<int>());
  const int gt_queried = static_cast<int>(std::count_if(gt_frames.begin(), gt_frames.end(), [](int f) { return f % 6 == 0; }));
  ASSERT_GT(gt_queried, 1);
  ASSERT_TRUE(std::count(gt_frames.begin(), gt_frames.end(), 33)) << "the other detection must be a revisit too";
  EXPECT_EQ(m["loops"]["sequence"]["detected_query_frames"], 2);
  const nlohmann::json& k = m["loops_over_query_frames"];
  EXPECT_EQ(k["file"], frames.string());
  EXPECT_EQ(k["frames"], 8);
  EXPECT_EQ(k["sampled_query_frames"], 8);
  EXPECT_EQ(k["gt_query_frames"].get<int>(), gt_queried);
  const nlohmann::json& d = k["detectors"]["sequence"];
  EXPECT_EQ(d["detected_query_frames"], 1);
  EXPECT_EQ(d["gt_query_frames"].get<int>(), gt_queried);
  EXPECT_DOUBLE_EQ(d["recall"].get<double>(), 1.0 / gt_queried);
  EXPECT_DOUBLE_EQ(d["precision"].get<double>(), m["loops"]["sequence"]["precision"].get<double>());
  EXPECT_NE(r.out.find("recall over the " + std::to_string(gt_queried) + " revisit frames of " + frames.string()), std::string::npos)
      << r.out;

  // frame_step 4 samples 0, 4, 8, ...: of the query frames only 0, 12, 24, 36 are sampled.
  const Result sampled = RunTool(EvalExe(), args + " --query-frames " + Quote(frames) + " --set loops.frame_step=4", scratch_.path());
  ASSERT_EQ(sampled.exit_code, 0) << sampled.err;
  EXPECT_EQ(io::ReadJsonFile(out / "metrics.json")["loops_over_query_frames"]["sampled_query_frames"], 4);

  // Without --query-frames there is no such section.
  ASSERT_EQ(RunTool(EvalExe(), args, scratch_.path()).exit_code, 0);
  EXPECT_FALSE(io::ReadJsonFile(out / "metrics.json").contains("loops_over_query_frames"));
}

TEST_F(EvalCli, QueryFramesOfAnotherDatasetExitTwoNamingTheStamp) {
  const std::filesystem::path frames = scratch_.path() / "appearance_frames.txt";
  std::ofstream(frames) << "0 0 0 0 0 0 0 1\n0.25 0 0 0 0 0 0 1\n";
  const std::filesystem::path loops = scratch_.path() / "loops.json";
  WriteLoopsFile(loops, {{30, 6, "sequence", 1.0, true, true, 40}});
  const std::filesystem::path out = scratch_.path() / "eval";
  const std::string args = "loops --no-plots --dataset " + Quote(dataset_) + " --loops " + Quote(loops) + " --out " + Quote(out) +
                           " --query-frames " + Quote(frames);
  const Result r = RunTool(EvalExe(), args, scratch_.path());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err, "loopbench-eval: " + frames.string() +
                       ": timestamp 0.250000000 s: no frame of the dataset has it; expected the timestamps of " +
                       (dataset_ / "groundtruth.txt").string() + "\n");
  EXPECT_FALSE(std::filesystem::exists(out / "metrics.json"));
  std::ofstream(frames) << "0 0 0 nan 0 0 0 1\n";
  const Result nan = RunTool(EvalExe(), args, scratch_.path());
  EXPECT_EQ(nan.exit_code, 2);
  EXPECT_NE(nan.err.find(frames.string() + ": line 1"), std::string::npos) << nan.err;
}

// `run` reads the run's appearance_frames.txt: metrics.json and report.md get the recall over it.
TEST_F(EvalCli, RunReportsTheRecallOverTheAppearanceFrames) {
  const std::filesystem::path run = scratch_.path() / "run";
  std::filesystem::create_directories(run);
  WriteEverySixthFrame(dataset_, run / "appearance_frames.txt");
  WriteLoopsFile(run / "loops.json", {{30, 6, "sequence", 1.0, true, true, 40}, {33, 9, "vote", 1.0, true, true, 40}});
  const std::filesystem::path out = scratch_.path() / "eval";
  const std::string args = "run --no-plots --dataset " + Quote(dataset_) + " --run " + Quote(run) + " --out " + Quote(out);
  const Result r = RunTool(EvalExe(), args, scratch_.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json m = io::ReadJsonFile(out / "metrics.json");
  ASSERT_TRUE(m.contains("loops_over_query_frames"));
  const nlohmann::json& k = m["loops_over_query_frames"];
  EXPECT_EQ(k["file"], (run / "appearance_frames.txt").string());
  EXPECT_EQ(k["detectors"]["sequence"]["detected_query_frames"], 1);
  EXPECT_EQ(k["detectors"]["vote"]["detected_query_frames"], 0);  // 33 was not queried
  EXPECT_EQ(k["detectors"]["all"]["detected_query_frames"], 1);
  const std::string report = Slurp(out / "report.md");
  EXPECT_NE(report.find("Recall over the frames of `" + (run / "appearance_frames.txt").string() + "` only"), std::string::npos)
      << report;
  char row[64];
  std::snprintf(row, sizeof(row), "| sequence | %.4f |", k["detectors"]["sequence"]["recall"].get<double>());
  EXPECT_NE(report.find(row), std::string::npos) << report;

  // A run without the file (no appearance pass) has no such section.
  std::filesystem::remove(run / "appearance_frames.txt");
  ASSERT_EQ(RunTool(EvalExe(), args, scratch_.path()).exit_code, 0);
  EXPECT_FALSE(io::ReadJsonFile(out / "metrics.json").contains("loops_over_query_frames"));
}

// The trajectory inputs users get wrong most: each is one line naming the file, exit code 2.
TEST_F(EvalCli, BadTrajectoriesExitTwoWithOneLine) {
  const auto write = [&](const char* name, const std::string& text) {
    const std::filesystem::path file = scratch_.path() / name;
    std::ofstream(file) << text;
    return file;
  };
  const auto ref = write("ref.tum", "0.0 0 0 0 0 0 0 1\n0.1 1 0 0 0 0 0 1\n0.2 2 0 0 0 0 0 1\n0.3 3 0 0 0 0 0 1\n");
  const auto traj = [&](const std::filesystem::path& est, const std::string& format) {
    return RunTool(EvalExe(), "traj --ref " + Quote(ref) + " --est " + Quote(est) + " --format " + format + " --out " +
                                  Quote(scratch_.path() / "eval"),
                   scratch_.path());
  };
  const auto expect_one_line = [](const Result& r, const std::string& must_contain) {
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_NE(r.err.find(must_contain), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  };
  expect_one_line(traj(write("unsorted.tum", "0.0 0 0 0 0 0 0 1\n0.2 2 0 0 0 0 0 1\n0.1 1 0 0 0 0 0 1\n"), "tum"),
                  "unsorted.tum: line 3");
  expect_one_line(traj(write("duplicate.tum", "0.0 0 0 0 0 0 0 1\n0.1 1 0 0 0 0 0 1\n0.1 1 0 0 0 0 0 1\n"), "tum"),
                  "duplicate.tum: line 3");
  expect_one_line(traj(write("nan.tum", "0.0 0 0 0 0 0 0 1\n0.1 nan 0 0 0 0 0 1\n0.2 2 0 0 0 0 0 1\n"), "tum"), "nan.tum: line 2");
  // Stamps 10 s away from the reference: nothing associates.
  expect_one_line(traj(write("far.tum", "10.0 0 0 0 0 0 0 1\n10.1 1 0 0 0 0 0 1\n10.2 2 0 0 0 0 0 1\n"), "tum"), "associate with the reference");
  // A TUM file read as KITTI (8 values per line, not 12).
  expect_one_line(traj(write("looks_tum.txt", "0.0 0 0 0 0 0 0 1\n0.1 1 0 0 0 0 0 1\n0.2 2 0 0 0 0 0 1\n"), "kitti"),
                  "ref.tum: line 1");  // the reference is read first
}

TEST_F(EvalCli, BadMatchesFileExitsTwo) {
  std::ofstream(scratch_.path() / "m.csv") << "xa,ya,xb,yb\n1,2,3,4\n1,2,3\n";
  std::ofstream(scratch_.path() / "pairs.json")
      << R"({"schema": "loopbench.match_pairs/1", "pairs": [{"frame_a": 0, "frame_b": 1, "matches": "m.csv"}]})";
  const Result r = RunTool(EvalExe(), "matching --dataset " + Quote(dataset_) + " --pairs " + Quote(scratch_.path() / "pairs.json") +
                                      " --out " + Quote(scratch_.path() / "eval"),
                       scratch_.path());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err, "loopbench-eval: " + (scratch_.path() / "m.csv").string() +
                       ": line 3: 3 columns; expected 4 like the lines above: xa,ya,xb,yb[,origin] (0-based pixels)\n");
}

TEST_F(EvalCli, RunScoresTheGroundTruthAsZeroAndFindsTheLapsAndLoops) {
  const std::filesystem::path run = scratch_.path() / "run";
  std::filesystem::create_directories(run);
  std::filesystem::copy_file(dataset_ / "groundtruth.txt", run / "trajectory.txt");
  // The first loop carries its exact ground-truth pose: report.md gets the loop-pose table.
  std::vector<LoopCandidate> loops = {{30, 6, "vote", 1.0, true, true, 40}, {35, 23, "vote", 0.5, true, true, 12}};
  const io::StampedTrajectory truth = io::ReadTumTrajectory(dataset_ / "groundtruth.txt");
  loops[0].match_from_query = truth[6].world_from_cam.Inverse() * truth[30].world_from_cam;
  WriteLoopsFile(run / "loops.json", loops);
  const std::filesystem::path out = scratch_.path() / "eval";
  const Result r = RunTool(EvalExe(), "run --dataset " + Quote(dataset_) + " --run " + Quote(run) + " --out " + Quote(out),
                       scratch_.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json m = io::ReadJsonFile(out / "metrics.json");
  EXPECT_EQ(m["trajectory"]["se3"]["ate"]["rmse_m"].get<double>(), 0.0);
  EXPECT_LT(m["trajectory"]["origin"]["ate"]["max_m"].get<double>(), 1e-12);
  EXPECT_EQ(m["trajectory"]["se3"]["ate"]["pairs"].get<int>(), 48);
  EXPECT_EQ(m["trajectory"]["se3"]["kitti"]["start_step_frames"].get<int>(), 1);
  ASSERT_EQ(m["trajectory"]["laps"]["count"].get<int>(), 2);
  EXPECT_EQ(m["trajectory"]["laps"]["per_lap"][0]["end_frame"].get<int>(), 24);
  EXPECT_LT(m["trajectory"]["laps"]["per_lap"][0]["end_point_error_m"].get<double>(), 1e-12);
  EXPECT_FALSE(m.contains("trajectory_closed"));
  EXPECT_DOUBLE_EQ(m["loops"]["vote"]["precision"].get<double>(), 0.5);
  EXPECT_DOUBLE_EQ(m["loops"]["all"]["recall"].get<double>(), 1.0 / 26);
  EXPECT_EQ(m["loops"]["all"]["gt_query_frames"].get<int>(), 26);
  // Every candidate with its label and overlap, so a false loop can be looked up.
  std::istringstream csv(Slurp(out / "candidates.csv"));
  std::vector<std::string> rows;
  for (std::string line; std::getline(csv, line);) rows.push_back(line);
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[0],
            "query_frame,match_frame,detector,score,verified,accepted,inliers,correct,overlap,pose_error_m,pose_error_deg,"
            "continuous_view");
  const auto overlap_of = [](const std::string& row) { return std::stod(CsvFields(row).at(8)); };
  EXPECT_EQ(CsvFields(rows[1]).size(), 12u) << rows[1];
  EXPECT_EQ(rows[1].substr(rows[1].size() - 16), ",0.0000,0.0000,0") << rows[1];  // the exact pose; not a continuous view
  EXPECT_EQ(rows[2].substr(rows[2].size() - 4), ",,,0") << rows[2];  // a candidate without a pose: two empty fields
  const std::string first_prefix = "30,6,vote,1,1,1,40,", second_prefix = "35,23,vote,0.5,1,1,12,";
  ASSERT_EQ(rows[1].rfind(first_prefix, 0), 0u) << rows[1];
  ASSERT_EQ(rows[2].rfind(second_prefix, 0), 0u) << rows[2];
  const char first_correct = rows[1][first_prefix.size()], second_correct = rows[2][second_prefix.size()];
  EXPECT_EQ((first_correct == '1') + (second_correct == '1'), 1);  // precision 0.5
  const std::string& correct_row = first_correct == '1' ? rows[1] : rows[2];
  EXPECT_GE(overlap_of(correct_row), 0.3);
  // Every ground-truth query frame with its best partner; the one found is marked.
  std::map<std::string, int> view_classes;  // ground-truth query frames per view change class
  std::istringstream queries_csv(Slurp(out / "gt_queries.csv"));
  std::vector<std::string> queries;
  for (std::string line; std::getline(queries_csv, line);) queries.push_back(line);
  ASSERT_EQ(queries.size(), 27u);  // header + the 26 ground-truth query frames
  EXPECT_EQ(queries[0],
            "frame,best_match_frame,best_overlap,partners,detected,accepted,easiest_match_frame,easiest_distance_m,"
            "easiest_angle_deg,view_change");
  const std::string correct_query = correct_row.substr(0, correct_row.find(','));
  int found = 0;
  for (size_t k = 1; k < queries.size(); ++k) {
    std::vector<std::string> fields;
    std::stringstream row(queries[k]);
    for (std::string field; std::getline(row, field, ',');) fields.push_back(field);
    ASSERT_EQ(fields.size(), 10u) << queries[k];
    // The easiest partner is a partner too: earlier, at a finite distance and angle.
    EXPECT_LT(std::stoi(fields[6]), std::stoi(fields[0])) << queries[k];
    EXPECT_GE(std::stod(fields[7]), 0) << queries[k];
    EXPECT_GE(std::stod(fields[8]), 0) << queries[k];
    EXPECT_LE(std::stod(fields[8]), 180) << queries[k];
    EXPECT_TRUE(fields[9] == "near" || fields[9] == "moderate" || fields[9] == "far") << queries[k];
    ++view_classes[fields[9]];
    EXPECT_GE(std::stod(fields[2]), 0.3) << queries[k];  // its best partner is a loop
    EXPECT_GE(std::stoi(fields[3]), 1) << queries[k];
    EXPECT_LT(std::stoi(fields[1]), std::stoi(fields[0])) << queries[k];
    if (fields[5] == "1") {
      ++found;
      EXPECT_EQ(fields[0], correct_query);
      EXPECT_EQ(fields[4], "1");
      EXPECT_GE(std::stod(fields[2]) + 1e-4, overlap_of(correct_row));
    }
  }
  EXPECT_EQ(found, 1);
  // metrics.json splits the same frames by view change; the accepted one is counted once.
  int by_view_frames = 0, by_view_accepted = 0;
  for (const char* name : {"near", "moderate", "far"}) {
    EXPECT_EQ(m["loops_by_view_change"][name]["gt_query_frames"].get<int>(), view_classes[name]) << name;
    by_view_frames += m["loops_by_view_change"][name]["gt_query_frames"].get<int>();
    by_view_accepted += m["loops_by_view_change"][name]["accepted_frames"].get<int>();
  }
  EXPECT_EQ(by_view_frames, 26);
  EXPECT_EQ(by_view_accepted, 1);
  const std::string report = Slurp(out / "report.md");
  for (const char* link : {"plots/trajectory_se3_trajectory_xy.png", "plots/trajectory_lap_errors.png", "plots/pr_vote.png",
                           "plots/gt_overlap.png", "plots/recall_by_view_change.png"}) {
    EXPECT_NE(report.find(link), std::string::npos) << link;
    EXPECT_TRUE(std::filesystem::exists(out / link)) << link;
  }
  EXPECT_NE(report.find("Loop poses"), std::string::npos) << report;
  EXPECT_NE(report.find("| vote | 1 | 0.000 m 0.00 deg |"), std::string::npos) << report;
  EXPECT_EQ(m["loops"]["vote"]["loop_pose"]["within_tolerance"].get<int>(), 1);
  EXPECT_EQ(io::ReadJsonFile(out / "run.json")["status"], "ok");

  const Result empty = RunTool(EvalExe(), "run --dataset " + Quote(dataset_) + " --run " + Quote(scratch_.path()) + " --out " + Quote(out),
                           scratch_.path());
  EXPECT_EQ(empty.exit_code, 2);
  EXPECT_NE(empty.err.find("nothing to evaluate"), std::string::npos);
}

// End to end through the renderer: test_box rendered by loopbench-sim, the ground truth as the
// estimate gives ATE 0.
TEST(EvalCliEndToEnd, RenderedTestBoxGroundTruthScoresZero) {
  const std::filesystem::path sim = BuildDir() / "sim" / "loopbench-sim";
  if (!std::filesystem::exists(sim) || !std::filesystem::exists(EvalExe())) GTEST_SKIP() << "loopbench-sim or -eval not built";
  loopbench::testing::ScratchDir scratch;
  const std::filesystem::path root = loopbench::testing::SourceDir();
  if (!std::filesystem::exists(root / "scenes/test_box.json")) GTEST_SKIP() << "run from the project root (or through ctest)";
  const std::filesystem::path dataset = scratch.path() / "tb";
  const Result render = RunTool(sim,
                            "render --scene '" + (root / "scenes/test_box.json").string() + "' --trajectory '" +
                                (root / "scenes/trajectories/test_box.json").string() + "' --out '" + dataset.string() +
                                "' --frames 20 --set rig.width=160 --set rig.height=120",
                            scratch.path());
  ASSERT_EQ(render.exit_code, 0) << render.err;
  const std::filesystem::path run = scratch.path() / "run";
  std::filesystem::create_directories(run);
  std::filesystem::copy_file(dataset / "groundtruth.txt", run / "trajectory.txt");
  const Result r = RunTool(EvalExe(), "run --dataset '" + dataset.string() + "' --run '" + run.string() + "' --out '" +
                                      (scratch.path() / "eval").string() + "'",
                       scratch.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json m = io::ReadJsonFile(scratch.path() / "eval" / "metrics.json");
  EXPECT_EQ(m["trajectory"]["se3"]["ate"]["pairs"].get<int>(), 20);
  EXPECT_LT(m["trajectory"]["se3"]["ate"]["rmse_m"].get<double>(), 1e-9);
  EXPECT_LT(m["trajectory"]["origin"]["ate"]["rmse_m"].get<double>(), 1e-9);
  EXPECT_TRUE(std::filesystem::exists(scratch.path() / "eval" / "report.md"));
}

}  // namespace
}  // namespace loopbench::eval
