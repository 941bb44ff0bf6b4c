// atan2 to within 1e-5 rad at a fraction of libm's cost, for orientation histograms: a SIFT
// descriptor takes one per pixel of its patch (625 per circle) and bins them into 45 degree
// sectors, where libm's last digits change nothing.
#pragma once

#include <cmath>

namespace loopbench::loop {

// The angle of (x, y) in (-pi, pi], 0 for (0, 0); |error| < 1e-5 rad.
// Written with selects instead of early returns so that loops over it vectorise; every path
// computes what the branchy form did, so the values are the same.
inline double FastAtan2(double y, double x) {
  const double ax = std::abs(x), ay = std::abs(y);
  const double big = ax > ay ? ax : ay, small = ax > ay ? ay : ax;
  const double t = small / (big == 0 ? 1.0 : big);  // in [0, 1]; 0 for (0, 0)
  const double t2 = t * t;
  // Minimax polynomial for atan on [0, 1] (odd, degree 11).
  double a = t * (0.99997726 + t2 * (-0.33262347 + t2 * (0.19354346 + t2 * (-0.11643287 + t2 * (0.05265332 +
                                                                                              t2 * -0.01172120)))));
  a = ay > ax ? M_PI_2 - a : a;
  a = x < 0 ? M_PI - a : a;
  return y < 0 ? -a : a;
}

}  // namespace loopbench::loop
