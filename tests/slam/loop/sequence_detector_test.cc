#include "slam/loop/sequence_detector.h"

#include <gtest/gtest.h>

#include "slam/io/error.h"

namespace loopbench::loop {
namespace {

// A verified candidate whose pose puts the query camera at `camera_in_match` (no rotation).
AppearanceCandidate Verified(double camera_x_m, bool stereo_only) {
  AppearanceCandidate c;
  c.verified = c.confirms = c.accepted = true;
  c.stereo_only = stereo_only;
  c.message = "ok";
  c.query_from_match = geometry::Rigid3d(Eigen::Quaterniond::Identity(), Eigen::Vector3d(-camera_x_m, 0, 0));
  return c;
}

TEST(StereoOnlyNeighbours, KeepsAgreeingAndRejectsLonePoses) {
  SequenceDetectorOptions options;
  options.neighbour_pairs = 2;
  options.neighbour_agreement_m = 0.5;
  // Pairs along a sequence: 0.2 m apart each, except the fourth, a stereo-only pose 3 m off.
  std::vector<AppearanceCandidate> pairs = {Verified(0.0, false), Verified(0.2, true), Verified(0.4, false), Verified(3.6, true),
                                            Verified(0.8, true)};
  pairs[4].verified = true;
  std::vector<AppearanceCandidate*> sequence;
  for (auto& c : pairs) sequence.push_back(&c);
  CheckStereoOnlyNeighbours(sequence, options);
  EXPECT_TRUE(pairs[1].accepted);  // agrees with both neighbours
  EXPECT_FALSE(pairs[3].verified);
  EXPECT_FALSE(pairs[3].confirms);
  EXPECT_FALSE(pairs[3].accepted);
  EXPECT_NE(pairs[3].message.find("neighbour"), std::string::npos);
  EXPECT_TRUE(pairs[4].accepted);  // two positions from the third pair: 0.4 m within 2 x 0.5 m
  EXPECT_TRUE(pairs[0].accepted && pairs[2].accepted);  // 5-point poses are not judged
}

TEST(StereoOnlyNeighbours, OffByDefaultAndWithoutNeighbours) {
  SequenceDetectorOptions options;
  EXPECT_EQ(options.neighbour_pairs, 0);
  std::vector<AppearanceCandidate> pairs = {Verified(0.0, true)};
  std::vector<AppearanceCandidate*> sequence = {&pairs[0]};
  CheckStereoOnlyNeighbours(sequence, options);
  EXPECT_TRUE(pairs[0].accepted);
  options.neighbour_pairs = 1;
  CheckStereoOnlyNeighbours(sequence, options);  // a lone stereo-only pair has nothing to agree with
  EXPECT_FALSE(pairs[0].accepted);
}

TEST(SequenceDetectorOptions, NeighbourKeysRoundTrip) {
  const SequenceDetectorOptions read = ReadSequenceDetectorOptions(
      {{"neighbour_pairs", 3}, {"neighbour_agreement_m", 0.4}, {"geometry", {{"stereo_fallback_hypotheses", 0}}}}, "cfg.json");
  EXPECT_EQ(read.neighbour_pairs, 3);
  EXPECT_EQ(read.neighbour_agreement_m, 0.4);
  EXPECT_EQ(read.geometry.stereo_fallback_hypotheses, 0);
  const SequenceDetectorOptions again = ReadSequenceDetectorOptions(ToJson(read), "cfg.json");
  EXPECT_EQ(ToJson(again), ToJson(read));
  EXPECT_THROW(ReadSequenceDetectorOptions({{"neighbour_agreement_m", 0}}, "cfg.json"), loopbench::InputError);
}

}  // namespace
}  // namespace loopbench::loop
