#include "slam/loop/local_image_map.h"

#include <algorithm>
#include <cmath>

namespace loopbench::loop {
namespace {

cv::Point2d Mean(const std::vector<cv::Point2d>& points) {
  cv::Point2d mean(0, 0);
  for (const cv::Point2d& p : points) mean += p;
  return mean * (1.0 / static_cast<double>(points.size()));
}

}  // namespace

LocalImageMap SimilarityMap(const Circle& circle_a, const Circle& circle_b, double rotation_rad) {
  LocalImageMap map;
  map.centre_a = circle_a.centre_px;
  map.centre_b = circle_b.centre_px;
  map.scale = circle_b.radius_px / circle_a.radius_px;
  map.max_stretch = map.scale;
  const double c = map.scale * std::cos(rotation_rad), s = map.scale * std::sin(rotation_rad);
  map.a00 = c;
  map.a01 = -s;
  map.a10 = s;
  map.a11 = c;
  return map;
}

std::optional<LocalImageMap> AffineMap(const cv::Point2d& centre_a, const cv::Point2d& centre_b,
                                       const double (&linear)[4], double max_scale, double max_anisotropy) {
  const double det = linear[0] * linear[3] - linear[1] * linear[2];
  if (!(det > 0)) return std::nullopt;
  // Singular values of a 2x2 matrix from its Frobenius norm and determinant.
  const double frobenius_sq = linear[0] * linear[0] + linear[1] * linear[1] + linear[2] * linear[2] + linear[3] * linear[3];
  const double root = std::sqrt(std::max(0.0, frobenius_sq * frobenius_sq - 4 * det * det));
  const double sigma_max = std::sqrt(0.5 * (frobenius_sq + root));
  const double sigma_min = det / sigma_max;
  if (!(sigma_max <= max_scale && sigma_min >= 1 / max_scale && sigma_max <= max_anisotropy * sigma_min)) {
    return std::nullopt;
  }
  LocalImageMap map;
  map.centre_a = centre_a;
  map.centre_b = centre_b;
  map.a00 = linear[0];
  map.a01 = linear[1];
  map.a10 = linear[2];
  map.a11 = linear[3];
  map.similarity = false;
  map.max_stretch = sigma_max;
  return map;
}

std::optional<LocalImageMap> TripleAffineMap(const cv::Point2d (&pa)[3], const cv::Point2d (&pb)[3],
                                             const cv::Point2d& centre_a, double max_scale, double max_anisotropy) {
  const cv::Point2d u1 = pa[1] - pa[0], u2 = pa[2] - pa[0], v1 = pb[1] - pb[0], v2 = pb[2] - pb[0];
  const double det = u1.x * u2.y - u2.x * u1.y;
  if (!(std::abs(det) > 1e-9)) return std::nullopt;
  // linear = [v1 v2] [u1 u2]^-1.
  const double inv[4] = {u2.y / det, -u2.x / det, -u1.y / det, u1.x / det};
  const double linear[4] = {v1.x * inv[0] + v2.x * inv[2], v1.x * inv[1] + v2.x * inv[3],
                            v1.y * inv[0] + v2.y * inv[2], v1.y * inv[1] + v2.y * inv[3]};
  const cv::Point2d d = centre_a - pa[0];
  const cv::Point2d centre_b(pb[0].x + linear[0] * d.x + linear[1] * d.y, pb[0].y + linear[2] * d.x + linear[3] * d.y);
  return AffineMap(centre_a, centre_b, linear, max_scale, max_anisotropy);
}

bool FitSimilarity(const std::vector<cv::Point2d>& a, const std::vector<cv::Point2d>& b, PointSimilarity* out,
                   double* rms_px) {
  const size_t n = a.size();
  const cv::Point2d mean_a = Mean(a), mean_b = Mean(b);
  double sxx = 0, sxy = 0, var_a = 0;
  for (size_t k = 0; k < n; ++k) {
    const cv::Point2d da = a[k] - mean_a, db = b[k] - mean_b;
    sxx += da.x * db.x + da.y * db.y;
    sxy += da.x * db.y - da.y * db.x;
    var_a += da.dot(da);
  }
  if (var_a < 1e-6) return false;
  out->rotation_rad = std::atan2(sxy, sxx);
  out->scale = std::hypot(sxx, sxy) / var_a;
  out->t = {0, 0};
  out->t = mean_b - out->Apply(mean_a);
  double sum_sq = 0;
  for (size_t k = 0; k < n; ++k) {
    const cv::Point2d r = out->Apply(a[k]) - b[k];
    sum_sq += r.dot(r);
  }
  *rms_px = std::sqrt(sum_sq / n);
  return true;
}

std::optional<LocalImageMap> FitAffine(const std::vector<cv::Point2d>& a, const std::vector<cv::Point2d>& b,
                                       const cv::Point2d& centre_a, double max_scale, double max_anisotropy,
                                       double* rms_px) {
  const size_t n = a.size();
  const cv::Point2d mean_a = Mean(a), mean_b = Mean(b);
  double saa[3] = {0, 0, 0};       // xx, xy, yy of a
  double sba[4] = {0, 0, 0, 0};    // bx ax, bx ay, by ax, by ay
  for (size_t k = 0; k < n; ++k) {
    const cv::Point2d da = a[k] - mean_a, db = b[k] - mean_b;
    saa[0] += da.x * da.x;
    saa[1] += da.x * da.y;
    saa[2] += da.y * da.y;
    sba[0] += db.x * da.x;
    sba[1] += db.x * da.y;
    sba[2] += db.y * da.x;
    sba[3] += db.y * da.y;
  }
  const double det = saa[0] * saa[2] - saa[1] * saa[1];
  // Collinear points (or nearly so, relative to their spread) leave the affine map undetermined.
  if (!(det > 1e-6 * (saa[0] + saa[2]) * (saa[0] + saa[2]))) return std::nullopt;
  const double inv[4] = {saa[2] / det, -saa[1] / det, -saa[1] / det, saa[0] / det};
  const double linear[4] = {sba[0] * inv[0] + sba[1] * inv[2], sba[0] * inv[1] + sba[1] * inv[3],
                            sba[2] * inv[0] + sba[3] * inv[2], sba[2] * inv[1] + sba[3] * inv[3]};
  const cv::Point2d d = centre_a - mean_a;
  const cv::Point2d centre_b(mean_b.x + linear[0] * d.x + linear[1] * d.y, mean_b.y + linear[2] * d.x + linear[3] * d.y);
  std::optional<LocalImageMap> map = AffineMap(centre_a, centre_b, linear, max_scale, max_anisotropy);
  if (!map) return std::nullopt;
  double sum_sq = 0;
  for (size_t k = 0; k < n; ++k) {
    const cv::Point2d r = map->centre_b + map->Linear(a[k] - centre_a) - b[k];
    sum_sq += r.dot(r);
  }
  *rms_px = std::sqrt(sum_sq / n);
  return map;
}

}  // namespace loopbench::loop
