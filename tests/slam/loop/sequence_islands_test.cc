#include "slam/loop/sequence_islands.h"

#include <gtest/gtest.h>

#include <string>

#include "slam/io/error.h"

namespace loopbench::loop {
namespace {

// Sequence 0's pairs from a pattern: C confirms (accepted), v verified only (accepted), . failed,
// n temporal neighbour, _ not tried.
void AddPairs(const std::string& pattern, int sequence, SequenceDetectorResult* result) {
  for (size_t k = 0; k < pattern.size(); ++k) {
    AppearanceCandidate c;
    c.sequence = sequence;
    c.query_frame = 500 + 5 * static_cast<int>(k);
    c.match_frame = 5 * static_cast<int>(k);
    const char code = pattern[k];
    c.verified = c.accepted = code == 'C' || code == 'v';
    c.confirms = code == 'C';
    c.near_neighbour = code == 'n';
    if (code == 'C' || code == 'v') {
      c.message = "ok";
    } else if (code == '.') {
      c.message = "too few essential-matrix inliers (9)";
    } else if (code == 'n') {
      c.message = "not more than min_time_apart_s apart";
    }
    result->candidates.push_back(c);
  }
}

SequenceDetectorResult Result(int sequences) {
  SequenceDetectorResult result;
  result.sequences.resize(static_cast<size_t>(sequences));
  return result;
}

TEST(SequenceIslands, AGapOfFailedPairsSplitsASequence) {
  SequenceDetectorResult result = Result(1);
  // An island of 2 confirming pairs among 5 tried, a gap of 4 failures (a neighbour and an
  // untried pair inside it split nothing), then the body.
  AddPairs("C.v.C" "..n_.." "CCCCCvCCC", 0, &result);
  const auto islands = SequenceIslands(result, 4);
  ASSERT_EQ(islands.size(), 1u);
  ASSERT_EQ(islands[0].size(), 2u);
  EXPECT_EQ(islands[0][0], (std::vector<size_t>{0, 1, 2, 3, 4}));
  EXPECT_EQ(islands[0][1].front(), 11u);
  EXPECT_EQ(islands[0][1].size(), 9u);
  EXPECT_EQ(SequenceIslands(result, 5)[0].size(), 1u);  // 4 failures do not split at 5
}

TEST(SequenceIslands, AnIslandWithoutItsOwnEvidenceIsUnaccepted) {
  SequenceDetectorOptions options;
  options.island_gap_pairs = 4;
  ASSERT_EQ(options.min_verified_pairs, 3);
  ASSERT_EQ(options.min_verified_fraction, 0.5);
  SequenceDetectorResult result = Result(2);
  // Sequence 0: a weak island (2 of 5 confirm: fewer than min_verified_pairs), the body, and a
  // strong island (4 of 6) past another gap. Sequence 1: one island only, however weak.
  AddPairs("C.v.C" "...." "CCCCCvCCC" "....." "CC.C.C", 0, &result);
  AddPairs("C...v", 1, &result);
  const int rejected = RejectUnconfirmedIslands(options, &result);
  EXPECT_EQ(rejected, 3);  // the weak island's accepted pairs: C, v, C
  for (size_t k = 0; k < result.candidates.size(); ++k) {
    const AppearanceCandidate& c = result.candidates[k];
    const bool weak_island = c.sequence == 0 && k < 5;
    EXPECT_EQ(c.unconfirmed_island, weak_island && c.verified) << k;
    if (weak_island) {
      EXPECT_FALSE(c.accepted) << k;
    } else {
      EXPECT_EQ(c.accepted, c.verified) << k;
    }
  }
  // Off: nothing changes.
  SequenceDetectorResult again = Result(1);
  AddPairs("C.v.C" "...." "CCCCCvCCC", 0, &again);
  options.island_gap_pairs = 0;
  EXPECT_EQ(RejectUnconfirmedIslands(options, &again), 0);
  EXPECT_TRUE(again.candidates[0].accepted);
}

TEST(SequenceIslands, TheBodyIsTheIslandWithTheMostConfirmingPairs) {
  SequenceDetectorOptions options;
  options.island_gap_pairs = 3;
  SequenceDetectorResult result = Result(1);
  // Two islands that both fail the fraction on their own: the one with more confirming pairs
  // (4 of 11) is the body and stays; the other (3 of 7) goes.
  AddPairs("C..C..C" "..." "CC..vv.CC.v", 0, &result);
  EXPECT_EQ(RejectUnconfirmedIslands(options, &result), 3);
  EXPECT_FALSE(result.candidates[0].accepted);
  EXPECT_TRUE(result.candidates[10].accepted);
}

TEST(SequenceDetectorOptions, IslandGapRoundTripsAndIsChecked) {
  const SequenceDetectorOptions read = ReadSequenceDetectorOptions({{"island_gap_pairs", 6}}, "cfg.json");
  EXPECT_EQ(read.island_gap_pairs, 6);
  EXPECT_EQ(ToJson(ReadSequenceDetectorOptions(ToJson(read), "cfg.json")), ToJson(read));
  EXPECT_THROW(ReadSequenceDetectorOptions({{"island_gap_pairs", -1}}, "cfg.json"), InputError);
}

}  // namespace
}  // namespace loopbench::loop
