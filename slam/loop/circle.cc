#include "slam/loop/circle.h"

#include <algorithm>
#include <cmath>

namespace loopbench::loop {
namespace {

double Det3(double a, double b, double c, double d, double e, double f, double g, double h, double i) {
  return a * (e * i - f * h) - b * (d * i - f * g) + c * (d * h - e * g);
}

double WrapToPi(double angle_rad) {
  const double wrapped = std::remainder(angle_rad, 2 * M_PI);
  return wrapped <= -M_PI ? wrapped + 2 * M_PI : wrapped;
}

}  // namespace

std::optional<Circle> CircleThrough(const cv::Point2d& p1, const cv::Point2d& p2, const cv::Point2d& p3,
                                    double min_relative_area) {
  // Rows (x^2 + y^2, x, y, 1) of eq. (4) for the three points, relative to p1.
  const cv::Point2d q[3] = {{0, 0}, p2 - p1, p3 - p1};
  double s[3], x[3], y[3];
  for (int k = 0; k < 3; ++k) {
    x[k] = q[k].x;
    y[k] = q[k].y;
    s[k] = x[k] * x[k] + y[k] * y[k];
  }
  // M1j: the minor of the 4x4 matrix of eq. (4) without row 1 and column j.
  const double m11 = Det3(x[0], y[0], 1, x[1], y[1], 1, x[2], y[2], 1);
  const double m12 = Det3(s[0], y[0], 1, s[1], y[1], 1, s[2], y[2], 1);
  const double m13 = Det3(s[0], x[0], 1, s[1], x[1], 1, s[2], x[2], 1);
  const double m14 = Det3(s[0], x[0], y[0], s[1], x[1], y[1], s[2], x[2], y[2]);
  const double longest_sq = std::max({s[1], s[2], (x[2] - x[1]) * (x[2] - x[1]) + (y[2] - y[1]) * (y[2] - y[1])});
  if (!(longest_sq > 0) || std::abs(m11) <= min_relative_area * longest_sq) return std::nullopt;
  const double x0 = 0.5 * m12 / m11;
  const double y0 = -0.5 * m13 / m11;
  const double r_sq = x0 * x0 + y0 * y0 + m14 / m11;
  if (!(r_sq > 0)) return std::nullopt;
  return Circle{cv::Point2d(x0, y0) + p1, std::sqrt(r_sq)};
}

std::array<double, 3> SubtendedAnglesRad(const cv::Point2d& centre, const cv::Point2d& x1, const cv::Point2d& x2,
                                         const cv::Point2d& x3) {
  return SubtendedAnglesRad(centre, x1, x2, x3, [](double y, double x) { return std::atan2(y, x); });
}

bool AnglesAgree(const std::array<double, 3>& angles_a, const std::array<double, 3>& angles_b, double theta_rad) {
  for (int k = 0; k < 3; ++k) {
    if (!(std::abs(WrapToPi(angles_a[k] - angles_b[k])) < theta_rad)) return false;
  }
  return true;
}

}  // namespace loopbench::loop
