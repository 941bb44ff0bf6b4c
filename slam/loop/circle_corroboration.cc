#include "slam/loop/circle_corroboration.h"

#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>

#include "slam/loop/corner_matcher.h"

namespace loopbench::loop {

double PredictionMissPx(const CirclePair& i, const CirclePair& j) {
  const double scale = i.b.radius_px / i.a.radius_px;
  const double c = scale * std::cos(i.rotation_rad), s = scale * std::sin(i.rotation_rad);
  const cv::Point2d d = j.a.centre_px - i.a.centre_px;
  const cv::Point2d predicted = i.b.centre_px + cv::Point2d(c * d.x - s * d.y, s * d.x + c * d.y);
  return cv::norm(predicted - j.b.centre_px);
}

std::vector<int> CorroboratedCircles(const std::vector<CirclePair>& pairs, const CircleAgreementOptions& options) {
  const size_t n = pairs.size();
  std::vector<int> kept;
  if (n < 2) {
    for (size_t i = 0; i < n; ++i) kept.push_back(static_cast<int>(i));
    return kept;
  }
  auto agree = [&](size_t i, size_t j) {
    if (i == j) return true;
    const double tolerance_px =
        options.agreement_px + options.agreement_fraction * cv::norm(pairs[i].a.centre_px - pairs[j].a.centre_px);
    return std::min(PredictionMissPx(pairs[i], pairs[j]), PredictionMissPx(pairs[j], pairs[i])) <= tolerance_px;
  };
  size_t best = 0;
  int best_count = -1, best_matches = -1;
  for (size_t i = 0; i < n; ++i) {
    int count = 0, matches = 0;
    for (size_t j = 0; j < n; ++j) {
      if (!agree(i, j)) continue;
      ++count;
      matches += pairs[j].num_matches;
    }
    if (matches > best_matches || (matches == best_matches && count > best_count)) {
      best = i;
      best_count = count;
      best_matches = matches;
    }
  }
  for (size_t j = 0; j < n; ++j) {
    if (agree(best, j)) kept.push_back(static_cast<int>(j));
  }
  return kept;
}

}  // namespace loopbench::loop
