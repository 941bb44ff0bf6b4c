// Circles through three matched corners (seed 000 §III, eq. 4-5) and the angle test of eq. (6).
#pragma once

#include <array>
#include <opencv2/core.hpp>
#include <optional>

namespace loopbench::loop {

struct Circle {
  cv::Point2d centre_px;
  double radius_px = 0;
};

// The circle whose boundary passes through p1, p2, p3, from the determinant equation (4) expanded
// by minors as in eq. (5): x0 = 0.5 M12/M11, y0 = -0.5 M13/M11, r = sqrt(x0^2 + y0^2 + M14/M11).
// The minors are taken relative to p1 (a translation, which leaves the circle unchanged) so that
// large pixel coordinates do not cost precision. Empty when the points are (nearly) collinear:
// |M11| below `min_relative_area` times the squared longest side, i.e. no finite circle.
std::optional<Circle> CircleThrough(const cv::Point2d& p1, const cv::Point2d& p2, const cv::Point2d& p3,
                                    double min_relative_area = 1e-6);

// The signed angles (rad, in (-pi, pi]) subtended at `centre` by the point pairs (x1, x2),
// (x2, x3), (x3, x1): our reading of seed 000 fig. 4. Signed, so a mirrored triple differs.
std::array<double, 3> SubtendedAnglesRad(const cv::Point2d& centre, const cv::Point2d& x1, const cv::Point2d& x2,
                                         const cv::Point2d& x3);
// The same through another arctangent `atan2(y, x)` (e.g. FastAtan2 where the search tests many
// triples and a small error is covered by a margin).
template <typename Atan2>
std::array<double, 3> SubtendedAnglesRad(const cv::Point2d& centre, const cv::Point2d& x1, const cv::Point2d& x2,
                                         const cv::Point2d& x3, Atan2 atan2) {
  auto angle = [&](const cv::Point2d& from, const cv::Point2d& to) {
    const cv::Point2d a = from - centre, b = to - centre;
    return atan2(a.x * b.y - a.y * b.x, a.x * b.x + a.y * b.y);
  };
  return {angle(x1, x2), angle(x2, x3), angle(x3, x1)};
}

// Seed 000 eq. (6): true when |alpha - alpha'|, |beta - beta'| and |gamma - gamma'| (each wrapped
// to [0, pi]) are all below `theta_rad`.
bool AnglesAgree(const std::array<double, 3>& angles_a, const std::array<double, 3>& angles_b, double theta_rad);

}  // namespace loopbench::loop
