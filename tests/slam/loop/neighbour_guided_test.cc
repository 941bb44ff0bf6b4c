#include "slam/loop/neighbour_guided.h"

#include <gtest/gtest.h>

#include <cmath>

#include "slam/io/error.h"

namespace loopbench::loop {
namespace {

// A candidate of sequence `s` the geometry ran on: confirming and accepted, or failed.
AppearanceCandidate Pair(int s, int query_frame, bool confirms) {
  AppearanceCandidate c;
  c.sequence = s;
  c.query_frame = query_frame;
  c.match_frame = query_frame - 500;
  c.verified = c.confirms = c.accepted = confirms;
  if (confirms) {
    c.message = "ok";
  } else {
    c.message = "too few essential-matrix inliers (9)";
  }
  return c;
}

TEST(NeighbourGuidedRetries, EachFailedPairGetsItsNearestConfirmingLender) {
  // Sequence 0 along its pairs: C . . C . . . . C (C confirms); max 3 positions.
  std::vector<AppearanceCandidate> pairs;
  const bool confirming[] = {true, false, false, true, false, false, false, false, true};
  for (int k = 0; k < 9; ++k) pairs.push_back(Pair(0, 600 + 5 * k, confirming[k]));
  const std::vector<NeighbourGuidedRetry> retries = SelectNeighbourGuidedRetries(pairs, {true}, 3, 0.32);
  // Pair 1: 1 after pair 0. Pair 2: 1 before pair 3 (nearer than pair 0). Pair 4: 1 after pair 3.
  // Pair 5: 2 after 3 and 3 before 8: 3. Pair 6: 3 after 3 and 2 before 8: 8. Pair 7: 1 before 8.
  ASSERT_EQ(retries.size(), 6u);
  const int lender_of[] = {0, 3, 3, 3, 8, 8};
  const int positions[] = {1, 1, 1, 2, 2, 1};
  const int retried[] = {1, 2, 4, 5, 6, 7};
  for (size_t r = 0; r < retries.size(); ++r) {
    EXPECT_EQ(retries[r].candidate, &pairs[static_cast<size_t>(retried[r])]) << r;
    EXPECT_EQ(retries[r].lender, &pairs[static_cast<size_t>(lender_of[r])]) << r;
    EXPECT_EQ(retries[r].positions, positions[r]) << r;
  }
}

TEST(NeighbourGuidedRetries, TheEarlierOfTwoEquallyNearLendersLends) {
  std::vector<AppearanceCandidate> pairs = {Pair(0, 600, true), Pair(0, 605, false), Pair(0, 610, true)};
  const std::vector<NeighbourGuidedRetry> retries = SelectNeighbourGuidedRetries(pairs, {true}, 3, 0.32);
  ASSERT_EQ(retries.size(), 1u);
  EXPECT_EQ(retries[0].lender, &pairs[0]);
}

TEST(NeighbourGuidedRetries, OnlyFailedGeometryOfAcceptedSequencesWithinReach) {
  std::vector<AppearanceCandidate> pairs = {Pair(0, 600, true), Pair(0, 605, false), Pair(0, 610, false),
                                            Pair(0, 615, false), Pair(0, 620, false), Pair(0, 625, false),
                                            Pair(1, 900, true), Pair(1, 905, false)};
  pairs[1].message.clear();  // verify_step skipped it: the geometry never ran
  pairs[2].near_neighbour = true;
  pairs[3].view_overlap = 0.2;  // its pose put the cameras apart: rejected by the overlap test
  pairs[4].view_overlap = 0.5;  // a pose that passed the overlap test and failed later: retried
  // pairs[5] is 5 positions from the only lender: out of reach at 4.
  AppearanceCandidate extension = Pair(0, 630, false);
  extension.extension = true;
  pairs.push_back(extension);
  const std::vector<NeighbourGuidedRetry> retries = SelectNeighbourGuidedRetries(pairs, {true, false}, 4, 0.32);
  ASSERT_EQ(retries.size(), 1u);  // sequence 1 is not accepted
  EXPECT_EQ(retries[0].candidate, &pairs[4]);
  EXPECT_EQ(retries[0].positions, 4);
  EXPECT_TRUE(SelectNeighbourGuidedRetries(pairs, {true, true}, 0, 0.32).empty());  // 0 = off
  EXPECT_EQ(SelectNeighbourGuidedRetries(pairs, {true, true}, 5, 0.32).size(), 3u);  // + pairs 5 and 7
}

TEST(NeighbourGuidedRetries, AnAcceptedPairThatDoesNotConfirmLendsNothing) {
  std::vector<AppearanceCandidate> pairs = {Pair(0, 600, true), Pair(0, 605, false)};
  pairs[0].confirms = false;  // a guided or corner pose: accepted, never a lender
  EXPECT_TRUE(SelectNeighbourGuidedRetries(pairs, {true}, 3, 0.32).empty());
  std::vector<AppearanceCandidate> bad = {Pair(2, 600, true)};
  EXPECT_THROW(SelectNeighbourGuidedRetries(bad, {true}, 3, 0.32), std::logic_error);
}

// world_from_cam of a camera at (x, 0, z) turned by yaw about the vertical.
geometry::Rigid3d Camera(double x_m, double z_m, double yaw_deg) {
  return geometry::Rigid3d(Eigen::Quaterniond(Eigen::AngleAxisd(yaw_deg * M_PI / 180, Eigen::Vector3d::UnitY())),
                           Eigen::Vector3d(x_m, 0, z_m));
}

TEST(CarryLoopPose, ComposesBothTraversalsMotionsWithTheLendersPose) {
  // Two traversals: the retried pair's frames 0.4 m on from the lender's, the query's turned 15 deg.
  const geometry::Rigid3d world_from_lender_match = Camera(0, 0, 0), world_from_match = Camera(0.1, 0.4, 0);
  const geometry::Rigid3d world_from_lender_query = Camera(0.5, 0.1, 30), world_from_query = Camera(0.7, 0.5, 45);
  const geometry::Rigid3d carried = CarryLoopPose(world_from_query.Inverse() * world_from_lender_query,
                                                  world_from_lender_query.Inverse() * world_from_lender_match,
                                                  world_from_lender_match.Inverse() * world_from_match);
  const geometry::Rigid3d truth = world_from_query.Inverse() * world_from_match;
  EXPECT_LT((carried.translation - truth.translation).norm(), 1e-12);
  EXPECT_LT(geometry::RotationAngleRad(carried.rotation.conjugate() * truth.rotation), 1e-12);
  // The lender's own pose is off by the motion: what the carry is for.
  const geometry::Rigid3d lender = world_from_lender_query.Inverse() * world_from_lender_match;
  EXPECT_GT(geometry::RotationAngleRad(lender.rotation.conjugate() * truth.rotation) * 180 / M_PI, 14.9);
}

TEST(SequenceDetectorOptions, NeighbourGuidedKeysRoundTripAndAreChecked) {
  const SequenceDetectorOptions read =
      ReadSequenceDetectorOptions({{"neighbour_guided_pairs", 5}, {"neighbour_guided_radius_px", 12.5}}, "cfg.json");
  EXPECT_EQ(read.neighbour_guided_pairs, 5);
  EXPECT_EQ(read.neighbour_guided_radius_px, 12.5);
  EXPECT_EQ(ToJson(ReadSequenceDetectorOptions(ToJson(read), "cfg.json")), ToJson(read));
  EXPECT_THROW(ReadSequenceDetectorOptions({{"neighbour_guided_pairs", -1}}, "cfg.json"), InputError);
  EXPECT_THROW(ReadSequenceDetectorOptions({{"neighbour_guided_radius_px", 0}}, "cfg.json"), InputError);
}

}  // namespace
}  // namespace loopbench::loop
