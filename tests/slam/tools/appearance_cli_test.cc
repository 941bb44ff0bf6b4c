// Runs the built loopbench-slam's `vocab` and `appearance` commands as a user would: a small
// happy path (a vocabulary trained on a synthetic dataset that passes the same wall twice, then
// the appearance detector on it) and bad input (missing or truncated vocabulary, unknown option
// keys): one line on stderr, exit 2.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <map>
#include <set>
#include <sstream>

#include "slam/io/dataset.h"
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

using testing::CommandResult;

CommandResult RunSlam(const std::string& arguments, const fs::path& scratch) {
  return testing::RunTool(BinaryDir() / "slam" / "loopbench-slam", arguments, scratch);
}

// The textured wall at z = 1.5 m seen from (x, 0, 0).
cv::Mat Wall(const geometry::PinholeCamera& camera, double camera_x_m) {
  static const auto waves = testing::TextureWaves(17);
  return testing::RenderWall(waves, camera, camera_x_m, 1.5);
}

// 2 x `half` frames: along the wall 5 cm per frame, then the same positions again (a revisit).
void WriteRevisitDataset(const fs::path& folder, int half) {
  geometry::StereoRig rig;
  rig.camera = geometry::PinholeCamera::FromHorizontalFov(160, 120, 60);
  rig.baseline_m = 0.12;
  io::DatasetWriter writer(folder, io::DatasetWriter::Mode::kNew, nlohmann::json{{"tool", "appearance_cli_test"}});
  io::StampedTrajectory truth;
  for (int i = 0; i < 2 * half; ++i) {
    const double x = 0.05 * (i % half);
    writer.WriteFrame(i, Wall(rig.camera, x), Wall(rig.camera, x + rig.baseline_m),
                      cv::Mat(rig.camera.height_px, rig.camera.width_px, CV_32FC1, cv::Scalar(1.5f)));
    truth.push_back({i * 100'000'000LL, geometry::Rigid3d(Eigen::Quaterniond::Identity(), Eigen::Vector3d(x, 0, 0))});
  }
  io::DatasetInfo info;
  info.generator = {{"tool", "appearance_cli_test"}};
  info.rig = rig;
  info.num_frames = 2 * half;
  writer.Finish(info, truth);
}

std::string Slurp(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

int Lines(const std::string& text) { return static_cast<int>(std::count(text.begin(), text.end(), '\n')); }

// A pose from its 7 TUM values (tx ty tz qx qy qz qw), as loops.json and the diagnostics hold it.
geometry::Rigid3d FromTumValues(const nlohmann::json& values) {
  EXPECT_TRUE(values.is_array() && values.size() == 7) << values.dump();
  if (!values.is_array() || values.size() != 7) return {};
  return io::PoseFromTumValues(values.get<std::array<double, 7>>());
}

// Checks loops.json's loop poses (match_from_query, [tx ty tz qx qy qz qw]) against the dataset's
// ground truth: every verified candidate has one, within max_error_m and max_error_deg of
// inverse(world_from_match) * world_from_query, and no other candidate has one. Returns how many
// were checked.
int ExpectLoopPosesNearGroundTruth(const nlohmann::json& loops, const fs::path& dataset, double max_error_m,
                                   double max_error_deg) {
  const io::StampedTrajectory truth = io::ReadTumTrajectory(dataset / "groundtruth.txt");
  int checked = 0;
  for (const auto& c : loops.at("candidates")) {
    const bool verified = c.at("verified").get<bool>();
    EXPECT_EQ(c.contains("match_from_query"), verified) << c.dump();
    if (!verified || !c.contains("match_from_query")) continue;
    const geometry::Rigid3d estimate = FromTumValues(c.at("match_from_query"));
    const geometry::Rigid3d gt = truth.at(c.at("match_frame").get<size_t>()).world_from_cam.Inverse() *
                                 truth.at(c.at("query_frame").get<size_t>()).world_from_cam;
    const geometry::Rigid3d error = gt.Inverse() * estimate;
    EXPECT_LE(error.translation.norm(), max_error_m) << c.dump();
    EXPECT_LE(geometry::RotationAngleRad(error.rotation) * 180 / M_PI, max_error_deg) << c.dump();
    ++checked;
  }
  return checked;
}

// One dataset and vocabulary for all tests (training takes a second).
class AppearanceCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    scratch_ = new ScratchDir();
    WriteRevisitDataset(Dir() / "revisit", 20);
    train_ = RunSlam("vocab train --datasets " + (Dir() / "revisit").string() + " --out " + Vocab().string() +
                         " --frame-step 1 --set vocab.depth=2",
                     Dir());
  }
  static void TearDownTestSuite() { delete scratch_; }
  static fs::path Dir() { return scratch_->path(); }
  static fs::path Vocab() { return Dir() / "small.vocab"; }
  // `run --vocab` over the revisit dataset into `out`: voting off, so every loop in loops.json is
  // the appearance pass's; 16 keyframes are too few for the shuffle test to reach its p-value
  // bound, so significance is off. One wall passed twice is not a multi-lap matrix: there the
  // sign-coherence rule keeps components that carry the wall's texture everywhere and
  // no sequence reaches the default match offset, so the plumbing test removes what the entropy rule picks
  // (min_sign_coherence 0), as before the rule existed. Its revisit comes 2 s after the first
  // pass at the same positions, which by eval's definition is no loop and which the detector's
  // neighbour tests (near_revisit_s, min_time_apart_s) reject: off here, the plumbing is what is tested.
  static CommandResult RunWithPass(const fs::path& out, const std::string& more_arguments = "") {
    return RunSlam("run " + (Dir() / "revisit").string() + " --out " + out.string() + " --vocab " + Vocab().string() +
                       " --quiet --set loop.vote_enabled=false --set loop.appearance.sequence.min_separation=3"
                       " --set loop.appearance.significance.enabled=false --set loop.appearance.frame_step=1"
                       " --set loop.appearance.common_mode.min_sign_coherence=0 --set loop.appearance.near_revisit_s=0 --set loop.appearance.min_time_apart_s=0" +
                       more_arguments,
                   Dir());
  }
  static ScratchDir* scratch_;
  static CommandResult train_;
};
ScratchDir* AppearanceCli::scratch_ = nullptr;
CommandResult AppearanceCli::train_;

