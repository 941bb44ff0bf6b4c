#include "sim/sensor/gamma_encoder.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>

#include "sim/sensor/normal_quantile.h"

namespace loopbench::sim {
namespace {

// The table gives the reference's code everywhere: at random values (also outside [0, 1]) and
// at every threshold and its neighbouring doubles, for the default gamma and a linear one.
TEST(GammaEncoder, EncodesExactlyLikePowAndRound) {
  for (double gamma : {2.2, 1.0, 1.8, 0.3, 6.0}) {  // 0.3: steep near 1, finer buckets
    const GammaEncoder encoder(1.0 / gamma);
    std::uint64_t state = 12345;
    for (int k = 0; k < 200000; ++k) {
      state = state * 6364136223846793005ull + 1442695040888963407ull;
      const double linear = UniformFromHash(state) * 1.2 - 0.1;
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

// Known quantiles of the standard normal, to Acklam's relative error, in both tails and the
// centre; and the moments of many draws from hashes.
TEST(NormalQuantile, MatchesKnownQuantilesAndMoments) {
  EXPECT_EQ(NormalQuantile(0.5), 0.0);
  EXPECT_NEAR(NormalQuantile(0.975), 1.959963984540054, 1.959963984540054 * 2e-9);
  EXPECT_NEAR(NormalQuantile(0.025), -1.959963984540054, 1.959963984540054 * 2e-9);
  EXPECT_NEAR(NormalQuantile(0.001), -3.090232306167813, 3.090232306167813 * 2e-9);
  EXPECT_NEAR(NormalQuantile(0.999), 3.090232306167813, 3.090232306167813 * 2e-9);
  EXPECT_NEAR(NormalQuantile(0.8413447460685429), 1.0, 2e-9);
  EXPECT_NEAR(NormalQuantile(1e-9), -5.997807015007686, 5.997807015007686 * 2e-9);
  double sum = 0, sum2 = 0, sum4 = 0;
  const int n = 1000000;
  std::uint64_t state = 99;
  for (int k = 0; k < n; ++k) {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    const double x = NormalFromHash(state);
    ASSERT_TRUE(std::isfinite(x));
    sum += x;
    sum2 += x * x;
    sum4 += x * x * x * x;
  }
  EXPECT_NEAR(sum / n, 0.0, 0.005);
  EXPECT_NEAR(sum2 / n, 1.0, 0.005);
  EXPECT_NEAR(sum4 / n, 3.0, 0.05);  // the kurtosis of a normal: the tails are there
  EXPECT_GT(UniformFromHash(0), 0.0);
  EXPECT_LT(UniformFromHash(std::numeric_limits<std::uint64_t>::max()), 1.0);
}

}  // namespace
}  // namespace loopbench::sim
