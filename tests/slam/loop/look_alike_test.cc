#include <gtest/gtest.h>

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

}  // namespace
}  // namespace loopbench::loop
