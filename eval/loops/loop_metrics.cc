#include "eval/loops/loop_metrics.h"

#include <algorithm>
#include <utility>

namespace loopbench::eval {
namespace {

struct Pair {
  int query = 0;
  int match = 0;
  double score = 0;
  bool accepted = false;
  bool correct = false;
  bool continuous_view = false;
  std::optional<double> pose_error_m = std::nullopt;  // of the first accepted copy
  std::optional<double> pose_error_deg = std::nullopt;
};

// Merges duplicate (query, match) pairs: highest score, accepted when any copy is, the pose error
// of the first accepted copy (so a pair has one pose, the one a closing would have used first).
std::vector<Pair> Distinct(const std::vector<const LabelledCandidate*>& candidates) {
  std::map<std::pair<int, int>, Pair> pairs;
  for (const LabelledCandidate* c : candidates) {
    const auto key = std::make_pair(c->candidate.query_frame, c->candidate.match_frame);
    const auto [it, inserted] =
        pairs.try_emplace(key, Pair{key.first, key.second, c->candidate.score, false, c->correct, c->continuous_view});
    Pair& pair = it->second;
    pair.score = std::max(pair.score, c->candidate.score);
    if (c->candidate.accepted && !pair.accepted) {
      pair.accepted = true;
      pair.pose_error_m = c->pose_error_m;
      pair.pose_error_deg = c->pose_error_deg;
    }
  }
  std::vector<Pair> out;
  for (const auto& [key, pair] : pairs) out.push_back(pair);
  return out;
}

struct Counts {
  int detections = 0;
  int true_positives = 0;
  int detected_query_frames = 0;
};

Counts Count(const std::vector<Pair>& pairs, const std::set<int>& gt_query_frames, const std::set<int>& recall_frames) {
  Counts counts;
  std::set<int> detected;
  for (const Pair& p : pairs) {
    ++counts.detections;
    if (!p.correct) continue;
    ++counts.true_positives;
    if ((recall_frames.empty() || recall_frames.count(p.query)) && gt_query_frames.count(p.query)) detected.insert(p.query);
  }
  counts.detected_query_frames = static_cast<int>(detected.size());
  return counts;
}

std::optional<double> Ratio(int numerator, int denominator) {
  if (denominator <= 0) return std::nullopt;
  return static_cast<double>(numerator) / denominator;
}

// Thresholds at every distinct score, highest first.
std::vector<PrPoint> PrCurve(std::vector<Pair> pairs, const std::set<int>& gt_query_frames,
                             const std::set<int>& recall_frames) {
  std::sort(pairs.begin(), pairs.end(), [](const Pair& a, const Pair& b) { return a.score > b.score; });
  std::vector<PrPoint> curve;
  std::set<int> detected;
  int true_positives = 0;
  const int denominator = static_cast<int>(gt_query_frames.size());
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    const Pair& p = pairs[k];
    if (p.correct) {
      ++true_positives;
      if ((recall_frames.empty() || recall_frames.count(p.query)) && gt_query_frames.count(p.query)) detected.insert(p.query);
    }
    if (k + 1 < pairs.size() && pairs[k + 1].score == p.score) continue;  // a tie: one threshold for all of them
    PrPoint point;
    point.score_threshold = p.score;
    point.detections = static_cast<int>(k + 1);
    point.true_positives = true_positives;
    point.precision = static_cast<double>(true_positives) / point.detections;
    point.recall = denominator > 0 ? static_cast<double>(detected.size()) / denominator : 0.0;
    curve.push_back(point);
  }
  return curve;
}

// Nearest rank: the ceil(p/100 * n)-th smallest of `sorted` (1-based, n >= 1), in integers so
// that 0.9 * 10 cannot round up to rank 10.
double NearestRank(const std::vector<double>& sorted, std::size_t percent) {
  const std::size_t rank = (percent * sorted.size() + 99) / 100;
  return sorted[std::clamp<std::size_t>(rank, 1, sorted.size()) - 1];
}

PosePercentiles Percentiles(std::vector<double> errors) {
  std::sort(errors.begin(), errors.end());
  return {NearestRank(errors, 50), NearestRank(errors, 90), errors.back()};
}

// Over the accepted pairs that carry a pose; nullopt when none does.
std::optional<LoopPoseMetrics> PoseMetrics(const std::vector<Pair>& accepted, const std::set<int>& gt_query_frames,
                                           const std::set<int>& recall_frames, const LoopGroundTruthOptions& options) {
  LoopPoseMetrics m;
  std::vector<double> translation_m, rotation_deg;
  std::set<int> detected;
  for (const Pair& p : accepted) {
    if (!p.pose_error_m || !p.pose_error_deg) continue;
    ++m.detections_with_pose;
    translation_m.push_back(*p.pose_error_m);
    rotation_deg.push_back(*p.pose_error_deg);
    if (*p.pose_error_m > options.pose_max_error_m || *p.pose_error_deg > options.pose_max_error_deg) continue;
    ++m.within_tolerance;
    if (!p.correct) continue;
    ++m.true_positives_within_tolerance;
    if ((recall_frames.empty() || recall_frames.count(p.query)) && gt_query_frames.count(p.query)) detected.insert(p.query);
  }
  if (m.detections_with_pose == 0) return std::nullopt;
  m.translation_error_m = Percentiles(translation_m);
  m.rotation_error_deg = Percentiles(rotation_deg);
  m.precision_with_pose = static_cast<double>(m.true_positives_within_tolerance) / m.detections_with_pose;
  m.detected_query_frames_with_pose = static_cast<int>(detected.size());
  m.recall_with_pose = Ratio(m.detected_query_frames_with_pose, static_cast<int>(gt_query_frames.size()));
  return m;
}

nlohmann::json Optional(const std::optional<double>& value) { return value ? nlohmann::json(*value) : nlohmann::json(); }

nlohmann::json PercentilesJson(const PosePercentiles& p) { return {{"median", p.median}, {"p90", p.p90}, {"max", p.max}}; }

nlohmann::json PoseMetricsJson(const std::optional<LoopPoseMetrics>& m) {
  if (!m) return nullptr;
  return {{"detections_with_pose", m->detections_with_pose},
          {"translation_error_m", PercentilesJson(m->translation_error_m)},
          {"rotation_error_deg", PercentilesJson(m->rotation_error_deg)},
          {"within_tolerance", m->within_tolerance},
          {"true_positives_within_tolerance", m->true_positives_within_tolerance},
          {"precision_with_pose", m->precision_with_pose},
          {"detected_query_frames_with_pose", m->detected_query_frames_with_pose},
          {"recall_with_pose", Optional(m->recall_with_pose)}};
}

DetectorMetrics Metrics(const std::string& name, const std::vector<Pair>& all_pairs, const std::set<int>& gt_query_frames,
                        const std::set<int>& recall_frames, const LoopGroundTruthOptions& options) {
  DetectorMetrics m;
  m.detector = name;
  std::vector<Pair> scored, accepted;  // without the continuous views
  for (const Pair& p : all_pairs) {
    if (p.continuous_view) {
      m.continuous_view_detections += p.accepted ? 1 : 0;
      continue;
    }
    scored.push_back(p);
    if (p.accepted) accepted.push_back(p);
  }
  const Counts counts = Count(accepted, gt_query_frames, recall_frames);
  m.detections = counts.detections;
  m.true_positives = counts.true_positives;
  m.detected_query_frames = counts.detected_query_frames;
  m.gt_query_frames = static_cast<int>(gt_query_frames.size());
  m.precision = Ratio(m.true_positives, m.detections);
  m.recall = Ratio(m.detected_query_frames, m.gt_query_frames);
  m.pr_curve = PrCurve(scored, gt_query_frames, recall_frames);
  m.candidates = static_cast<int>(scored.size());
  if (m.gt_query_frames > 0) {
    // The highest recall of a threshold without a false positive (0 when the best-scored one is wrong).
    double best = 0;
    for (const PrPoint& p : m.pr_curve) {
      if (p.true_positives == p.detections) best = std::max(best, p.recall);
    }
    m.recall_at_100_precision = best;
  }
  m.loop_pose = PoseMetrics(accepted, gt_query_frames, recall_frames, options);
  return m;
}

}  // namespace

