#include "slam/pipeline/loop_candidate.h"

namespace loopbench::pipeline {

bool ConfirmWaitingLoop(int query_frame, std::vector<LoopCandidate>* candidates) {
  for (auto earlier = candidates->rbegin(); earlier != candidates->rend(); ++earlier) {
    if (earlier->detector != "vote" || earlier->query_frame != query_frame) continue;
    if (!earlier->verified || earlier->accepted || earlier->message != kWaitingMessage) return false;
    earlier->accepted = true;
    earlier->message.clear();
    return true;
  }
  return false;
}

}  // namespace loopbench::pipeline
