// Local maps of image 1 onto image 2 around a point, the predictions the corner matcher's KLT
// starts from (seed 000 §III step 5, eq. (7)): the similarity of a circle pair, the affine map
// through its triple, and the least-squares fits of nearby matches that growth uses.
#pragma once

#include <cmath>
#include <opencv2/core.hpp>
#include <optional>
#include <vector>

#include "slam/loop/circle.h"

namespace loopbench::loop {

// q_b = a (q_a - centre_a) + centre_b.
struct LocalImageMap {
  cv::Point2d centre_a, centre_b;
  double a00 = 1, a01 = 0, a10 = 0, a11 = 1;
  bool similarity = true;
  double scale = 1;        // similarity: its scale
  double max_stretch = 1;  // the largest singular value of the linear part (= scale for a similarity)
  cv::Point2d Linear(const cv::Point2d& d) const { return {a00 * d.x + a01 * d.y, a10 * d.x + a11 * d.y}; }
};

// Eq. (7), optionally rotated: the similarity that takes circle a onto circle b.
LocalImageMap SimilarityMap(const Circle& circle_a, const Circle& circle_b, double rotation_rad);

// The affine map with linear part `linear` (row-major 2x2) taking `centre_a` to `centre_b`, if it
// is a plausible view change: no reflection, both singular values within [1 / max_scale,
// max_scale] and their ratio (the foreshortening) at most max_anisotropy.
std::optional<LocalImageMap> AffineMap(const cv::Point2d& centre_a, const cv::Point2d& centre_b, const double (&linear)[4],
                                       double max_scale, double max_anisotropy);

// The affine map through three correspondences exactly (the triple of a circle pair), at
// `centre_a`, if plausible (AffineMap).
std::optional<LocalImageMap> TripleAffineMap(const cv::Point2d (&pa)[3], const cv::Point2d (&pb)[3],
                                             const cv::Point2d& centre_a, double max_scale, double max_anisotropy);

// A similarity b = s R a + t.
struct PointSimilarity {
  double scale = 1, rotation_rad = 0;
  cv::Point2d t;
  cv::Point2d Apply(const cv::Point2d& p) const {
    const double c = scale * std::cos(rotation_rad), s = scale * std::sin(rotation_rad);
    return {c * p.x - s * p.y + t.x, s * p.x + c * p.y + t.y};
  }
};

// Least-squares similarity of point pairs (2-D Umeyama without reflection) and its RMS residual;
// false when the points are degenerate.
bool FitSimilarity(const std::vector<cv::Point2d>& a, const std::vector<cv::Point2d>& b, PointSimilarity* out,
                   double* rms_px);

// Least-squares affine map of point pairs, b = A (a - mean_a) + mean_b, evaluated at `centre_a`
// (AffineMap's plausibility bounds), and its RMS residual; nullopt when the points are degenerate
// or the map is implausible.
std::optional<LocalImageMap> FitAffine(const std::vector<cv::Point2d>& a, const std::vector<cv::Point2d>& b,
                                       const cv::Point2d& centre_a, double max_scale, double max_anisotropy,
                                       double* rms_px);

}  // namespace loopbench::loop