TEST_F(AppearanceCli, TrainsAndDetects) {
  ASSERT_EQ(train_.exit_code, 0) << train_.err;
  ASSERT_TRUE(fs::exists(Vocab()));
  const CommandResult info = RunSlam("vocab info " + Vocab().string(), Dir());
  ASSERT_EQ(info.exit_code, 0) << info.err;
  EXPECT_NE(info.out.find("words"), std::string::npos);
  EXPECT_NE(info.out.find("depth 2"), std::string::npos);

  const fs::path out = Dir() / "appearance";
  const CommandResult run = RunSlam("appearance " + (Dir() / "revisit").string() + " --vocab " + Vocab().string() + " --out " +
                                        out.string() + " --frame-step 1 --set loop.appearance.sequence.min_separation=5",
                                    Dir());
  ASSERT_EQ(run.exit_code, 0) << run.err;
  for (const char* file : {"similarity.png", "similarity_clean.png", "loops.json", "sequences.json", "config.json", "run.json"}) {
    EXPECT_TRUE(fs::exists(out / file)) << file;
  }
  const nlohmann::json loops = io::ReadJsonFile(out / "loops.json");
  EXPECT_EQ(loops.at("schema"), "loopbench.loops/1");
  for (const auto& c : loops.at("candidates")) {
    EXPECT_EQ(c.at("detector"), "sequence");
    EXPECT_LT(c.at("match_frame").get<int>(), c.at("query_frame").get<int>());
  }
  const nlohmann::json config = io::ReadJsonFile(out / "config.json");
  EXPECT_EQ(config.at("loop").at("appearance").at("sequence").at("min_separation"), 5);
  EXPECT_EQ(io::ReadJsonFile(out / "sequences.json").at("frames"), 40);
  EXPECT_FALSE(fs::exists(out / "similarity.csv"));  // only with --matrices
}

// --matrices: M and the cleaned matrix as CSV, one row per matrix row with its dataset frame
// first, the header naming each column's frame.
TEST_F(AppearanceCli, MatricesFlagWritesBothMatricesAsCsv) {
  ASSERT_EQ(train_.exit_code, 0) << train_.err;
  const fs::path out = Dir() / "appearance_matrices";
  const CommandResult run = RunSlam("appearance " + (Dir() / "revisit").string() + " --vocab " + Vocab().string() + " --out " +
                                        out.string() + " --frame-step 2 --matrices",
                                    Dir());
  ASSERT_EQ(run.exit_code, 0) << run.err;
  for (const char* name : {"similarity.csv", "similarity_clean.csv"}) {
    std::ifstream in(out / name);
    ASSERT_TRUE(in.good()) << name;
    std::string header, line;
    std::getline(in, header);
    EXPECT_EQ(header.rfind("frame,0,2,4,", 0), 0u) << header;
    int rows = 0;
    while (std::getline(in, line)) {
      ++rows;
      EXPECT_EQ(std::count(line.begin(), line.end(), ','), 20) << line;  // frame + 20 columns
      if (rows == 3) {
        EXPECT_EQ(line.rfind("4,", 0), 0u) << line;
      }
    }
    EXPECT_EQ(rows, 20) << name;
  }
  // M's diagonal is 1: every frame has words.
  std::ifstream raw(out / "similarity.csv");
  std::string header, first;
  std::getline(raw, header);
  std::getline(raw, first);
  EXPECT_EQ(first.rfind("0,1,", 0), 0u) << first;
}

