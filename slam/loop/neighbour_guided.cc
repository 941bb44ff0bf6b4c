#include "slam/loop/neighbour_guided.h"

#include <cstdlib>

#include "slam/io/error.h"

namespace loopbench::loop {

std::vector<NeighbourGuidedRetry> SelectNeighbourGuidedRetries(std::vector<AppearanceCandidate>& candidates,
                                                               const std::vector<bool>& accepted_sequence,
                                                               int max_positions, double min_view_overlap) {
  std::vector<NeighbourGuidedRetry> retries;
  if (max_positions <= 0) return retries;
  std::vector<std::vector<AppearanceCandidate*>> along(accepted_sequence.size());
  for (AppearanceCandidate& c : candidates) {
    LB_CHECK(c.sequence >= 0 && static_cast<size_t>(c.sequence) < accepted_sequence.size(), "a sequence per candidate");
    if (!c.extension && accepted_sequence[static_cast<size_t>(c.sequence)]) along[static_cast<size_t>(c.sequence)].push_back(&c);
  }
  auto lends = [](const AppearanceCandidate& c) { return c.accepted && c.confirms; };
  for (const std::vector<AppearanceCandidate*>& sequence : along) {
    const int n = static_cast<int>(sequence.size());
    for (int k = 0; k < n; ++k) {
      AppearanceCandidate& c = *sequence[static_cast<size_t>(k)];
      const bool overlap_rejected = c.view_overlap >= 0 && c.view_overlap < min_view_overlap;
      if (c.message.empty() || c.verified || c.near_neighbour || overlap_rejected) continue;
      for (int d = 1; d <= max_positions; ++d) {
        const AppearanceCandidate* lender = nullptr;
        if (k - d >= 0 && lends(*sequence[static_cast<size_t>(k - d)])) {
          lender = sequence[static_cast<size_t>(k - d)];
        } else if (k + d < n && lends(*sequence[static_cast<size_t>(k + d)])) {
          lender = sequence[static_cast<size_t>(k + d)];
        }
        if (lender != nullptr) {
          retries.push_back({&c, lender, d});
          break;
        }
      }
    }
  }
  return retries;
}

geometry::Rigid3d CarryLoopPose(const geometry::Rigid3d& query_from_lender_query,
                                const geometry::Rigid3d& lender_query_from_lender_match,
                                const geometry::Rigid3d& lender_match_from_match) {
  return query_from_lender_query * lender_query_from_lender_match * lender_match_from_match;
}

}  // namespace loopbench::loop
