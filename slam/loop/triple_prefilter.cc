#include "slam/loop/triple_prefilter.h"

#include <cmath>

namespace loopbench::loop {
namespace {

// Relative slack on squared radii and their ratio, and absolute slack on theta: far above the
// rounding of either form (the exact tests reject |C| below 1e-6 of the squared longest side, so
// their own conditioning stays near 1e-10), far below any difference a threshold sweep resolves.
constexpr double kRadiusSlack = 1e-6;
constexpr double kThetaSlackRad = 1e-4;

double Cross(const cv::Point2d& u, const cv::Point2d& v) { return u.x * v.y - u.y * v.x; }

}  // namespace

TriplePrefilter::TriplePrefilter(const TripleBounds& bounds, const cv::Point2d& a0, const cv::Point2d& a1,
                                 const cv::Point2d& b0, const cv::Point2d& b1)
    : a_{a0, a1, a1 - a0, (a1 - a0).dot(a1 - a0)},
      b_{b0, b1, b1 - b0, (b1 - b0).dot(b1 - b0)},
      min_radius_sq_(bounds.min_radius_px * bounds.min_radius_px * (1 - kRadiusSlack)),
      max_radius_sq_(bounds.max_radius_px * bounds.max_radius_px * (1 + kRadiusSlack)),
      scale_sq_(bounds.max_scale_ratio * bounds.max_scale_ratio * (1 + kRadiusSlack)) {
  const double theta = bounds.theta_rad + kThetaSlackRad;
  test_angles_ = theta < M_PI;
  cos_theta_ = std::cos(theta);
}

TriplePrefilter::Triangle TriplePrefilter::Measure(const Side& side, const cv::Point2d& p2) {
  const cv::Point2d e02 = p2 - side.p0, e12 = p2 - side.p1;
  Triangle t;
  t.cross = Cross(side.edge01, e02);
  t.sides_sq_product = side.edge01_sq * e02.dot(e02) * e12.dot(e12);
  t.dot[0] = side.edge01.dot(e02);   // at x1, between the rays to x2 and x3 (the pair x2, x3)
  t.dot[1] = -e12.dot(side.edge01);  // at x2, between the rays to x3 and x1 (the pair x3, x1)
  t.dot[2] = e02.dot(e12);           // at x3, between the rays to x1 and x2 (the pair x1, x2)
  return t;
}

bool TriplePrefilter::MayPass(const cv::Point2d& a2, const cv::Point2d& b2) const {
  const Triangle ta = Measure(a_, a2), tb = Measure(b_, b2);
  // r^2 = sides_sq_product / (4 C^2), within [min, max] in both images.
  const double area_a = 4 * ta.cross * ta.cross, area_b = 4 * tb.cross * tb.cross;
  if (ta.sides_sq_product > max_radius_sq_ * area_a || ta.sides_sq_product < min_radius_sq_ * area_a) return false;
  if (tb.sides_sq_product > max_radius_sq_ * area_b || tb.sides_sq_product < min_radius_sq_ * area_b) return false;
  // r_b^2 / r_a^2 = (P_b / A_b) / (P_a / A_a) within [1 / scale^2, scale^2].
  const double ratio_num = tb.sides_sq_product * area_a, ratio_den = ta.sides_sq_product * area_b;
  if (ratio_num > scale_sq_ * ratio_den || scale_sq_ * ratio_num < ratio_den) return false;
  if (!test_angles_) return true;
  for (int k = 0; k < 3; ++k) {
    const double da = ta.dot[k], db = tb.dot[k];
    const double ca = ta.cross, cb = tb.cross;
    // Doubled angles as (d^2 - C^2, 2 C d), of length d^2 + C^2.
    const double dot = (da * da - ca * ca) * (db * db - cb * cb) + 4 * ca * cb * da * db;
    const double lengths = (da * da + ca * ca) * (db * db + cb * cb);
    if (!(dot > cos_theta_ * lengths)) return false;
  }
  return true;
}

namespace {

struct SideConstants {
  double p0x, p0y, p1x, p1y, ex, ey, edge_sq;
};
struct Limits {
  double min_radius_sq, max_radius_sq, scale_sq, cos_theta;
  bool test_angles;
};

// One image's triangle measures for the third point (x, y): as TriplePrefilter::Measure.
inline void MeasureInline(const SideConstants& s, double x, double y, double* cross, double* sides, double* d0,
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
__attribute__((target_clones("avx2", "default"))) void BatchVerdicts(const SideConstants& a, const SideConstants& b,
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
  const SideConstants a{a_.p0.x, a_.p0.y, a_.p1.x, a_.p1.y, a_.edge01.x, a_.edge01.y, a_.edge01_sq};
  const SideConstants b{b_.p0.x, b_.p0.y, b_.p1.x, b_.p1.y, b_.edge01.x, b_.edge01.y, b_.edge01_sq};
  const Limits limits{min_radius_sq_, max_radius_sq_, scale_sq_, cos_theta_, test_angles_};
  BatchVerdicts(a, b, limits, a2_x, a2_y, b2_x, b2_y, n, pass);
}

}  // namespace loopbench::loop
