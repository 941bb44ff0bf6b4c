#include "slam/loop/sequence_detector.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <mutex>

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

// The office's reversed-lap turn: 12 pairs confirm the sequence, 9 fail the geometry and 8 more
// verify but are temporal neighbours (near_revisit_s). Those 8 count neither way: 12 >= 0.5 x 21
// confirms it; counted as tried (12 < 0.5 x 29) they would reject a true revisit.
TEST(SequenceEvidence, TemporalNeighboursCountNeitherWay) {
  std::vector<AppearanceCandidate> pairs;
  for (int k = 0; k < 12; ++k) pairs.push_back(Verified(0.1 * k, false));
  for (int k = 0; k < 9; ++k) {
    AppearanceCandidate failed;
    failed.message = "3-D alignment: too few inliers (4)";
    pairs.push_back(failed);
  }
  for (int k = 0; k < 8; ++k) {
    AppearanceCandidate neighbour;
    neighbour.near_neighbour = true;
    neighbour.message = "closer than near_revisit_s in time and near_min_displacement_m in space: a neighbour, not a return";
    pairs.push_back(neighbour);
  }
  AppearanceCandidate skipped;  // not tried (verify_step): no message
  pairs.push_back(skipped);
  std::vector<AppearanceCandidate*> tried;
  for (auto& c : pairs) tried.push_back(&c);
  const SequenceEvidence evidence = CountEvidence(tried);
  EXPECT_EQ(evidence.confirming_pairs, 12);
  EXPECT_EQ(evidence.tried_pairs, 21);
  SequenceDetectorOptions options;
  options.min_verified_fraction = 0.5;
  options.min_verified_pairs = 3;
  EXPECT_TRUE(IsConfirmed(evidence, options));
  EXPECT_FALSE(IsConfirmed({12, 29}, options));
  options.min_verified_pairs = 13;
  EXPECT_FALSE(IsConfirmed(evidence, options));
}

// A corner-matcher pose counts only next to a pair the SIFT geometry verified that agrees with
// it; another corner pose is no such reference.
TEST(CornerPoseNeighbours, NeedAnAgreeingSiftVerifiedNeighbour) {
  SequenceDetectorOptions options;
  options.corner_pose_neighbour_pairs = 3;
  options.neighbour_agreement_m = 0.5;
  auto corner = [](double camera_x_m) {
    AppearanceCandidate c = Verified(camera_x_m, false);
    c.corner_pose = true;
    return c;
  };
  // 0: SIFT; 1: corner pose agreeing; 2: corner pose 3 m off; 3-5: SIFT failures; 6, 7: corner
  // poses with only each other (and the failures) within 3 positions.
  std::vector<AppearanceCandidate> pairs = {Verified(0.0, false), corner(0.2), corner(3.4), {}, {}, {}, corner(1.2), corner(1.4)};
  for (int k = 3; k <= 5; ++k) pairs[k].message = "3-D alignment: too few inliers (2)";
  std::vector<AppearanceCandidate*> sequence;
  for (auto& c : pairs) sequence.push_back(&c);
  CheckCornerPoseNeighbours(sequence, options);
  EXPECT_TRUE(pairs[1].verified && pairs[1].accepted);
  EXPECT_FALSE(pairs[2].verified || pairs[2].accepted);
  EXPECT_NE(pairs[2].message.find("corner pose agrees with no pair"), std::string::npos) << pairs[2].message;
  EXPECT_FALSE(pairs[6].verified);
  EXPECT_FALSE(pairs[7].verified);
  EXPECT_TRUE(pairs[0].verified);  // SIFT poses are not judged
  // The key is read and checked.
  EXPECT_EQ(ReadSequenceDetectorOptions({{"corner_pose_neighbour_pairs", 5}}, "x").corner_pose_neighbour_pairs, 5);
  EXPECT_THROW(ReadSequenceDetectorOptions({{"corner_pose_neighbour_pairs", 0}}, "x"), InputError);
  EXPECT_FALSE(ReadSequenceDetectorOptions({{"corner_pose", {{"enabled", false}}}}, "x").corner_pose.enabled);
}