std::vector<DetectorMetrics> ComputeLoopMetrics(const std::vector<LabelledCandidate>& candidates,
                                                const std::set<int>& gt_query_frames, const std::set<int>& recall_frames,
                                                const LoopGroundTruthOptions& options) {
  std::map<std::string, std::vector<const LabelledCandidate*>> by_detector;
  std::vector<const LabelledCandidate*> accepted;
  for (const LabelledCandidate& c : candidates) {
    by_detector[c.candidate.detector].push_back(&c);
    if (c.candidate.accepted) accepted.push_back(&c);
  }
  std::vector<DetectorMetrics> out;
  for (const auto& [name, list] : by_detector) {
    out.push_back(Metrics(name, Distinct(list), gt_query_frames, recall_frames, options));
  }
  out.push_back(Metrics("all", Distinct(accepted), gt_query_frames, recall_frames, options));
  return out;
}

nlohmann::json LoopMetricsJson(const DetectorMetrics& m) {
  nlohmann::json curve = nlohmann::json::array();
  for (const PrPoint& p : m.pr_curve) {
    curve.push_back({{"score_threshold", p.score_threshold},
                     {"detections", p.detections},
                     {"true_positives", p.true_positives},
                     {"precision", p.precision},
                     {"recall", p.recall}});
  }
  return {{"precision", Optional(m.precision)},
          {"recall", Optional(m.recall)},
          {"recall_at_100_precision", Optional(m.recall_at_100_precision)},
          {"detections", m.detections},
          {"true_positives", m.true_positives},
          {"detected_query_frames", m.detected_query_frames},
          {"gt_query_frames", m.gt_query_frames},
          {"candidates", m.candidates},
          {"continuous_view_detections", m.continuous_view_detections},
          {"pr_curve", curve},
          {"loop_pose", PoseMetricsJson(m.loop_pose)}};
}

}  // namespace loopbench::eval