// The per-frame features and the pairs' geometry run on several threads (loop.appearance.threads);
// every output file is the same bytes at 1 and 2 threads. Significance and the neighbour test are
// off (see RunWithPass) so that the geometry runs on the revisit's pairs.
TEST_F(AppearanceCli, OutputsAreTheSameBytesAtOneAndTwoThreads) {
  ASSERT_EQ(train_.exit_code, 0) << train_.err;
  std::map<int, std::string> candidates, loops;
  for (const int threads : {1, 2}) {
    const fs::path out = Dir() / ("appearance_threads_" + std::to_string(threads));
    const CommandResult run = RunSlam("appearance " + (Dir() / "revisit").string() + " --vocab " + Vocab().string() + " --out " +
                                          out.string() + " --frame-step 1 --set loop.appearance.sequence.min_separation=3"
                                          " --set loop.appearance.significance.enabled=false"
                                          " --set loop.appearance.common_mode.min_sign_coherence=0"
                                          " --set loop.appearance.near_revisit_s=0 --set loop.appearance.min_time_apart_s=0 --set loop.appearance.threads=" +
                                          std::to_string(threads),
                                      Dir());
    ASSERT_EQ(run.exit_code, 0) << run.err;
    EXPECT_EQ(run.err.find('\r'), std::string::npos) << "no progress line into a pipe";
    candidates[threads] = Slurp(out / "appearance_candidates.json");
    loops[threads] = Slurp(out / "loops.json");
  }
  // The geometry ran: some pairs were verified.
  int verified = 0;
  const nlohmann::json parsed = nlohmann::json::parse(candidates[1]);
  for (const auto& c : parsed.at("candidates")) verified += c.at("verified").get<bool>() ? 1 : 0;
  EXPECT_GT(verified, 0);
  // Each verified pair's loop pose is in loops.json, for eval to score: the inverse of the
  // diagnostics' query_from_match, and near the ground truth's.
  const nlohmann::json parsed_loops = nlohmann::json::parse(loops[1]);
  EXPECT_EQ(ExpectLoopPosesNearGroundTruth(parsed_loops, Dir() / "revisit", 0.05, 2.0), verified);
  for (size_t k = 0; k < parsed.at("candidates").size(); ++k) {
    const auto& diagnostic = parsed.at("candidates")[k];
    const auto& loop = parsed_loops.at("candidates").at(k);
    if (!diagnostic.at("verified").get<bool>()) continue;
    const geometry::Rigid3d query_from_match = FromTumValues(diagnostic.at("query_from_match"));
    const geometry::Rigid3d match_from_query = FromTumValues(loop.at("match_from_query"));
    EXPECT_LT((query_from_match * match_from_query).translation.norm(), 1e-9) << loop.dump();
    EXPECT_LT(geometry::RotationAngleRad((query_from_match * match_from_query).rotation), 1e-9) << loop.dump();
  }
  EXPECT_EQ(candidates[1], candidates[2]);
  EXPECT_EQ(loops[1], loops[2]);
}

TEST_F(AppearanceCli, MissingVocabularyIsOneLineExit2) {
  const CommandResult r = RunSlam("appearance " + (Dir() / "revisit").string() + " --vocab " + (Dir() / "none.vocab").string() +
                                      " --out " + (Dir() / "o1").string(),
                                  Dir());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(Lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("none.vocab"), std::string::npos) << r.err;
  const CommandResult info = RunSlam("vocab info " + (Dir() / "none.vocab").string(), Dir());
  EXPECT_EQ(info.exit_code, 2);
  EXPECT_EQ(Lines(info.err), 1) << info.err;
}

