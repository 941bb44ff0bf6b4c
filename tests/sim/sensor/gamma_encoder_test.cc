#include "sim/sensor/gamma_encoder.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>

#include "tests/testing/uniform_lcg.h"

namespace loopbench::sim {
namespace {

// The table gives the reference's code everywhere: at random values (also outside [0, 1]) and
// at every threshold and its neighbouring doubles, for the default gamma and a linear one.
TEST(GammaEncoder, EncodesExactlyLikePowAndRound) {
  for (double gamma : {2.2, 1.0, 1.8, 0.3, 6.0}) {  // 0.3: steep near 1, finer buckets
    const GammaEncoder encoder(1.0 / gamma);
    loopbench::testing::UniformLcg uniform(12345);
    for (int k = 0; k < 200000; ++k) {
      const double linear = uniform() * 1.2 - 0.1;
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
