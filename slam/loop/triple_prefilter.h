// A cheap necessary condition for the triple tests of the corner matcher's search (seed 000 §III
// steps 2-3): the radius bounds, the scale ratio and the angle test of eq. (6), rewritten without
// circle centres, arctangents, square roots or divisions.
//
// Why it is exact up to a margin: by the inscribed-angle theorem (directed angles, mod 2 pi) the
// angle subtended at the centre by the pair (x1, x2) is twice the directed angle at x3 between the
// rays to x1 and x2, and likewise for the other two pairs. All three directed angles of a triangle
// have the same cross product C (twice its signed area) and differ in their dot products d, so the
// doubled angle has the direction (d^2 - C^2, 2 C d) and the length d^2 + C^2. Then
// |wrap(alpha - alpha')| < theta  <=>  cos(alpha - alpha') > cos(theta), a ratio of polynomials.
// The circumradius is |x1 - x2| |x2 - x3| |x3 - x1| / |2 C|. The search evaluates the tests on
// hundreds of thousands of candidate thirds per image pair; this form costs a few dozen
// multiplications, and the exact tests (CircleThrough, SubtendedAnglesRad) then run only on the
// few candidates that pass it.
#pragma once

#include <cstddef>
#include <cstdint>
#include <opencv2/core.hpp>

namespace loopbench::loop {

struct TripleBounds {
  double min_radius_px = 0;
  double max_radius_px = 0;
  double max_scale_ratio = 1;  // >= 1: r_b / r_a within [1 / max_scale_ratio, max_scale_ratio]
  double theta_rad = 0;        // eq. (6)
};

class TriplePrefilter {
 public:
  // The first two points of the triple in image a (a0, a1) and their matches in image b (b0, b1).
  TriplePrefilter(const TripleBounds& bounds, const cv::Point2d& a0, const cv::Point2d& a1, const cv::Point2d& b0,
                  const cv::Point2d& b1);

  // False only when the triple (a0, a1, a2) / (b0, b1, b2) certainly fails one of: both radii in
  // [min_radius_px, max_radius_px], the radius ratio within max_scale_ratio, the angle test with
  // theta_rad. The margins (relative 1e-6 on radii, 1e-4 rad on theta) cover the rounding of both
  // forms, so it never rejects a triple that the exact tests accept.
  bool MayPass(const cv::Point2d& a2, const cv::Point2d& b2) const;

  // MayPass for n thirds at once (coordinates of a2 and b2 as separate arrays): pass[i] is 1 or 0
  // (MayPass is the batch of one). Branch-free, so that it vectorises (the verdicts are
  // 64-bit like the coordinates: a byte per verdict kept the compiler from vectorising); the
  // search runs it over all neighbours of a trial, since nearly every trial fails on all of them.
  void MayPassBatch(const double* a2_x, const double* a2_y, const double* b2_x, const double* b2_y, size_t n,
                    std::int64_t* pass) const;

  // One image's first two points: p0, p1 and the edge p1 - p0 with its squared length.
  struct Side {
    double p0x, p0y, p1x, p1y, ex, ey, edge_sq;
  };

 private:
  static Side SideOf(const cv::Point2d& p0, const cv::Point2d& p1);

  Side a_, b_;
  double min_radius_sq_ = 0, max_radius_sq_ = 0, scale_sq_ = 1;
  double cos_theta_ = -1;
  bool test_angles_ = false;
};

}  // namespace loopbench::loop
