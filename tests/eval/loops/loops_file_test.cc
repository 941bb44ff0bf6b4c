#include "eval/loops/loops_file.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <limits>

#include "slam/io/error.h"
#include "slam/io/json_file.h"
#include "tests/testing/paths.h"

namespace loopbench::eval {
namespace {

nlohmann::json Valid() {
  return nlohmann::json::parse(R"({"schema": "loopbench.loops/1", "candidates": [
      {"query_frame": 812, "match_frame": 35, "detector": "vote", "score": 0.42,
       "verified": true, "accepted": true, "inliers": 57}]})");
}

// The error message of parsing `json`, or "" when it parses.
std::string ErrorOf(const nlohmann::json& json, int num_frames = 0) {
  try {
    LoopCandidatesFromJson(json, "run/loops.json", num_frames);
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos);  // one line
    return e.what();
  }
  return "";
}

TEST(LoopsFile, RoundTrips) {
  loopbench::testing::ScratchDir scratch;
  const std::vector<LoopCandidate> written = {{812, 35, "vote", 0.42, true, true, 57}, {9, 3, "bow", -1.5, false, false, 0}};
  WriteLoopsFile(scratch.path() / "loops.json", written);
  const std::vector<LoopCandidate> read = ReadLoopsFile(scratch.path() / "loops.json");
  ASSERT_EQ(read.size(), 2u);
  for (std::size_t k = 0; k < 2; ++k) {
    EXPECT_EQ(read[k].query_frame, written[k].query_frame);
    EXPECT_EQ(read[k].match_frame, written[k].match_frame);
    EXPECT_EQ(read[k].detector, written[k].detector);
    EXPECT_EQ(read[k].score, written[k].score);
    EXPECT_EQ(read[k].verified, written[k].verified);
    EXPECT_EQ(read[k].accepted, written[k].accepted);
    EXPECT_EQ(read[k].inliers, written[k].inliers);
  }
  EXPECT_EQ(ErrorOf(Valid()), "");
}

TEST(LoopsFile, ErrorsNameTheFileAndTheKey) {
  nlohmann::json j = Valid();
  j["schema"] = "loopbench.loops/2";
  EXPECT_NE(ErrorOf(j).find("run/loops.json: schema: \"loopbench.loops/2\"; expected \"loopbench.loops/1\""), std::string::npos);

  j = Valid();
  j["candidates"][0].erase("score");
  EXPECT_NE(ErrorOf(j).find("run/loops.json: candidates[0].score: missing"), std::string::npos) << ErrorOf(j);

  j = Valid();
  j["candidates"][0]["scor"] = 1;
  EXPECT_NE(ErrorOf(j).find("candidates[0].scor: unknown key"), std::string::npos) << ErrorOf(j);

  j = Valid();
  j["candidates"][0]["query_frame"] = "812";
  EXPECT_NE(ErrorOf(j).find("candidates[0].query_frame: expected an integer"), std::string::npos) << ErrorOf(j);

  j = Valid();
  j["candidates"][0]["accepted"] = 1;
  EXPECT_NE(ErrorOf(j).find("candidates[0].accepted: expected true or false"), std::string::npos) << ErrorOf(j);

  j = Valid();
  j["candidates"][0]["match_frame"] = 900;
  EXPECT_NE(ErrorOf(j).find("candidates[0].match_frame: 900; expected < query_frame 812"), std::string::npos) << ErrorOf(j);

  EXPECT_NE(ErrorOf(Valid(), 500).find("candidates[0].query_frame: 812; expected a frame index < 500"), std::string::npos);

  j = Valid();
  j["candidates"][0]["inliers"] = -1;
  EXPECT_NE(ErrorOf(j).find("candidates[0].inliers"), std::string::npos);

  j = Valid();
  j["candidates"][0]["detector"] = "all";
  EXPECT_NE(ErrorOf(j).find("candidates[0].detector"), std::string::npos);

  j = Valid();
  j["extra"] = 1;
  EXPECT_NE(ErrorOf(j).find("run/loops.json: extra: unknown key"), std::string::npos) << ErrorOf(j);

  j = Valid();
  j.erase("candidates");
  EXPECT_NE(ErrorOf(j).find("candidates: missing"), std::string::npos);
  EXPECT_NE(ErrorOf(nlohmann::json::array()).find("top level"), std::string::npos);
}

