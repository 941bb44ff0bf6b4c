#include "eval/loops/ground_truth_queries.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>

#include "slam/io/error.h"

namespace loopbench::eval {

const char* ViewChangeName(ViewChange change) {
  switch (change) {
    case ViewChange::kNear:
      return "near";
    case ViewChange::kModerate:
      return "moderate";
    case ViewChange::kFar:
      return "far";
  }
  return "far";
}

std::vector<GroundTruthQuery> GroundTruthQueries(const GroundTruthLoops& gt, const FrameTrack& track,
                                                 const io::StampedTrajectory& groundtruth,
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
    LB_CHECK(static_cast<size_t>(q.frame) < groundtruth.size(), "a ground-truth pose per sampled frame");
    const geometry::Rigid3d& world_from_query = groundtruth[static_cast<size_t>(q.frame)].world_from_cam;
    double easiest = std::numeric_limits<double>::infinity();  // max(distance, angle) in units of "near"
    for (size_t b = 0; b < a; ++b) {
      const double overlap = gt.overlap.at<float>(static_cast<int>(a), static_cast<int>(b));
      if (gt.SampledLabel(track, static_cast<int>(a), static_cast<int>(b), options) != LoopLabel::kLoop) continue;
      ++q.partners;
      if (overlap > q.best_overlap) {
        q.best_overlap = overlap;
        q.best_match_frame = gt.frames[b];
      }
      const geometry::Rigid3d& world_from_match = groundtruth[static_cast<size_t>(gt.frames[b])].world_from_cam;
      const double distance_m = (world_from_query.translation - world_from_match.translation).norm();
      const double angle_deg =
          geometry::RotationAngleRad(world_from_query.rotation.conjugate() * world_from_match.rotation) * 180.0 / M_PI;
      const double change = std::max(distance_m / options.view_near_distance_m, angle_deg / options.view_near_angle_deg);
      if (change < easiest) {
        easiest = change;
        q.easiest_match_frame = gt.frames[b];
        q.easiest_distance_m = distance_m;
        q.easiest_angle_deg = angle_deg;
      }
    }
    q.view_change = easiest <= 1                           ? ViewChange::kNear
                    : easiest <= kModerateViewChangeFactor ? ViewChange::kModerate
                                                           : ViewChange::kFar;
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
  std::string csv =
      "frame,best_match_frame,best_overlap,partners,detected,accepted,easiest_match_frame,easiest_distance_m,"
      "easiest_angle_deg,view_change\n";
  char line[256];
  for (const GroundTruthQuery& q : queries) {
    std::snprintf(line, sizeof(line), "%d,%d,%.4f,%d,%d,%d,%d,%.3f,%.2f,%s\n", q.frame, q.best_match_frame,
                  q.best_overlap, q.partners, q.detected ? 1 : 0, q.accepted ? 1 : 0, q.easiest_match_frame,
                  q.easiest_distance_m, q.easiest_angle_deg, ViewChangeName(q.view_change));
    csv += line;
  }
  return csv;
}

std::vector<ViewChangeRecall> RecallByViewChange(const std::vector<GroundTruthQuery>& queries) {
  std::vector<ViewChangeRecall> recall(3);
  for (int k = 0; k < 3; ++k) recall[static_cast<size_t>(k)].view_change = static_cast<ViewChange>(k);
  for (const GroundTruthQuery& q : queries) {
    ViewChangeRecall& r = recall[static_cast<size_t>(q.view_change)];
    ++r.gt_query_frames;
    r.accepted_frames += q.accepted ? 1 : 0;
  }
  return recall;
}

nlohmann::json RecallByViewChangeJson(const std::vector<ViewChangeRecall>& recall, const LoopGroundTruthOptions& options) {
  nlohmann::json json = {{"near_distance_m", options.view_near_distance_m},
                         {"near_angle_deg", options.view_near_angle_deg},
                         {"classes", "near: easiest partner within both; moderate: within twice both; far: beyond"}};
  for (const ViewChangeRecall& r : recall) {
    json[ViewChangeName(r.view_change)] = {
        {"gt_query_frames", r.gt_query_frames},
        {"accepted_frames", r.accepted_frames},
        {"recall", r.gt_query_frames > 0 ? nlohmann::json(static_cast<double>(r.accepted_frames) / r.gt_query_frames)
                                         : nlohmann::json(nullptr)}};
  }
  return json;
}

}  // namespace loopbench::eval
