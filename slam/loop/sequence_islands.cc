#include "slam/loop/sequence_islands.h"

#include "slam/io/error.h"

namespace loopbench::loop {

std::vector<std::vector<std::vector<size_t>>> SequenceIslands(const SequenceDetectorResult& result, int gap_pairs) {
  std::vector<std::vector<std::vector<size_t>>> islands(result.sequences.size());
  std::vector<std::vector<size_t>> current(result.sequences.size());
  std::vector<std::vector<size_t>> pending(result.sequences.size());  // failures since the island's last verified pair
  auto close = [&](size_t s) {
    if (!current[s].empty()) islands[s].push_back(current[s]);
    current[s].clear();
    pending[s].clear();
  };
  for (size_t k = 0; k < result.candidates.size(); ++k) {
    const AppearanceCandidate& c = result.candidates[k];
    LB_CHECK(c.sequence >= 0 && static_cast<size_t>(c.sequence) < islands.size(), "a sequence per candidate");
    const size_t s = static_cast<size_t>(c.sequence);
    if (c.extension || c.message.empty() || c.near_neighbour) continue;
    if (!(c.verified || c.accepted)) {
      if (!current[s].empty()) pending[s].push_back(k);
      continue;
    }
    if (static_cast<int>(pending[s].size()) >= gap_pairs) close(s);
    current[s].insert(current[s].end(), pending[s].begin(), pending[s].end());
    pending[s].clear();
    current[s].push_back(k);
  }
  for (size_t s = 0; s < islands.size(); ++s) close(s);
  return islands;
}

int RejectUnconfirmedIslands(const SequenceDetectorOptions& options, SequenceDetectorResult* result_ptr) {
  SequenceDetectorResult& result = *result_ptr;
  if (options.island_gap_pairs <= 0) return 0;
  int rejected = 0;
  for (const std::vector<std::vector<size_t>>& islands : SequenceIslands(result, options.island_gap_pairs)) {
    if (islands.size() < 2) continue;
    std::vector<SequenceEvidence> evidence;
    size_t body = 0;
    for (size_t i = 0; i < islands.size(); ++i) {
      std::vector<AppearanceCandidate*> pairs;
      for (const size_t k : islands[i]) pairs.push_back(&result.candidates[k]);
      evidence.push_back(CountEvidence(pairs));
      if (evidence[i].confirming_pairs > evidence[body].confirming_pairs) body = i;
    }
    for (size_t i = 0; i < islands.size(); ++i) {
      if (i == body || IsConfirmed(evidence[i], options)) continue;
      for (const size_t k : islands[i]) {
        AppearanceCandidate& c = result.candidates[k];
        if (!c.accepted) continue;
        c.accepted = false;
        c.unconfirmed_island = true;
        ++rejected;
      }
    }
  }
  return rejected;
}

}  // namespace loopbench::loop
