#include "sim/sensor/gamma_encoder.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "slam/io/error.h"

namespace loopbench::sim {

std::uint8_t GammaEncodeReference(double linear, double inverse_gamma) {
  const double clamped = std::clamp(linear, 0.0, 1.0);
  return static_cast<std::uint8_t>(std::lround(std::pow(clamped, inverse_gamma) * 255.0));
}

GammaEncoder::GammaEncoder(double inverse_gamma) {
  for (int code = 1; code <= 255; ++code) {
    // Non-negative doubles are ordered like their bit patterns: bisect those between 0 (code 0)
    // and 1 (code 255) for the first one whose code reaches `code`.
    std::uint64_t below = std::bit_cast<std::uint64_t>(0.0), at_or_above = std::bit_cast<std::uint64_t>(1.0);
    while (at_or_above - below > 1) {
      const std::uint64_t middle = below + (at_or_above - below) / 2;
      if (GammaEncodeReference(std::bit_cast<double>(middle), inverse_gamma) >= code) {
        at_or_above = middle;
      } else {
        below = middle;
      }
    }
    threshold_[code] = std::bit_cast<double>(at_or_above);
  }
  threshold_[256] = std::numeric_limits<double>::infinity();

  // The bucket width: mantissa bits added until no bucket holds more than two steps of the code
  // (near 1 a steep curve, gamma < 1, needs more). A bucket's codes lie between the code at its
  // start and the code at the next bucket's start.
  const std::uint64_t one_bits = std::bit_cast<std::uint64_t>(1.0);
  const std::uint64_t start_bits = std::bit_cast<std::uint64_t>(threshold_[1]) & ~((std::uint64_t{1} << 52) - 1);
  first_bucket_start_ = std::bit_cast<double>(start_bits);
  for (int mantissa_bits = 6;; ++mantissa_bits) {
    LB_CHECK(mantissa_bits <= 24, "GammaEncoder: no bucket width keeps two code steps per bucket");
    bucket_shift_ = 52 - mantissa_bits;
    first_bucket_ = start_bits >> bucket_shift_;
    const std::uint64_t buckets = (one_bits >> bucket_shift_) - first_bucket_;
    bucket_code_.resize(buckets);
    bool narrow_enough = true;
    for (std::uint64_t b = 0; b < buckets && narrow_enough; ++b) {
      const double start = std::bit_cast<double>((first_bucket_ + b) << bucket_shift_);
      const double next = std::bit_cast<double>((first_bucket_ + b + 1) << bucket_shift_);
      bucket_code_[b] = GammaEncodeReference(start, inverse_gamma);
      narrow_enough = GammaEncodeReference(next, inverse_gamma) - bucket_code_[b] <= 2;
    }
    if (narrow_enough) break;
  }
}

}  // namespace loopbench::sim
