// A fixed uniform generator for synthetic test data: a 64-bit linear congruential generator
// (Knuth's MMIX constants), so that the data is the same on every machine and standard library
// (std::uniform_real_distribution is not specified bit for bit).
#pragma once

#include <cstdint>

namespace loopbench::testing {

class UniformLcg {
 public:
  explicit UniformLcg(std::uint64_t state) : state_(state) {}
  // One LCG step.
  static constexpr std::uint64_t Step(std::uint64_t state) {
    return state * 6364136223846793005ULL + 1442695040888963407ULL;
  }
  // The next value in [0, 1): the top 53 bits of the stepped state.
  double operator()() {
    state_ = Step(state_);
    return static_cast<double>(state_ >> 11) * 0x1.0p-53;
  }

 private:
  std::uint64_t state_;
};

}  // namespace loopbench::testing