TEST_F(AppearanceCli, TruncatedVocabularyIsOneLineExit2) {
  ASSERT_EQ(train_.exit_code, 0) << train_.err;
  const std::string bytes = testing::ReadTextFile(Vocab());
  const fs::path truncated = Dir() / "truncated.vocab";
  std::ofstream(truncated, std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  const CommandResult r = RunSlam("appearance " + (Dir() / "revisit").string() + " --vocab " + truncated.string() + " --out " +
                                      (Dir() / "o2").string(),
                                  Dir());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(Lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("truncated.vocab"), std::string::npos) << r.err;
}

// A truncated image (read on a worker thread): one line naming it, exit 2, and run.json in the
// output folder says the run failed.
TEST_F(AppearanceCli, TruncatedImageIsOneLineExit2AndAFailedRunJson) {
  ASSERT_EQ(train_.exit_code, 0) << train_.err;
  const fs::path copy = Dir() / "revisit_truncated";
  fs::copy(Dir() / "revisit", copy, fs::copy_options::recursive);
  const fs::path image = copy / "left" / "000004.png";
  const std::string bytes = testing::ReadTextFile(image);
  std::ofstream(image, std::ios::binary | std::ios::trunc) << bytes.substr(0, bytes.size() / 2);
  const fs::path out = Dir() / "o_truncated";
  const CommandResult r = RunSlam("appearance " + copy.string() + " --vocab " + Vocab().string() + " --out " + out.string() +
                                      " --frame-step 1",
                                  Dir());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(Lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("000004.png"), std::string::npos) << r.err;
  const nlohmann::json run = io::ReadJsonFile(out / "run.json");
  EXPECT_EQ(run.at("status"), "failed");
  EXPECT_NE(run.at("message").get<std::string>().find("000004.png"), std::string::npos);
  EXPECT_FALSE(fs::exists(out / "loops.json"));
}

TEST_F(AppearanceCli, UnknownOptionKeyIsOneLineExit2) {
  ASSERT_EQ(train_.exit_code, 0) << train_.err;
  const CommandResult r = RunSlam("appearance " + (Dir() / "revisit").string() + " --vocab " + Vocab().string() + " --out " +
                                      (Dir() / "o3").string() + " --set loop.appearance.sequence.bogus=1",
                                  Dir());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(Lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("bogus"), std::string::npos) << r.err;
  const CommandResult t = RunSlam("vocab train --datasets " + (Dir() / "revisit").string() + " --out " + (Dir() / "x.vocab").string() +
                                      " --set vocab.bogus=1",
                                  Dir());
  EXPECT_EQ(t.exit_code, 2);
  EXPECT_EQ(Lines(t.err), 1) << t.err;
  EXPECT_NE(t.err.find("bogus"), std::string::npos) << t.err;
}

// `run --vocab`: the appearance pass after the last frame, over the keyframes, closing whatever
// its loops ask (no gate): the plumbing from sequences to verified loop edges to the closed map.
TEST_F(AppearanceCli, RunWithVocabularyAddsTheAppearancePass) {
  ASSERT_EQ(train_.exit_code, 0) << train_.err;
  const fs::path out = Dir() / "run_pass";
  const CommandResult run = RunWithPass(out, " --set loop.appearance_min_correction_sigmas=0");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  for (const char* file : {"similarity.png", "similarity_clean.png", "loops.json", "trajectory_closed.txt"}) {
    EXPECT_TRUE(fs::exists(out / file)) << file;
  }
  const nlohmann::json summary = io::ReadJsonFile(out / "run.json").at("loops").at("appearance");
  EXPECT_EQ(summary.at("keyframes").get<int>(), io::ReadJsonFile(out / "run.json").at("keyframes").get<int>());
  const nlohmann::json config = io::ReadJsonFile(out / "config.json");
  EXPECT_TRUE(config.at("loop").at("appearance_enabled").get<bool>());
  EXPECT_EQ(config.at("loop").at("appearance").at("sequence").at("min_separation"), 3);
  int accepted = 0;
  const nlohmann::json loops = io::ReadJsonFile(out / "loops.json");
  for (const auto& c : loops.at("candidates")) {
    EXPECT_EQ(c.at("detector"), "sequence");
    EXPECT_LT(c.at("match_frame").get<int>(), c.at("query_frame").get<int>());
    accepted += c.at("accepted").get<bool>();
  }
  // The loop poses reach loops.json from the pass too.
  EXPECT_GE(ExpectLoopPosesNearGroundTruth(loops, Dir() / "revisit", 0.05, 2.0), accepted);
  // appearance_frames.txt: the matrix rows' keyframes, which every sequence candidate queries from.
  const io::StampedTrajectory rows = io::ReadTumTrajectory(out / "appearance_frames.txt");
  EXPECT_EQ(static_cast<int>(rows.size()), summary.at("keyframes").get<int>());
  std::set<std::int64_t> keyframe_stamps, row_stamps;
  for (const io::StampedPose& k : io::ReadTumTrajectory(out / "keyframes.txt")) keyframe_stamps.insert(k.timestamp_ns);
  for (const io::StampedPose& row : rows) {
    EXPECT_TRUE(keyframe_stamps.count(row.timestamp_ns)) << row.timestamp_ns;
    row_stamps.insert(row.timestamp_ns);
  }
  const io::StampedTrajectory truth = io::ReadTumTrajectory(Dir() / "revisit" / "groundtruth.txt");
  for (const auto& c : loops.at("candidates")) {
    EXPECT_TRUE(row_stamps.count(truth.at(c.at("query_frame").get<size_t>()).timestamp_ns)) << c.dump();
    EXPECT_TRUE(row_stamps.count(truth.at(c.at("match_frame").get<size_t>()).timestamp_ns)) << c.dump();
  }
  // A run into the same folder without the pass leaves no appearance_frames.txt of the last one.
  const CommandResult plain = RunSlam("run " + (Dir() / "revisit").string() + " --out " + out.string() + " --quiet", Dir());
  ASSERT_EQ(plain.exit_code, 0) << plain.err;
  EXPECT_FALSE(fs::exists(out / "appearance_frames.txt"));
  // Every accepted appearance loop with the geometry's own counts is one edge of the pose graph
  // (those accepted from a confirmed sequence's lower counts are not).
  EXPECT_LE(summary.at("loop_edges").get<int>(), accepted) << summary.dump();
  // The second pass along the wall is a verified loop, closed by the pose graph.
  EXPECT_GE(summary.at("loop_edges").get<int>(), 1) << summary.dump();
  EXPECT_TRUE(summary.at("closed").get<bool>()) << summary.dump();
  EXPECT_FALSE(summary.at("map_already_agrees").get<bool>()) << summary.dump();
}

// The same run with the default gate: the odometry along the wall is good to about a centimetre,
// so the loops ask for less than 3 sigmas of their own noise and the map is left as it was.
TEST_F(AppearanceCli, AppearancePassLeavesAMapThatAlreadyAgreesWithItsLoops) {
  ASSERT_EQ(train_.exit_code, 0) << train_.err;
  const fs::path out = Dir() / "run_gate";
  const CommandResult run = RunWithPass(out);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const nlohmann::json summary = io::ReadJsonFile(out / "run.json").at("loops").at("appearance");
  ASSERT_GE(summary.at("loop_edges").get<int>(), 1) << summary.dump();
  const double sigma_m = 0.02, sigma_deg = 0.5, sigmas = 3;  // LoopOptions defaults
  EXPECT_LE(summary.at("median_correction_m").get<double>(), sigmas * sigma_m) << summary.dump();
  EXPECT_LE(summary.at("median_correction_deg").get<double>(), sigmas * sigma_deg) << summary.dump();
  EXPECT_TRUE(summary.at("map_already_agrees").get<bool>()) << summary.dump();
  EXPECT_FALSE(summary.at("closed").get<bool>()) << summary.dump();
  EXPECT_EQ(summary.at("landmarks_moved").get<int>(), 0);
  // Not moved: the closed trajectory is the online one.
  const auto online = io::ReadTumTrajectory(out / "trajectory.txt");
  const auto closed = io::ReadTumTrajectory(out / "trajectory_closed.txt");
  ASSERT_EQ(online.size(), closed.size());
  for (size_t i = 0; i < online.size(); ++i) {
    EXPECT_LT((online[i].world_from_cam.translation - closed[i].world_from_cam.translation).norm(), 1e-9) << i;
  }
}

TEST_F(AppearanceCli, RunWithMissingVocabularyFailsBeforeTheFirstFrame) {
  const fs::path out = Dir() / "run_novocab";
  const CommandResult r = RunSlam("run " + (Dir() / "revisit").string() + " --out " + out.string() + " --vocab " +
                                      (Dir() / "none.vocab").string() + " --quiet",
                                  Dir());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(Lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("none.vocab"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out / "trajectory.txt"));
  EXPECT_EQ(io::ReadJsonFile(out / "run.json").at("status"), "failed");
  // Enabled without a vocabulary: the option check names the missing field.
  const CommandResult c = RunSlam("run " + (Dir() / "revisit").string() + " --out " + (Dir() / "run_nofile").string() +
                                      " --quiet --set loop.appearance_enabled=true",
                                  Dir());
  EXPECT_EQ(c.exit_code, 2);
  EXPECT_NE(c.err.find("appearance_vocabulary"), std::string::npos) << c.err;
}

}  // namespace
}  // namespace loopbench::slam
