#include "sim/sensor/gamma_encoder.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>

namespace loopbench::sim {
namespace {

// A uniform in [0, 1) from a 64-bit LCG state.
double Uniform(std::uint64_t* state) {
  *state = *state * 6364136223846793005ull + 1442695040888963407ull;
  return static_cast<double>(*state >> 11) * 0x1.0p-53;
}

// The table gives the reference's code everywhere: at random values (also outside [0, 1]) and
// at every threshold and its neighbouring doubles, for the default gamma and a linear one.
TEST(GammaEncoder, EncodesExactlyLikePowAndRound) {
  for (double gamma : {2.2, 1.0, 1.8, 0.3, 6.0}) {  // 0.3: steep near 1, finer buckets
    const GammaEncoder encoder(1.0 / gamma);
    std::uint64_t state = 12345;
    for (int k = 0; k < 200000; ++k) {
      const double linear = Uniform(&state) * 1.2 - 0.1;
      ASSERT_EQ(encoder.Encode(linear), GammaEncodeReference(linear, 1.0 / gamma)) << linear << " gamma " << gamma;
    }
    for (int code = 1; code <= 255; ++code) {
      const double threshold = encoder.Threshold(code);
      const double below = std::nextafter(threshold, 0.0), above = std::nextafter(threshold, 2.0);
      EXPECT_EQ(encoder.Encode(threshold), code);
      EXPECT_EQ(encoder.Encode(below), code - 1) << "code " << code << " gamma " << gamma;
      EXPECT_EQ(GammaEncodeReference(below, 1.0 / gamma), code - 1);
      EXPECT_EQ(encoder.Encode(above), GammaEncodeReference(above, 1.0 / gamma));
    }
    EXPECT_EQ(encoder.Encode(-1.0), 0);
    EXPECT_EQ(encoder.Encode(0.0), 0);
    EXPECT_EQ(encoder.Encode(1.0), 255);
    EXPECT_EQ(encoder.Encode(7.0), 255);
  }
}

}  // namespace
}  // namespace loopbench::sim