TEST(LoopsFile, MatchFromQueryRoundTripsAndIsOptional) {
  loopbench::testing::ScratchDir scratch;
  LoopCandidate with_pose{812, 35, "vote", 0.42, true, true, 57};
  with_pose.match_from_query = geometry::Rigid3d(
      Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, -2, 0.5).normalized())), Eigen::Vector3d(-6.25, 0.125, 3.5));
  const LoopCandidate without_pose{9, 3, "bow", -1.5, false, false, 0};
  WriteLoopsFile(scratch.path() / "loops.json", {with_pose, without_pose});
  const nlohmann::json written = io::ReadJsonFile(scratch.path() / "loops.json");
  EXPECT_EQ(written["candidates"][0]["match_from_query"].size(), 7u);
  EXPECT_FALSE(written["candidates"][1].contains("match_from_query"));  // written only when set
  const std::vector<LoopCandidate> read = ReadLoopsFile(scratch.path() / "loops.json");
  ASSERT_EQ(read.size(), 2u);
  ASSERT_TRUE(read[0].match_from_query.has_value());
  EXPECT_LT((read[0].match_from_query->translation - with_pose.match_from_query->translation).norm(), 1e-12);
  EXPECT_LT((read[0].match_from_query->rotation.coeffs() - with_pose.match_from_query->rotation.coeffs()).norm(), 1e-12);
  EXPECT_FALSE(read[1].match_from_query.has_value());

  // TUM order [tx, ty, tz, qx, qy, qz, qw]; a quaternion within 1e-3 of unit norm is normalised.
  nlohmann::json j = Valid();
  const double s = std::sqrt(0.5) * 1.0005;
  j["candidates"][0]["match_from_query"] = {1, 2, 3, 0, 0, s, s};
  const std::vector<LoopCandidate> parsed = LoopCandidatesFromJson(j, "run/loops.json");
  ASSERT_TRUE(parsed[0].match_from_query.has_value());
  EXPECT_LT((parsed[0].match_from_query->translation - Eigen::Vector3d(1, 2, 3)).norm(), 1e-15);
  EXPECT_NEAR(parsed[0].match_from_query->rotation.norm(), 1.0, 1e-15);
  // 90 deg about z: the query camera's x axis is the match camera's y axis.
  EXPECT_LT((parsed[0].match_from_query->rotation * Eigen::Vector3d::UnitX() - Eigen::Vector3d::UnitY()).norm(), 1e-12);
}

TEST(LoopsFile, MalformedMatchFromQueryNamesTheKey) {
  const std::string expected = "run/loops.json: candidates[1].match_from_query: expected 7 finite numbers [tx, ty, tz, qx, qy, qz, qw]";
  nlohmann::json two = Valid();
  two["candidates"].push_back(two["candidates"][0]);  // the error must name the second candidate
  const auto error_with = [&](const nlohmann::json& pose) {
    nlohmann::json j = two;
    j["candidates"][1]["match_from_query"] = pose;
    return ErrorOf(j);
  };
  EXPECT_EQ(error_with({0, 0, 0, 0, 0, 0}), expected);                  // 6 numbers
  EXPECT_EQ(error_with({0, 0, 0, 0, 0, 0, 1, 0}), expected);            // 8 numbers
  EXPECT_EQ(error_with("0 0 0 0 0 0 1"), expected);                     // a string
  EXPECT_EQ(error_with({0, 0, nullptr, 0, 0, 0, 1}), expected);         // null, as a writer's NaN becomes
  EXPECT_EQ(error_with({0, 0, "nan", 0, 0, 0, 1}), expected);           // a string element
  EXPECT_EQ(error_with(nullptr), expected);                             // present but null is no "absent"
  EXPECT_EQ(error_with({0, 0, 0, 0, 0, 0, std::numeric_limits<double>::infinity()}), expected);
  const std::string norm = error_with({0, 0, 0, 0, 0, 0, 2});
  EXPECT_EQ(norm.rfind("run/loops.json: candidates[1].match_from_query: quaternion (qx, qy, qz, qw) of norm 2;", 0), 0u) << norm;
  EXPECT_NE(norm.find("expected a unit quaternion"), std::string::npos) << norm;
  EXPECT_NE(error_with({0, 0, 0, 0, 0, 0, 1.002}).find("of norm 1.002;"), std::string::npos);
  EXPECT_EQ(error_with({0, 0, 0, 0, 0, 0, 1.0009}), "");
  EXPECT_NE(error_with({0, 0, 0, 0, 0, 0, 0}).find("of norm 0;"), std::string::npos);
  // The key is known now, a near miss of it is not.
  nlohmann::json typo = two;
  typo["candidates"][1]["match_from_querry"] = {0, 0, 0, 0, 0, 0, 1};
  EXPECT_NE(ErrorOf(typo).find("candidates[1].match_from_querry: unknown key"), std::string::npos) << ErrorOf(typo);
}

TEST(LoopsFile, MalformedJsonNamesTheByte) {
  loopbench::testing::ScratchDir scratch;
  const std::filesystem::path file = scratch.path() / "loops.json";
  std::ofstream(file) << "{\"schema\": \"loopbench.loops/1\", \"candidates\": [}";
  try {
    ReadLoopsFile(file);
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(file.string() + ": byte"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace loopbench::eval