// A pose from the geometry's guided pairs counts, like a corner pose, only next to an agreeing pair
// verified from the ratio test; neither a corner pose nor another guided pose is such a reference.
TEST(GuidedPoseNeighbours, NeedAnAgreeingRatioTestVerifiedNeighbour) {
  SequenceDetectorOptions options;
  options.corner_pose_neighbour_pairs = 3;
  options.neighbour_agreement_m = 0.5;
  auto guided = [](double camera_x_m) {
    AppearanceCandidate c = Verified(camera_x_m, false);
    c.guided = true;
    return c;
  };
  AppearanceCandidate corner = Verified(1.3, false);
  corner.corner_pose = true;
  // 0: ratio test; 1: guided agreeing; 2: guided 3 m off; 3-5: failures; 6: guided next to a
  // corner pose (7) and another guided pose (8) that agree with it, but no ratio-test pair.
  std::vector<AppearanceCandidate> pairs = {Verified(0.0, false), guided(0.2), guided(3.4), {}, {}, {}, guided(1.2), corner, guided(1.4)};
  for (int k = 3; k <= 5; ++k) pairs[k].message = "3-D alignment: too few inliers (2)";
  std::vector<AppearanceCandidate*> sequence;
  for (auto& c : pairs) sequence.push_back(&c);
  CheckCornerPoseNeighbours(sequence, options);
  EXPECT_TRUE(pairs[0].verified);
  EXPECT_TRUE(pairs[1].verified && pairs[1].accepted);
  EXPECT_FALSE(pairs[2].verified || pairs[2].accepted);
  EXPECT_NE(pairs[2].message.find("guided pose agrees with no pair"), std::string::npos) << pairs[2].message;
  EXPECT_FALSE(pairs[6].verified);
  EXPECT_FALSE(pairs[8].verified);
  // The corner pose has no ratio-test pair within 3 positions either.
  EXPECT_FALSE(pairs[7].verified);
  EXPECT_NE(pairs[7].message.find("corner pose agrees with no pair"), std::string::npos) << pairs[7].message;
}

// Extension past the ends of an accepted sequence: rows of frame 5 r; the sequence pairs rows
// (12, 0), (13, 1), (14, 2). Before its start the match side is at the matrix's edge, so the
// path runs on along the query rows (11, 0), (10, 0) until min_separation (10) stops it; after
// its end it goes on diagonally, over one failing pair (row 16) with extend_max_gap 1, and stops
// there with 0. A second, not accepted sequence is not extended.
TEST(SequenceExtension, RunsOnPastBothEndsWhileTheGeometryVerifies) {
  auto make_result = [] {
    SequenceDetectorResult result;
    for (int r = 0; r < 20; ++r) result.frames.push_back(5 * r);
    Sequence sequence;
    sequence.pairs = {{12, 0}, {13, 1}, {14, 2}};
    Sequence other;
    other.pairs = {{18, 5}, {19, 6}};
    result.sequences = {sequence, other};
    result.p_values = {1e-6, 1e-6};
    for (size_t s = 0; s < 2; ++s) {
      for (const auto& [i, j] : result.sequences[s].pairs) {
        AppearanceCandidate c = Verified(0.1 * i, false);
        c.query_frame = 5 * i;
        c.match_frame = 5 * j;
        c.sequence = static_cast<int>(s);
        result.candidates.push_back(c);
      }
    }
    return result;
  };
  // The chains (sequence and direction) run in parallel: `tried` collects the calls under a
  // lock and is compared sorted; the appended candidates keep chain order.
  std::vector<std::pair<int, int>> tried;
  std::mutex tried_mutex;
  auto sorted = [](std::vector<std::pair<int, int>> pairs) {
    std::sort(pairs.begin(), pairs.end());
    return pairs;
  };
  auto verify = [&](AppearanceCandidate& c) {
    {
      const std::lock_guard<std::mutex> lock(tried_mutex);
      tried.emplace_back(c.query_frame, c.match_frame);
    }
    c.verified = c.query_frame != 80;  // row 16 fails
    c.message = c.verified ? "ok" : "3-D alignment: too few inliers (3)";
    c.query_from_match = geometry::Rigid3d(Eigen::Quaterniond::Identity(), Eigen::Vector3d(-0.1 * c.query_frame / 5.0, 0, 0));
  };
  SequenceDetectorOptions options;
  options.extend_pairs = 8;
  options.extend_max_gap = 1;
  SequenceDetectorResult result = make_result();
  ExtendAcceptedSequences({true, false}, verify, options, &result);
  const std::vector<std::pair<int, int>> expected = {{55, 0}, {50, 0}, {75, 15}, {80, 20}, {85, 25}, {90, 30}, {95, 35}};
  EXPECT_EQ(sorted(tried), sorted(expected));
  ASSERT_EQ(result.candidates.size(), 5u + expected.size());
  int accepted = 0;
  for (size_t k = 5; k < result.candidates.size(); ++k) {
    const AppearanceCandidate& c = result.candidates[k];
    EXPECT_EQ(std::make_pair(c.query_frame, c.match_frame), expected[k - 5]);  // backward chain, then forward
    EXPECT_TRUE(c.extension);
    EXPECT_EQ(c.sequence, 0);
    EXPECT_EQ(c.accepted, c.query_frame != 80);
    accepted += c.accepted;
  }
  EXPECT_EQ(accepted, 6);

  tried.clear();
  options.extend_max_gap = 0;
  result = make_result();
  ExtendAcceptedSequences({true, false}, verify, options, &result);
  EXPECT_EQ(sorted(tried), sorted({{55, 0}, {50, 0}, {75, 15}, {80, 20}}));

  tried.clear();
  options.extend_pairs = 0;
  result = make_result();
  ExtendAcceptedSequences({true, true}, verify, options, &result);
  EXPECT_TRUE(tried.empty());
  EXPECT_EQ(result.candidates.size(), 5u);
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
