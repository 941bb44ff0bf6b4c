#include "slam/pipeline/loop_candidate.h"

#include <gtest/gtest.h>

namespace loopbench::pipeline {
namespace {

LoopCandidate Candidate(int query_frame, bool verified, bool accepted, const std::string& message,
                        const std::string& detector = "vote") {
  LoopCandidate c;
  c.query_frame = query_frame;
  c.verified = verified;
  c.accepted = accepted;
  c.message = message;
  c.detector = detector;
  return c;
}

TEST(ConfirmWaitingLoop, AcceptsTheWaitingLoopOfThatFrameOnly) {
  std::vector<LoopCandidate> candidates = {Candidate(10, true, false, kWaitingMessage),
                                           Candidate(12, true, false, kWaitingMessage),
                                           Candidate(14, true, false, "correction 0.3 m exceeds the drift bound")};
  EXPECT_TRUE(ConfirmWaitingLoop(12, &candidates));
  EXPECT_TRUE(candidates[1].accepted);
  EXPECT_TRUE(candidates[1].message.empty());
  EXPECT_FALSE(candidates[0].accepted);  // another frame
  // A loop rejected for another reason is not turned into an accepted one.
  EXPECT_FALSE(ConfirmWaitingLoop(14, &candidates));
  EXPECT_FALSE(candidates[2].accepted);
  // Already accepted, or no candidate at that frame: nothing changes.
  EXPECT_FALSE(ConfirmWaitingLoop(12, &candidates));
  EXPECT_FALSE(ConfirmWaitingLoop(99, &candidates));
}

TEST(ConfirmWaitingLoop, LooksAtTheLastVotingCandidateOfTheFrame) {
  // An appearance pair with the same query frame is not a voting loop; of two voting entries of
  // one frame the later is the one that was verified last.
  std::vector<LoopCandidate> candidates = {Candidate(20, true, false, kWaitingMessage),
                                           Candidate(20, false, false, "pose: no consensus"),
                                           Candidate(20, true, false, kWaitingMessage, "sequence")};
  EXPECT_FALSE(ConfirmWaitingLoop(20, &candidates));
  EXPECT_FALSE(candidates[0].accepted);
  EXPECT_FALSE(candidates[2].accepted);
}

}  // namespace
}  // namespace loopbench::pipeline
