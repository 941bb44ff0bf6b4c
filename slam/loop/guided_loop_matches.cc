#include "slam/loop/guided_loop_matches.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

#include "slam/io/error.h"

namespace loopbench::loop {

std::vector<FeaturePair> GuidedMatches(const geometry::PinholeCamera& camera, const StereoFeatures& match,
                                       const StereoFeatures& query, const geometry::Rigid3d& query_from_match,
                                       const LoopGeometryOptions& options) {
  LB_CHECK(match.depth_m.size() == match.sift.keypoints.size(), "one depth per match feature");
  const int num_match = static_cast<int>(match.sift.keypoints.size());
  const int num_query = static_cast<int>(query.sift.keypoints.size());
  // Per query feature: the match feature that claimed it and the descriptor distance.
  std::vector<int> claimed_by(static_cast<size_t>(num_query), -1);
  std::vector<double> claim_distance(static_cast<size_t>(num_query), std::numeric_limits<double>::infinity());
  const double radius2 = options.guided_radius_px * options.guided_radius_px;
  for (int m = 0; m < num_match; ++m) {
    const double z = match.depth_m[static_cast<size_t>(m)];
    if (!UsableDepth(z, options)) continue;
    const cv::Point2f& pm = match.sift.keypoints[static_cast<size_t>(m)].pt;
    const Eigen::Vector3d in_query = query_from_match * camera.Backproject(Eigen::Vector2d(pm.x, pm.y), z);
    if (!(in_query.z() > options.min_depth_m)) continue;
    const std::optional<Eigen::Vector2d> projected = camera.Project(in_query);
    if (!projected) continue;
    const Eigen::Vector2d& predicted = *projected;
    int best = -1;
    double best_distance = std::numeric_limits<double>::infinity(), second_distance = best_distance;
    for (int q = 0; q < num_query; ++q) {
      const cv::Point2f& pq = query.sift.keypoints[static_cast<size_t>(q)].pt;
      const double dx = pq.x - predicted.x(), dy = pq.y - predicted.y();
      if (dx * dx + dy * dy > radius2) continue;
      const double distance = cv::norm(match.sift.descriptors.row(m), query.sift.descriptors.row(q), cv::NORM_L2);
      if (distance < best_distance) {
        second_distance = best_distance;
        best_distance = distance;
        best = q;
      } else if (distance < second_distance) {
        second_distance = distance;
      }
    }
    if (best < 0) continue;
    const bool distinct = std::isfinite(second_distance) ? best_distance < options.guided_ratio * second_distance
                                                         : best_distance < options.guided_max_distance;
    if (!distinct || !(best_distance < claim_distance[static_cast<size_t>(best)])) continue;
    claimed_by[static_cast<size_t>(best)] = m;
    claim_distance[static_cast<size_t>(best)] = best_distance;
  }
  std::vector<FeaturePair> pairs;
  for (int q = 0; q < num_query; ++q) {
    if (claimed_by[static_cast<size_t>(q)] >= 0) pairs.push_back({q, claimed_by[static_cast<size_t>(q)]});
  }
  // A match feature keeps at most one query feature, so this order is unique.
  std::sort(pairs.begin(), pairs.end(), [](const FeaturePair& a, const FeaturePair& b) { return a.match < b.match; });
  return pairs;
}

}  // namespace loopbench::loop
