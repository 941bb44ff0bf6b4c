// A pair (q, b) is closed by a third pass z when accepted loops join z to q and to b and their
// poses compose to the pair's own; and AcceptTriangleConfirmed accepts a sequence that its own
// pairs confirmed too weakly on that evidence, and never a look-alike.
#include "slam/loop/triangle_confirmation.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "slam/io/error.h"
#include "slam/loop/sequence_detector.h"

namespace loopbench::loop {
namespace {

// Cameras on a line along x, all looking the same way, at row r's position x_m(r); row 40 turned
// by 5 deg about y too. world_from_cam of each row.
geometry::Rigid3d WorldFromRow(int row) {
  const double yaw_rad = row == 40 ? 5.0 * std::numbers::pi / 180.0 : 0.0;
  return geometry::Rigid3d(Eigen::Quaterniond(Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitY())),
                           Eigen::Vector3d(0.1 * row, 0.02 * row, 0));
}

// The exact loop pose between two rows: query_from_match.
geometry::Rigid3d QueryFromMatch(int query_row, int match_row) {
  return WorldFromRow(query_row).Inverse() * WorldFromRow(match_row);
}

geometry::Rigid3d Shifted(const geometry::Rigid3d& pose, double dx_m) {
  return geometry::Rigid3d(pose.rotation, pose.translation + Eigen::Vector3d(dx_m, 0, 0));
}

// z = 40 sees rows 0 and 20; the pair (20, 0) is closed through it.
TEST(TriangleIndex, ClosesAPairWhosePoseComposesThroughAThirdPass) {
  const TriangleIndex index({{40, 0, QueryFromMatch(40, 0)}, {40, 20, QueryFromMatch(40, 20)}});
  TriangleOptions options;
  options.rows = 0;
  options.min_apart_rows = 10;
  EXPECT_TRUE(index.ClosesTriangle(20, 0, QueryFromMatch(20, 0), options));
  // A pose 0.9 m off still agrees within 1 m, one 1.5 m off (an alias one period away) does not.
  EXPECT_TRUE(index.ClosesTriangle(20, 0, Shifted(QueryFromMatch(20, 0), 0.9), options));
  EXPECT_FALSE(index.ClosesTriangle(20, 0, Shifted(QueryFromMatch(20, 0), 1.5), options));
  // A pose turned 12 deg more fails the 10 deg, and passes a 15 deg agreement.
  const geometry::Rigid3d turned(QueryFromMatch(20, 0).rotation * Eigen::Quaterniond(Eigen::AngleAxisd(12.0 * std::numbers::pi / 180.0, Eigen::Vector3d::UnitZ())),
                                 QueryFromMatch(20, 0).translation);
  EXPECT_FALSE(index.ClosesTriangle(20, 0, turned, options));
  options.agreement_deg = 15;
  EXPECT_TRUE(index.ClosesTriangle(20, 0, turned, options));
  // No third pass links rows 30 and 0.
  EXPECT_FALSE(index.ClosesTriangle(30, 0, QueryFromMatch(30, 0), options));
  // z must be more than min_apart_rows from both rows: 40 is 20 rows from 20.
  options.min_apart_rows = 20;
  EXPECT_FALSE(index.ClosesTriangle(20, 0, QueryFromMatch(20, 0), options));
}

// The loops pass through rows near the pair's, not its own: rows = 1 reaches them; the offset of
// one row (0.1 m) stays within the agreement.
TEST(TriangleIndex, LoopsWithinRowsOfThePairCount) {
  const TriangleIndex index({{40, 1, QueryFromMatch(40, 1)}, {41, 19, QueryFromMatch(41, 19)}, {40, 19, QueryFromMatch(40, 19)}});
  TriangleOptions options;
  options.rows = 0;
  EXPECT_FALSE(index.ClosesTriangle(20, 0, QueryFromMatch(20, 0), options));
  options.rows = 1;
  EXPECT_TRUE(index.ClosesTriangle(20, 0, QueryFromMatch(20, 0), options));
  options.agreement_m = 0.05;  // the one-row offsets (0.1 m each) no longer fit
  EXPECT_FALSE(index.ClosesTriangle(20, 0, QueryFromMatch(20, 0), options));
}

AppearanceCandidate Pair(int sequence, int query_row, int match_row, bool confirms, double dx_m = 0) {
  AppearanceCandidate c;
  c.sequence = sequence;
  c.query_frame = 5 * query_row;
  c.match_frame = 5 * match_row;
  c.verified = c.accepted = c.confirms = confirms;
  c.query_from_match = Shifted(QueryFromMatch(query_row, match_row), dx_m);
  return c;
}

// Sequence 0 (accepted) takes rows 40-44 to 0-4, sequence 1 (accepted) takes 40-44 to 20-24;
// sequence 2 (20-24 against 0-4, under the fraction: 3 of 5 pairs confirm) is closed through them
// and accepted with its verified pairs. Sequence 3 has the same rows but poses 3 m off (a
// repeated pattern): not closed. Sequence 4 is a look-alike: never accepted.
TEST(AcceptTriangleConfirmed, AcceptsAWeakSequenceThatAThirdPassCloses) {
  SequenceDetectorResult result;
  for (int r = 0; r < 50; ++r) result.frames.push_back(5 * r);
  result.sequences.resize(5);
  result.look_alike = {false, false, false, false, true};
  for (int k = 0; k < 5; ++k) {
    result.candidates.push_back(Pair(0, 40 + k, k, true));
    result.candidates.push_back(Pair(1, 40 + k, 20 + k, true));
    result.candidates.push_back(Pair(2, 20 + k, k, k % 2 == 0));  // 3 confirm, 2 fail
    result.candidates.push_back(Pair(3, 20 + k, k, k % 2 == 0, 3.0));
    result.candidates.push_back(Pair(4, 20 + k, k, k % 2 == 0));
  }
  std::vector<bool> verified_pair;
  for (AppearanceCandidate& c : result.candidates) {
    verified_pair.push_back(c.accepted);
    if (c.sequence >= 2) c.accepted = false;  // rejected by the fraction (or as a look-alike)
  }
  std::vector<SequenceEvidence> evidence(5);
  for (SequenceEvidence& e : evidence) e = {3, 5};
  evidence[0] = evidence[1] = {5, 5};
  std::vector<bool> accepted_sequence = {true, true, false, false, false};
  SequenceDetectorOptions options;  // triangle_min_pairs 3, rows 2, 1 m, 10 deg
  AcceptTriangleConfirmed(verified_pair, evidence, std::vector<bool>(5, true), options, &accepted_sequence, &result);
  EXPECT_EQ(accepted_sequence, (std::vector<bool>{true, true, true, false, false}));
  int accepted_in_2 = 0, triangles_in_2 = 0;
  for (const AppearanceCandidate& c : result.candidates) {
    if (c.sequence == 2) {
      accepted_in_2 += c.accepted;
      triangles_in_2 += c.triangle;
      EXPECT_EQ(c.accepted, c.confirms);  // the geometry's verdict is kept
    } else if (c.sequence >= 3) {
      EXPECT_FALSE(c.accepted);
      EXPECT_FALSE(c.triangle);
    }
  }
  EXPECT_EQ(accepted_in_2, 3);
  EXPECT_EQ(triangles_in_2, 3);

  // With a fourth closed pair required, sequence 2 stays out; 0 turns the test off.
  for (const int min_pairs : {4, 0}) {
    SequenceDetectorResult again = result;
    for (AppearanceCandidate& c : again.candidates) {
      if (c.sequence >= 2) c.accepted = c.triangle = false;
    }
    std::vector<bool> flags = {true, true, false, false, false};
    options.triangle_min_pairs = min_pairs;
    AcceptTriangleConfirmed(verified_pair, evidence, std::vector<bool>(5, true), options, &flags, &again);
    EXPECT_FALSE(flags[2]) << min_pairs;
    for (const AppearanceCandidate& c : again.candidates) {
      if (c.sequence == 2) {
        EXPECT_FALSE(c.accepted) << min_pairs;
      }
    }
  }
}

TEST(SequenceDetectorOptions, TriangleKeysRoundTripAndAreChecked) {
  const SequenceDetectorOptions read = ReadSequenceDetectorOptions(
      {{"triangle_min_pairs", 5}, {"triangle_rows", 1}, {"triangle_agreement_m", 0.5}, {"triangle_agreement_deg", 7}},
      "cfg.json");
  EXPECT_EQ(read.triangle_min_pairs, 5);
  EXPECT_EQ(read.triangle_rows, 1);
  EXPECT_EQ(read.triangle_agreement_m, 0.5);
  EXPECT_EQ(read.triangle_agreement_deg, 7);
  EXPECT_EQ(ToJson(read).at("triangle_agreement_m"), 0.5);
  for (const char* bad : {R"({"triangle_min_pairs": -1})", R"({"triangle_rows": -1})", R"({"triangle_agreement_m": 0})",
                          R"({"triangle_agreement_deg": 0})"}) {
    EXPECT_THROW(ReadSequenceDetectorOptions(nlohmann::json::parse(bad), "cfg.json"), InputError) << bad;
  }
}

}  // namespace
}  // namespace loopbench::loop
