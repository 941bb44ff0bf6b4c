// Standard normal draws from counter-based hashes for the sensor noise: the normal quantile
// function (Acklam's rational approximation, relative error below 1.2e-9) of a uniform taken
// from the hash's top 52 bits. One rational function for 95 % of the draws, a log and a sqrt for
// the tails only: several times cheaper than Box-Muller's log, sqrt and cos for every draw.
#pragma once

#include <cmath>
#include <cstdint>

namespace loopbench::sim {

// The uniform in (0, 1) of a 64-bit hash: (top 52 bits + 0.5) / 2^52, exactly representable
// (with 53 bits the largest value would round to 1, whose quantile is infinite).
inline double UniformFromHash(std::uint64_t hash) {
  return (static_cast<double>(hash >> 12) + 0.5) * 0x1.0p-52;
}

// x with Phi(x) = p for p in (0, 1).
inline double NormalQuantile(double p) {
  constexpr double a[6] = {-3.969683028665376e+01, 2.209460984245205e+02, -2.759285104469687e+02,
                           1.383577518672690e+02,  -3.066479806614716e+01, 2.506628277459239e+00};
  constexpr double b[5] = {-5.447609879822406e+01, 1.615858368580409e+02, -1.556989798598866e+02,
                           6.680131188771972e+01,  -1.328068155288572e+01};
  constexpr double c[6] = {-7.784894002430293e-03, -3.223964580411365e-01, -2.400758277161838e+00,
                           -2.549732539343734e+00, 4.374664141464968e+00,  2.938163982698783e+00};
  constexpr double d[4] = {7.784695709041462e-03, 3.224671290700398e-01, 2.445134137142996e+00,
                           3.754408661907416e+00};
  constexpr double kLowTail = 0.02425;
  if (p >= kLowTail && p <= 1 - kLowTail) {
    const double q = p - 0.5, r = q * q;
    return (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * q /
           (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1);
  }
  // The tails, mirrored: the upper one as minus the lower one at 1 - p.
  const bool upper = p > 0.5;
  const double q = std::sqrt(-2 * std::log(upper ? 1 - p : p));
  const double x = (((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
                   ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1);
  return upper ? -x : x;
}

// A standard normal from one 64-bit hash.
inline double NormalFromHash(std::uint64_t hash) { return NormalQuantile(UniformFromHash(hash)); }

}  // namespace loopbench::sim
