#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "slam/io/error.h"
#include "slam/loop/sequence_detector.h"

namespace loopbench::loop {
namespace {

// A sequence over query rows [first_query, first_query + length) matched to columns from
// first_match on, with similarity `per_step` at every step.
Sequence Streak(int first_query, int first_match, int length, double per_step) {
  Sequence sequence;
  for (int t = 0; t < length; ++t) sequence.pairs.emplace_back(first_query + t, first_match + t);
  sequence.eta = per_step * length;
  return sequence;
}

SequenceDetectorOptions Options() {
  SequenceDetectorOptions options;
  options.significance.max_p_value = 1e-3;
  return options;
}

// The twin case: rows 200..229 match their own place strongly and a look-alike at 0.69 of that
// strength; the weaker one is rejected.
TEST(LookAlike, TheWeakerMatchOfTheSameQueriesIsRejected) {
  const std::vector<Sequence> sequences = {Streak(200, 100, 30, 0.16), Streak(200, 40, 30, 0.11)};
  const std::vector<bool> look_alike = FindLookAlikes(sequences, {1e-20, 1e-9}, {5, 5}, Options());
  EXPECT_FALSE(look_alike[0]);
  EXPECT_TRUE(look_alike[1]);
}

// A place revisited in three laps: lap 3's rows match laps 1 and 2 about equally (0.9 of the
// strength): both stay. Rows shared with a weak-strength ratio but little overlap stay too.
TEST(LookAlike, EqualRevisitsAndSmallOverlapsStay) {
  const std::vector<Sequence> laps = {Streak(300, 150, 40, 0.16), Streak(300, 10, 40, 0.144)};
  EXPECT_EQ(FindLookAlikes(laps, {1e-20, 1e-15}, {5, 5}, Options()), (std::vector<bool>{false, false}));
  // Only 10 of the weaker sequence's 40 query rows are the stronger one's (< 50 %).
  const std::vector<Sequence> apart = {Streak(300, 150, 40, 0.16), Streak(330, 10, 40, 0.05)};
  EXPECT_EQ(FindLookAlikes(apart, {1e-20, 1e-15}, {5, 5}, Options()), (std::vector<bool>{false, false}));
}

// Only significant, verified sequences suppress; ratio 0 turns the rule off.
TEST(LookAlike, OnlySignificantSequencesAndRatioZeroIsOff) {
  const std::vector<Sequence> sequences = {Streak(200, 100, 30, 0.16), Streak(200, 40, 30, 0.11)};
  // The stronger one without a verified pair cannot suppress anything (a repetitive texture's
  // shifted streak that no geometry confirms).
  EXPECT_EQ(FindLookAlikes(sequences, {1e-20, 1e-9}, {0, 5}, Options()), (std::vector<bool>{false, false}));
  // The stronger one is not significant: it cannot suppress anything.
  EXPECT_EQ(FindLookAlikes(sequences, {0.5, 1e-9}, {5, 5}, Options()), (std::vector<bool>{false, false}));
  SequenceDetectorOptions off = Options();
  off.look_alike_ratio = 0;
  EXPECT_EQ(FindLookAlikes(sequences, {1e-20, 1e-9}, {5, 5}, off), (std::vector<bool>{false, false}));
  off.look_alike_ratio = 1.5;
  EXPECT_THROW(off.Check(), loopbench::InputError);
}

TEST(SequenceDetectorOptions, VerifiedPairBoundsAreChecked) {
  SequenceDetectorOptions options;
  options.min_verified_fraction = 1.2;
  EXPECT_THROW(options.Check(), loopbench::InputError);
  options.min_verified_fraction = 0.25;
  options.min_verified_pairs = 0;
  EXPECT_THROW(options.Check(), loopbench::InputError);
  options.min_verified_pairs = 3;
  EXPECT_NO_THROW(options.Check());
  // Both read back from the effective config.
  const SequenceDetectorOptions again = ReadSequenceDetectorOptions(ToJson(options), "config.json");
  EXPECT_EQ(again.min_verified_pairs, 3);
  EXPECT_EQ(again.min_verified_fraction, 0.25);
}

TEST(SequenceDetectorOptions, OverlapAndNeighbourBoundsAreCheckedAndReadBack) {
  SequenceDetectorOptions options;
  options.min_view_overlap = 1.5;
  EXPECT_THROW(options.Check(), loopbench::InputError);
  options.min_view_overlap = 0.4;
  options.near_revisit_s = -1;
  EXPECT_THROW(options.Check(), loopbench::InputError);
  options.near_revisit_s = 12;
  options.near_min_displacement_m = 1.5;
  options.significance.step_down_rounds = 2;
  const SequenceDetectorOptions again = ReadSequenceDetectorOptions(ToJson(options), "config.json");
  EXPECT_EQ(again.min_view_overlap, 0.4);
  EXPECT_EQ(again.near_revisit_s, 12);
  EXPECT_EQ(again.near_min_displacement_m, 1.5);
  EXPECT_EQ(again.significance.step_down_rounds, 2);
  EXPECT_THROW(ReadSequenceDetectorOptions({{"significance", {{"step_down_rounds", -1}}}}, "config.json"), loopbench::InputError);
  EXPECT_THROW(ReadSequenceDetectorOptions({{"confirmed_min_aligned_inliers", 2}}, "config.json"), loopbench::InputError);
  EXPECT_EQ(ReadSequenceDetectorOptions({{"confirmed_min_essential_inliers", 9}}, "config.json").confirmed_min_essential_inliers, 9);
}

// Noise, a strong loop (rows 100..139 against 10..49, 0.6) and a weak one (rows 170..184 against
// 120..134, 0.3). Against the null of the whole matrix the weak loop is not significant: the
// shuffles scatter the strong loop's cells and random alignments use them. With the strong
// loop's cells masked (as after it is confirmed) the null falls and the weak loop passes.
TEST(StepDownNull, MaskingAConfirmedLoopLowersTheNullForTheNextOne) {
  const int n = 200;
  Eigen::MatrixXd m(n, n);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j <= i; ++j) m(i, j) = m(j, i) = 0.12 * std::fmod(std::abs(std::sin(i * 12.9898 + j * 78.233)) * 43758.5453, 1.0);
  }
  for (int t = 0; t < 40; ++t) m(100 + t, 10 + t) = m(10 + t, 100 + t) = 0.6;
  for (int t = 0; t < 15; ++t) m(170 + t, 120 + t) = m(120 + t, 170 + t) = 0.3;
  SequenceOptions sequence;
  sequence.match_offset = 0.1;
  sequence.max_gap = 1;  // so that no path bridges the two loops through the noise
  SignificanceOptions significance;
  significance.num_shuffles = 60;
  const std::vector<Sequence> found = FindSequences(m, sequence);
  ASSERT_GE(found.size(), 2u);
  ASSERT_EQ(found[0].pairs.front(), std::make_pair(100, 10));
  const auto weak = std::find_if(found.begin(), found.end(), [](const Sequence& s) {
    return std::find(s.pairs.begin(), s.pairs.end(), std::make_pair(177, 127)) != s.pairs.end();
  });
  ASSERT_NE(weak, found.end());
  const NullDistribution full = ShuffleNull(m, sequence, significance);
  EXPECT_LT(full.PValue(found[0].eta), significance.max_p_value);
  EXPECT_GT(full.PValue(weak->eta), significance.max_p_value);
  const Eigen::MatrixXd masked = MaskExplainedCells(m, {found[0].pairs}, sequence);
  // The strong loop's cells (and their block radius, both triangles) are gone; the weak one's stay.
  EXPECT_LT(masked(120, 30), 0.12);
  EXPECT_LT(masked(30, 121), 0.12);
  EXPECT_EQ(masked(175, 125), 0.3);
  const NullDistribution stepped = ShuffleNull(masked, sequence, significance);
  EXPECT_LT(stepped.fit.location, full.fit.location);
  EXPECT_LT(stepped.PValue(weak->eta), significance.max_p_value);
}

}  // namespace
}  // namespace loopbench::loop

