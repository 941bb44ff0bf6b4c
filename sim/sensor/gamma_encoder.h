// The sensor's last step, round(255 * clamp(linear, 0, 1)^(1 / gamma)), without a pow() per
// pixel: the 255 thresholds where the code steps up, and a table indexed by the exponent and the
// leading mantissa bits of the value that gives the code at the start of its bucket, which one
// or two threshold comparisons then correct.
#pragma once

#include <array>
#include <bit>
#include <cstdint>
#include <vector>

namespace loopbench::sim {

// The reference: the 8-bit code of a linear value (std::pow and std::lround).
std::uint8_t GammaEncodeReference(double linear, double inverse_gamma);

class GammaEncoder {
 public:
  // Bisects every threshold on GammaEncodeReference itself, so Encode() returns exactly its
  // codes (it is monotone in `linear`).
  explicit GammaEncoder(double inverse_gamma);

  // GammaEncodeReference(linear, inverse_gamma); below 0 (and NaN) 0, from 1 on 255.
  std::uint8_t Encode(double linear) const {
    if (!(linear >= first_bucket_start_)) return 0;  // below every threshold, or NaN
    if (linear >= 1.0) return 255;
    const std::uint64_t bucket = (std::bit_cast<std::uint64_t>(linear) >> bucket_shift_) - first_bucket_;
    int code = bucket_code_[bucket];
    // Buckets are narrow enough that a code steps at most twice inside one (see the
    // constructor); threshold_[256] is +inf.
    code += linear >= threshold_[code + 1] ? 1 : 0;
    code += linear >= threshold_[code + 1] ? 1 : 0;
    return static_cast<std::uint8_t>(code);
  }

  // The smallest linear value that gets `code` (1 .. 255).
  double Threshold(int code) const { return threshold_[code]; }

 private:
  std::array<double, 257> threshold_{};  // [1 .. 255]; [0] unused, [256] = +inf
  // Buckets: doubles with the same exponent and leading mantissa bits, from the power of two
  // at or below threshold_[1] up to 1.
  double first_bucket_start_ = 0;
  int bucket_shift_ = 0;
  std::uint64_t first_bucket_ = 0;
  std::vector<std::uint8_t> bucket_code_;  // the code of each bucket's smallest double
};

}  // namespace loopbench::sim
