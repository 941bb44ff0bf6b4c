#include "slam/loop/triple_prefilter.h"

#include <cmath>

namespace loopbench::loop {
namespace {

// Relative slack on squared radii and their ratio, and absolute slack on theta: far above the
// rounding of either form (the exact tests reject |C| below 1e-6 of the squared longest side, so
// their own conditioning stays near 1e-10), far below any difference a threshold sweep resolves.
constexpr double kRadiusSlack = 1e-6;
constexpr double kThetaSlackRad = 1e-4;

}  // namespace

TriplePrefilter::Side TriplePrefilter::SideOf(const cv::Point2d& p0, const cv::Point2d& p1) {
  const cv::Point2d edge = p1 - p0;
  return {p0.x, p0.y, p1.x, p1.y, edge.x, edge.y, edge.dot(edge)};
}

TriplePrefilter::TriplePrefilter(const TripleBounds& bounds, const cv::Point2d& a0, const cv::Point2d& a1,
                                 const cv::Point2d& b0, const cv::Point2d& b1)
    : a_(SideOf(a0, a1)),
      b_(SideOf(b0, b1)),
      min_radius_sq_(bounds.min_radius_px * bounds.min_radius_px * (1 - kRadiusSlack)),
      max_radius_sq_(bounds.max_radius_px * bounds.max_radius_px * (1 + kRadiusSlack)),
      scale_sq_(bounds.max_scale_ratio * bounds.max_scale_ratio * (1 + kRadiusSlack)) {
  const double theta = bounds.theta_rad + kThetaSlackRad;
  test_angles_ = theta < M_PI;
  cos_theta_ = std::cos(theta);
}

bool TriplePrefilter::MayPass(const cv::Point2d& a2, const cv::Point2d& b2) const {
  std::int64_t pass = 0;
  MayPassBatch(&a2.x, &a2.y, &b2.x, &b2.y, 1, &pass);
  return pass != 0;
}

namespace {

using Side = TriplePrefilter::Side;
struct Limits {
  double min_radius_sq, max_radius_sq, scale_sq, cos_theta;
  bool test_angles;
};

// One image's triangle measures for the third point (x, y): twice the signed area (cross), the
// product of the squared side lengths, and the dot products at x1, x2, x3 (between the rays to
// the other two vertices; each vertex's directed angle has the same cross product).
inline void MeasureInline(const Side& s, double x, double y, double* cross, double* sides, double* d0,
                          double* d1, double* d2) {
  const double e02x = x - s.p0x, e02y = y - s.p0y, e12x = x - s.p1x, e12y = y - s.p1y;
  *cross = s.ex * e02y - s.ey * e02x;
  *sides = s.edge_sq * (e02x * e02x + e02y * e02y) * (e12x * e12x + e12y * e12y);
  *d0 = s.ex * e02x + s.ey * e02y;
  *d1 = -(e12x * s.ex + e12y * s.ey);
  *d2 = e02x * e12x + e02y * e12y;
}

inline bool AngleMayAgree(double da, double ca, double db, double cb, double cos_theta) {
  const double dot = (da * da - ca * ca) * (db * db - cb * cb) + 4 * ca * cb * da * db;
  const double lengths = (da * da + ca * ca) * (db * db + cb * cb);
  return dot > cos_theta * lengths;
}

// Compiled for AVX2 too where the machine has it (chosen at run time). The verdicts do not depend
// on the instruction set beyond rounding, which the margins cover, so outputs stay identical.
__attribute__((target_clones("avx2", "default"))) void BatchVerdicts(const Side& a, const Side& b,
                                                                    const Limits& limits, const double* a2_x,
                                                                    const double* a2_y, const double* b2_x,
                                                                    const double* b2_y, size_t n,
                                                                    std::int64_t* pass) {
  for (size_t i = 0; i < n; ++i) {
    double ca, pa, da0, da1, da2, cb, pb, db0, db1, db2;
    MeasureInline(a, a2_x[i], a2_y[i], &ca, &pa, &da0, &da1, &da2);
    MeasureInline(b, b2_x[i], b2_y[i], &cb, &pb, &db0, &db1, &db2);
    const double area_a = 4 * ca * ca, area_b = 4 * cb * cb;
    bool ok = (pa <= limits.max_radius_sq * area_a) & (pa >= limits.min_radius_sq * area_a) &
              (pb <= limits.max_radius_sq * area_b) & (pb >= limits.min_radius_sq * area_b);
    const double ratio_num = pb * area_a, ratio_den = pa * area_b;
    ok &= (ratio_num <= limits.scale_sq * ratio_den) & (limits.scale_sq * ratio_num >= ratio_den);
    const bool angles = AngleMayAgree(da0, ca, db0, cb, limits.cos_theta) &
                        AngleMayAgree(da1, ca, db1, cb, limits.cos_theta) &
                        AngleMayAgree(da2, ca, db2, cb, limits.cos_theta);
    pass[i] = ok & (angles | !limits.test_angles);
  }
}

}  // namespace

void TriplePrefilter::MayPassBatch(const double* a2_x, const double* a2_y, const double* b2_x, const double* b2_y,
                                   size_t n, std::int64_t* pass) const {
  const Limits limits{min_radius_sq_, max_radius_sq_, scale_sq_, cos_theta_, test_angles_};
  BatchVerdicts(a_, b_, limits, a2_x, a2_y, b2_x, b2_y, n, pass);
}

}  // namespace loopbench::loop