namespace loopbench::loop {
namespace {

// twin_corridors' first lap: the north segment's rows 130..159 match the south's 50..79 (s), and
// nothing stronger claims rows 130..159 yet. In the second lap, rows 300..329 match the first
// lap's north (r, accepted, strong) and the south (l, a look-alike): s joins the two places that
// l says are not one, and is rejected when it is the weaker of s and r.
struct TwinLaps {
  std::vector<Sequence> sequences = {Streak(300, 130, 30, 0.19), Streak(130, 50, 30, 0.09), Streak(300, 50, 30, 0.08)};
  std::vector<bool> accepted = {true, true, false};
  std::vector<bool> look_alike = {false, false, true};
};

TEST(TransitiveLookAlike, AFirstLapLookAlikeIsRuledOutByTheSecondLap) {
  const TwinLaps twin;
  const std::vector<bool> rejected = FindTransitiveLookAlikes(twin.sequences, twin.accepted, twin.look_alike, Options());
  EXPECT_FALSE(rejected[0]);
  EXPECT_TRUE(rejected[1]);
  EXPECT_FALSE(rejected[2]);  // already a look-alike, not accepted
}

TEST(TransitiveLookAlike, KeepsAStrongSequenceAndNeedsTheLookAlikeAndTheAnchor) {
  TwinLaps strong;
  strong.sequences[1].eta = 0.17 * 30;  // above look_alike_ratio (0.8) x the anchor's 0.19
  EXPECT_FALSE(FindTransitiveLookAlikes(strong.sequences, strong.accepted, strong.look_alike, Options())[1]);
  TwinLaps no_flag;
  no_flag.look_alike[2] = false;  // no look-alike to transfer
  EXPECT_FALSE(FindTransitiveLookAlikes(no_flag.sequences, no_flag.accepted, no_flag.look_alike, Options())[1]);
  TwinLaps no_anchor;
  no_anchor.accepted[0] = false;  // the second lap's revisit not accepted
  EXPECT_FALSE(FindTransitiveLookAlikes(no_anchor.sequences, no_anchor.accepted, no_anchor.look_alike, Options())[1]);
  TwinLaps elsewhere;
  elsewhere.sequences[1] = Streak(130, 52, 30, 0.09);  // 2 rows off (the tolerance): still closes
  EXPECT_TRUE(FindTransitiveLookAlikes(elsewhere.sequences, elsewhere.accepted, elsewhere.look_alike, Options())[1]);
  elsewhere.sequences[1] = Streak(130, 90, 30, 0.09);  // match rows 40 away from the look-alike's
  EXPECT_FALSE(FindTransitiveLookAlikes(elsewhere.sequences, elsewhere.accepted, elsewhere.look_alike, Options())[1]);
}

// The mirrored triangle (the anchor reaches s's match rows, the look-alike its query rows) is
// not used: revisits of revisits carry look-alike flags on the office and the lobby.
TEST(TransitiveLookAlike, OnlyTheDirectedTriangleCounts) {
  TwinLaps mirrored;
  mirrored.sequences[0] = Streak(300, 50, 30, 0.19);   // anchor to s's match rows
  mirrored.sequences[2] = Streak(300, 130, 30, 0.08);  // look-alike to s's query rows
  EXPECT_FALSE(FindTransitiveLookAlikes(mirrored.sequences, mirrored.accepted, mirrored.look_alike, Options())[1]);
}

TEST(TransitiveLookAlike, ZeroRowsIsOffAndTheKeyIsChecked) {
  const TwinLaps twin;
  SequenceDetectorOptions options = Options();
  options.look_alike_transitive_rows = 0;
  EXPECT_FALSE(FindTransitiveLookAlikes(twin.sequences, twin.accepted, twin.look_alike, options)[1]);
  EXPECT_EQ(ReadSequenceDetectorOptions({{"look_alike_transitive_rows", 3}}, "x").look_alike_transitive_rows, 3);
  EXPECT_THROW(ReadSequenceDetectorOptions({{"look_alike_transitive_rows", -1}}, "x"), InputError);
}

}  // namespace
}  // namespace loopbench::loop
