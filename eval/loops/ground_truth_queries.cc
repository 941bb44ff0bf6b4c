#include "eval/loops/ground_truth_queries.h"

#include <cstdio>
#include <map>

namespace loopbench::eval {

std::vector<GroundTruthQuery> GroundTruthQueries(const GroundTruthLoops& gt, const FrameTrack& track,
                                                 const LoopGroundTruthOptions& options,
                                                 const std::vector<LabelledCandidate>& candidates) {
  std::map<int, std::pair<bool, bool>> found;  // query frame -> (detected, accepted), correct ones only
  for (const LabelledCandidate& c : candidates) {
    if (!c.correct) continue;
    auto& flags = found[c.candidate.query_frame];
    flags.first = true;
    flags.second = flags.second || c.candidate.accepted;
  }
  std::vector<GroundTruthQuery> queries;
  for (size_t a = 0; a < gt.frames.size(); ++a) {
    if (!gt.query_has_loop[a]) continue;
    GroundTruthQuery q;
    q.frame = gt.frames[a];
    for (size_t b = 0; b < a; ++b) {
      const double overlap = gt.overlap.at<float>(static_cast<int>(a), static_cast<int>(b));
      if (!IsGroundTruthLoop(track, gt.frames[a], gt.frames[b], overlap, options)) continue;
      ++q.partners;
      if (overlap > q.best_overlap) {
        q.best_overlap = overlap;
        q.best_match_frame = gt.frames[b];
      }
    }
    const auto it = found.find(q.frame);
    if (it != found.end()) {
      q.detected = it->second.first;
      q.accepted = it->second.second;
    }
    queries.push_back(q);
  }
  return queries;
}

std::string GroundTruthQueriesCsv(const std::vector<GroundTruthQuery>& queries) {
  std::string csv = "frame,best_match_frame,best_overlap,partners,detected,accepted\n";
  char line[128];
  for (const GroundTruthQuery& q : queries) {
    std::snprintf(line, sizeof(line), "%d,%d,%.4f,%d,%d,%d\n", q.frame, q.best_match_frame, q.best_overlap, q.partners,
                  q.detected ? 1 : 0, q.accepted ? 1 : 0);
    csv += line;
  }
  return csv;
}

}  // namespace loopbench::eval
