// RejectPoseJumps (SequenceDetectorOptions::pose_jump_rows): an accepted pair whose loop pose jumps
// from every accepted neighbour of its sequence is un-accepted; a pair without neighbours, and
// the neighbours of other sequences or not accepted, change nothing.
#include <gtest/gtest.h>

#include "slam/io/error.h"
#include "slam/loop/sequence_detector.h"

namespace loopbench::loop {
namespace {

// Two traversals of one straight path: row r of the first at x = 0.1 r m; the second (the
// queries) 0.3 m to the side. world_from_cam of each pass's row.
geometry::Rigid3d WorldFromRow(int row, bool second_pass) {
  return geometry::Rigid3d(Eigen::Quaterniond::Identity(),
                           Eigen::Vector3d(0.1 * row, second_pass ? 0.3 : 0.0, 0));
}

// Query row `query_row` (second pass) against match row `match_row` (first pass), its camera
// shifted dx_m along x in the match camera's frame: query_from_match.
AppearanceCandidate Pair(int sequence, int query_row, int match_row, double dx_m = 0, bool accepted = true) {
  AppearanceCandidate c;
  c.sequence = sequence;
  c.query_frame = 5 * query_row;
  c.match_frame = 5 * match_row;
  c.verified = c.accepted = c.confirms = accepted;
  geometry::Rigid3d match_from_query = WorldFromRow(match_row, false).Inverse() * WorldFromRow(query_row - 40, true);
  match_from_query.translation.x() += dx_m;
  c.query_from_match = match_from_query.Inverse();
  return c;
}

SequenceDetectorResult Rows() {
  SequenceDetectorResult result;
  for (int r = 0; r < 80; ++r) result.frames.push_back(5 * r);
  return result;
}

// Sequence 0 takes query rows 40-45 to 0-5 along the path; its pair at row 42 is aligned 2.5 m
// off (a repeated pattern one period away) and the pair at row 44 0.3 m off (noise). Its
// neighbours are 1 and 2 rows away in both images: 2 and 4 rows summed, 1 and 2 m allowed.
TEST(RejectPoseJumps, UnacceptsAPairThatJumpsFromItsNeighbours) {
  SequenceDetectorResult result = Rows();
  for (int k = 0; k < 6; ++k) result.candidates.push_back(Pair(0, 40 + k, k, k == 2 ? 2.5 : k == 4 ? 0.3 : 0.0));
  SequenceDetectorOptions options;  // pose_jump_rows 2, pose_jump_m 0.5
  RejectPoseJumps(options, &result);
  for (int k = 0; k < 6; ++k) {
    const AppearanceCandidate& c = result.candidates[static_cast<size_t>(k)];
    EXPECT_EQ(c.accepted, k != 2) << k;
    EXPECT_EQ(c.pose_jump, k == 2) << k;
    EXPECT_TRUE(c.verified) << k;  // the geometry's verdict stays
  }

  // At 0.8 m per row the 2.5 m jump fits the neighbours 2 rows away (3.2 m). Pairs 3 rows apart have no neighbour within pose_jump_rows 2, so nothing is judged;
  // pose_jump_rows 0 turns the test off.
  struct Case {
    int spacing_rows, jump_rows;
    double jump_m;
  };
  for (const Case& test : {Case{1, 2, 0.8}, Case{3, 2, 0.5}, Case{1, 0, 0.5}}) {
    SequenceDetectorResult again = Rows();
    for (int k = 0; k < 6; ++k) {
      again.candidates.push_back(Pair(0, 40 + test.spacing_rows * k, test.spacing_rows * k, k == 2 ? 2.5 : 0.0));
    }
    options.pose_jump_rows = test.jump_rows;
    options.pose_jump_m = test.jump_m;
    RejectPoseJumps(options, &again);
    for (const AppearanceCandidate& c : again.candidates) {
      EXPECT_TRUE(c.accepted) << test.spacing_rows << " " << test.jump_rows << " " << test.jump_m;
    }
  }
}

TEST(RejectPoseJumps, JudgesOnlyAgainstAcceptedPairsOfTheSameSequence) {
  SequenceDetectorResult result = Rows();
  // A lone pair 3 m off, with neighbours only in another sequence and among pairs not accepted.
  result.candidates.push_back(Pair(0, 50, 10, 3.0));
  result.candidates.push_back(Pair(1, 51, 11));
  result.candidates.push_back(Pair(1, 52, 12));
  result.candidates.push_back(Pair(0, 49, 9, 0.0, /*accepted=*/false));
  SequenceDetectorOptions options;
  RejectPoseJumps(options, &result);
  for (const AppearanceCandidate& c : result.candidates) EXPECT_FALSE(c.pose_jump);
  EXPECT_TRUE(result.candidates[0].accepted);
  EXPECT_FALSE(result.candidates[3].accepted);

  // Accepted, that neighbour does judge it.
  result.candidates[3].accepted = true;
  RejectPoseJumps(options, &result);
  EXPECT_FALSE(result.candidates[0].accepted);
  EXPECT_TRUE(result.candidates[0].pose_jump);
  // Each verdict reads the accepted set as it was before the test: two pairs that disagree and
  // have no other neighbour cannot tell which is right, and both are un-accepted, whichever
  // comes first.
  EXPECT_FALSE(result.candidates[3].accepted);
  EXPECT_TRUE(result.candidates[3].pose_jump);
}

TEST(SequenceDetectorOptions, PoseJumpKeysRoundTripAndAreChecked) {
  const SequenceDetectorOptions read =
      ReadSequenceDetectorOptions({{"pose_jump_rows", 3}, {"pose_jump_m", 0.25}}, "cfg.json");
  EXPECT_EQ(read.pose_jump_rows, 3);
  EXPECT_EQ(read.pose_jump_m, 0.25);
  EXPECT_EQ(ToJson(read).at("pose_jump_m"), 0.25);
  for (const char* bad : {R"({"pose_jump_rows": -1})", R"({"pose_jump_m": 0})"}) {
    EXPECT_THROW(ReadSequenceDetectorOptions(nlohmann::json::parse(bad), "cfg.json"), InputError) << bad;
  }
}

}  // namespace
}  // namespace loopbench::loop
