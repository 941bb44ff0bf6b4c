#include "sim/scene/texture.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace loopbench::sim {
namespace {

// What a texel of value `linear` is stored as.
float Stored(float linear) { return Texture::Decode(Texture::Encode(linear)); }
Rgb Stored(const Rgb& c) { return {Stored(c.r), Stored(c.g), Stored(c.b)}; }

void ExpectRgbEq(const Rgb& actual, const Rgb& expected) {
  EXPECT_EQ(actual.r, expected.r);
  EXPECT_EQ(actual.g, expected.g);
  EXPECT_EQ(actual.b, expected.b);
}

void ExpectRgbNear(const Rgb& actual, const Rgb& expected, float tolerance) {
  EXPECT_NEAR(actual.r, expected.r, tolerance);
  EXPECT_NEAR(actual.g, expected.g, tolerance);
  EXPECT_NEAR(actual.b, expected.b, tolerance);
}

// Deterministic values in [0, 1] for test texels.
float Hash01(std::uint32_t i) {
  std::uint32_t h = i * 0x9E3779B9u;
  h ^= h >> 16;
  h *= 0x7FEB352Du;
  h ^= h >> 15;
  return static_cast<float>(h >> 8) / static_cast<float>(1u << 24);
}

TEST(TextureCode, EveryCodeRoundTripsAndZeroAndOneAreExact) {
  for (int code = 0; code < 256; ++code) {
    EXPECT_EQ(Texture::Encode(Texture::Decode(static_cast<std::uint8_t>(code))), code);
  }
  EXPECT_EQ(Stored(0.0f), 0.0f);
  EXPECT_EQ(Stored(1.0f), 1.0f);
  EXPECT_EQ(Texture::Decode(128), 128.0f * 128.0f / 65025.0f);
  // Out of range and NaN clamp instead of wrapping around.
  EXPECT_EQ(Texture::Encode(-0.5f), 0);
  EXPECT_EQ(Texture::Encode(7.0f), 255);
  EXPECT_EQ(Texture::Encode(std::nanf("")), 0);
}

TEST(TextureCode, QuantisationErrorStaysWithinTheBoundWhichIsTight) {
  double worst_ratio = 0, worst_error = 0;
  for (int k = 0; k <= 100000; ++k) {
    const float x = static_cast<float>(k) / 100000.0f;
    const float error = std::abs(Stored(x) - x);
    ASSERT_LE(error, Texture::QuantisationBound(x)) << "x = " << x;
    worst_ratio = std::max(worst_ratio, static_cast<double>(error / Texture::QuantisationBound(x)));
    worst_error = std::max(worst_error, static_cast<double>(error));
  }
  EXPECT_GT(worst_ratio, 0.9);      // the bound is not loose
  EXPECT_LT(worst_error, 0.00395);  // at most ~1 code step of an 8-bit linear value, near white
  // Dark values keep relative precision (what 8-bit linear storage would lose): 1 % at 0.05.
  EXPECT_LT(std::abs(Stored(0.05f) - 0.05f), 0.01f * 0.05f);
}

TEST(Texture, ConstantTextureSamplesItsStoredValueAtEveryLod) {
  const Rgb colour{0.25f, 0.5f, 0.75f};
  const Texture texture(8, 4, std::vector<Rgb>(32, colour));
  EXPECT_EQ(texture.num_levels(), 4);  // 8x4, 4x2, 2x1, 1x1
  for (float lod : {-1.0f, 0.0f, 0.3f, 1.0f, 2.5f, 3.0f, 10.0f}) {
    for (float u : {-3.7f, 0.0f, 0.1f, 0.99f, 12.3f}) {
      ExpectRgbEq(texture.Sample(u, 0.37f * u + 0.2f, lod), Stored(colour));
    }
  }
  ExpectRgbNear(Stored(colour), colour, Texture::QuantisationBound(0.75f));
}

TEST(Texture, CheckerCoarsestLevelIsTheMean) {
  const Rgb black{0, 0, 0}, white{1, 1, 1};
  const Texture texture(2, 2, {black, white, white, black});
  ASSERT_EQ(texture.num_levels(), 2);
  const float mean = Stored(0.5f);  // 180^2 / 255^2
  EXPECT_EQ(Texture::Encode(0.5f), 180);
  ExpectRgbEq(texture.Sample(0.3f, 0.8f, 1.0f), {mean, mean, mean});
  ExpectRgbEq(texture.Sample(0.3f, 0.8f, 7.0f), {mean, mean, mean});
  // Halfway between the levels blends them: texel centre (0.25, 0.25) is black at level 0.
  ExpectRgbEq(texture.Sample(0.25f, 0.25f, 0.5f), {0.5f * mean, 0.5f * mean, 0.5f * mean});
}

TEST(Texture, BilinearAtTexelCentresReturnsTexels) {
  const int width = 4, height = 2;
  std::vector<Rgb> texels;
  for (int i = 0; i < width * height; ++i) texels.push_back({0.1f * i, 1.0f - 0.1f * i, 0.05f * i * i});
  const Texture texture(width, height, texels);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      const float u = (x + 0.5f) / width, v = (y + 0.5f) / height;
      ExpectRgbEq(texture.Texel(0, x, y), Stored(texels[y * width + x]));
      ExpectRgbEq(texture.Sample(u, v, 0.0f), Stored(texels[y * width + x]));
      ExpectRgbNear(texture.Sample(u + 3.0f, v - 2.0f, 0.0f), Stored(texels[y * width + x]), 1e-5f);  // wraps
    }
  }
  // Halfway between the last and the first column blends them (wrap-around).
  const Rgb a = Stored(texels[3]), b = Stored(texels[0]);
  ExpectRgbNear(texture.Sample(1.0f, 0.25f, 0.0f), {(a.r + b.r) / 2, (a.g + b.g) / 2, (a.b + b.b) / 2}, 1e-6f);
}

TEST(Texture, BlockedStorageKeepsEveryTexelAtItsPlaceOnEveryLevelShape) {
  // 4x4 blocks, partial blocks (width or height below 4) and 1-texel-wide levels.
  for (const auto& [width, height] : {std::pair{16, 8}, std::pair{8, 2}, std::pair{2, 8}, std::pair{32, 1},
                                      std::pair{1, 16}, std::pair{4, 4}}) {
    std::vector<Rgb> texels;
    for (int i = 0; i < width * height; ++i) {
      texels.push_back({Hash01(3 * i), Hash01(3 * i + 1), Hash01(3 * i + 2)});
    }
    const Texture texture(width, height, texels);
    for (int y = 0; y < height; ++y) {
      for (int x = 0; x < width; ++x) {
        const Rgb expected = Stored(texels[y * width + x]);
        ExpectRgbEq(texture.Texel(0, x, y), expected);
        ExpectRgbEq(texture.Sample((x + 0.5f) / width, (y + 0.5f) / height, 0.0f), expected);
      }
    }
  }
}

TEST(Texture, QuantisedSamplesStayWithinTheBoundOfTheFloatPath) {
  // Against float references computed here: bilinear on the float input at level 0 and the
  // float 2x2 mean at level 1. Bilinear weights sum to 1, so a sample errs by at most the
  // largest bound of its four texels.
  const int size = 16;
  std::vector<Rgb> texels;
  for (int i = 0; i < size * size; ++i) texels.push_back({Hash01(3 * i), Hash01(3 * i + 1), Hash01(3 * i + 2)});
  const Texture texture(size, size, texels);
  const float bound = Texture::QuantisationBound(1.0f);
  auto at = [&](int x, int y) -> const Rgb& { return texels[((y + size) % size) * size + (x + size) % size]; };
  double worst = 0;
  for (int k = 0; k < 2000; ++k) {
    const float u = 3.0f * Hash01(1000 + 2 * k) - 1.0f, v = 3.0f * Hash01(1001 + 2 * k) - 1.0f;
    const float x = (u - std::floor(u)) * size - 0.5f, y = (v - std::floor(v)) * size - 0.5f;
    const int x0 = static_cast<int>(std::floor(x)), y0 = static_cast<int>(std::floor(y));
    const float tx = x - x0, ty = y - y0;
    auto bilinear = [&](float Rgb::*c) {
      const float top = at(x0, y0).*c + (at(x0 + 1, y0).*c - at(x0, y0).*c) * tx;
      const float bottom = at(x0, y0 + 1).*c + (at(x0 + 1, y0 + 1).*c - at(x0, y0 + 1).*c) * tx;
      return top + (bottom - top) * ty;
    };
    const Rgb reference{bilinear(&Rgb::r), bilinear(&Rgb::g), bilinear(&Rgb::b)};
    const Rgb sample = texture.Sample(u, v, 0.0f);
    ExpectRgbNear(sample, reference, bound + 1e-6f);
    worst = std::max({worst, std::abs(static_cast<double>(sample.r - reference.r)),
                      std::abs(static_cast<double>(sample.g - reference.g))});
  }
  EXPECT_GT(worst, 0.0);  // quantisation is really there (the test compares two paths)
  for (int y = 0; y < size / 2; ++y) {
    for (int x = 0; x < size / 2; ++x) {
      const Rgb& a = at(2 * x, 2 * y);
      const Rgb& b = at(2 * x + 1, 2 * y);
      const Rgb& c = at(2 * x, 2 * y + 1);
      const Rgb& d = at(2 * x + 1, 2 * y + 1);
      const Rgb mean{(a.r + b.r + c.r + d.r) / 4, (a.g + b.g + c.g + d.g) / 4, (a.b + b.b + c.b + d.b) / 4};
      const Rgb texel = texture.Texel(1, x, y);
      EXPECT_NEAR(texel.r, mean.r, Texture::QuantisationBound(mean.r) + 1e-6f);
      EXPECT_NEAR(texel.g, mean.g, Texture::QuantisationBound(mean.g) + 1e-6f);
      EXPECT_NEAR(texel.b, mean.b, Texture::QuantisationBound(mean.b) + 1e-6f);
    }
  }
}

TEST(Texture, FourAtOnceGivesTheBitsOfOneAtATime) {
  const int width = 32, height = 16;
  std::vector<Rgb> texels;
  for (int i = 0; i < width * height; ++i) texels.push_back({Hash01(3 * i), Hash01(3 * i + 1), Hash01(3 * i + 2)});
  const Texture texture(width, height, texels);
  ASSERT_EQ(texture.num_levels(), 6);
  int checked = 0;
  for (int k = 0; k < 4000; ++k) {
    float u[4], v[4], lod[4], r[4], g[4], b[4];
    // Every 4th group: one lod for all four (the SIMD case), else independent lods (mixed levels).
    const float shared_lod = 7.0f * Hash01(50000 + k) - 1.0f;
    for (int i = 0; i < 4; ++i) {
      u[i] = 6.0f * Hash01(10000 + 8 * k + i) - 3.0f;
      v[i] = 6.0f * Hash01(10004 + 8 * k + i) - 3.0f;
      lod[i] = k % 4 != 0 ? shared_lod + 0.01f * static_cast<float>(i) : 7.0f * Hash01(60000 + 4 * k + i) - 1.0f;
    }
    if (k % 50 == 1) u[k % 4] = std::nanf("");  // falls back to one at a time
    if (k % 50 == 2) v[k % 4] = 5e8f;           // needs Reduce(): likewise
    if (k % 50 == 3) lod[k % 4] = std::nanf("");
    texture.Sample4(u, v, lod, r, g, b);
    for (int i = 0; i < 4; ++i) {
      const Rgb one = texture.Sample(u[i], v[i], lod[i]);
      ASSERT_EQ(r[i], one.r) << "group " << k << " lane " << i;
      ASSERT_EQ(g[i], one.g) << "group " << k << " lane " << i;
      ASSERT_EQ(b[i], one.b) << "group " << k << " lane " << i;
      ++checked;
    }
  }
  EXPECT_EQ(checked, 16000);
}

// Groups of eight through SampleMany (Sample8 in AVX2 builds): mostly one level for all eight
// (the SIMD case, including lod <= 0 and lod past the last level and wrap-around at the
// texture's edge), sometimes mixed levels or lanes that need Reduce() (one at a time).
TEST(Texture, EightAtOnceGivesTheBitsOfOneAtATime) {
  const int width = 64, height = 32;
  std::vector<Rgb> texels;
  for (int i = 0; i < width * height; ++i) texels.push_back({Hash01(3 * i + 7), Hash01(3 * i + 8), Hash01(3 * i + 9)});
  const Texture texture(width, height, texels);
  ASSERT_EQ(texture.num_levels(), 7);
  constexpr int kGroups = 3000, kLanes = 8;
  std::vector<float> u(kGroups * kLanes), v(u.size()), lod(u.size()), r(u.size()), g(u.size()), b(u.size());
  for (int k = 0; k < kGroups; ++k) {
    const float shared_lod = 9.0f * Hash01(70000 + k) - 1.5f;  // some <= 0, some past the last level
    const float base_u = 4.0f * Hash01(71000 + k) - 2.0f, base_v = 4.0f * Hash01(72000 + k) - 2.0f;
    for (int i = 0; i < kLanes; ++i) {
      const int at = kLanes * k + i;
      // Neighbouring points like a pixel block; every 5th group spreads them over the texture.
      const float spread = k % 5 == 0 ? 1.0f : 0.02f;
      u[at] = base_u + spread * Hash01(80000 + at);
      v[at] = base_v + spread * Hash01(90000 + at);
      lod[at] = k % 7 == 3 ? 7.0f * Hash01(100000 + at) - 1.0f : shared_lod + 0.001f * static_cast<float>(i);
    }
    if (k % 40 == 1) u[kLanes * k + k % kLanes] = std::nanf("");
    if (k % 40 == 2) v[kLanes * k + k % kLanes] = -7e8f;
    if (k % 40 == 3) lod[kLanes * k + k % kLanes] = std::nanf("");
  }
  texture.SampleMany(u.data(), v.data(), lod.data(), static_cast<int>(u.size()), r.data(), g.data(), b.data());
  for (std::size_t at = 0; at < u.size(); ++at) {
    const Rgb one = texture.Sample(u[at], v[at], lod[at]);
    ASSERT_EQ(r[at], one.r) << "point " << at << " (SIMD build: " << Texture::HasSample8() << ")";
    ASSERT_EQ(g[at], one.g) << "point " << at;
    ASSERT_EQ(b[at], one.b) << "point " << at;
  }
}

// Groups of sixteen through SampleMany (Sample16 in AVX-512 builds) with every lane on its own
// mip level, on a non-square texture (levels of different aspect, down to 1x1).
TEST(Texture, SixteenAtOnceWithMixedLevelsGivesTheBitsOfOneAtATime) {
  const int width = 128, height = 8;
  std::vector<Rgb> texels;
  for (int i = 0; i < width * height; ++i) texels.push_back({Hash01(5 * i + 1), Hash01(5 * i + 2), Hash01(5 * i + 3)});
  const Texture texture(width, height, texels);
  ASSERT_EQ(texture.num_levels(), 8);
  constexpr int kPoints = 16 * 500;
  std::vector<float> u(kPoints), v(kPoints), lod(kPoints), r(kPoints), g(kPoints), b(kPoints);
  for (int at = 0; at < kPoints; ++at) {
    u[at] = 6.0f * Hash01(110000 + at) - 3.0f;
    v[at] = 6.0f * Hash01(120000 + at) - 3.0f;
    lod[at] = 10.0f * Hash01(130000 + at) - 1.0f;  // some <= 0, some past the last level
    if (at % 97 == 5) lod[at] = static_cast<float>(at % 8);  // exactly on a level
  }
  texture.SampleMany(u.data(), v.data(), lod.data(), kPoints, r.data(), g.data(), b.data());
  for (int at = 0; at < kPoints; ++at) {
    const Rgb one = texture.Sample(u[at], v[at], lod[at]);
    ASSERT_EQ(r[at], one.r) << "point " << at << " (AVX-512 build: " << Texture::HasSample16() << ")";
    ASSERT_EQ(g[at], one.g) << "point " << at;
    ASSERT_EQ(b[at], one.b) << "point " << at;
  }
}

// Groups of sixteen neighbouring points like the renderer's 4x4 pixel blocks, on the fine
// levels (the mixed-levels test above scatters its lanes), every 4th group straddling the
// texture's right edge, where some lanes' right texel wraps around to column 0.
TEST(Texture, SixteenNeighbouringPointsGiveTheBitsOfOneAtATime) {
  const int width = 64, height = 64;
  std::vector<Rgb> texels;
  for (int i = 0; i < width * height; ++i) texels.push_back({Hash01(7 * i + 1), Hash01(7 * i + 2), Hash01(7 * i + 3)});
  const Texture texture(width, height, texels);
  constexpr int kGroups = 2000, kLanes = 16;
  std::vector<float> u(kGroups * kLanes), v(u.size()), lod(u.size()), r(u.size()), g(u.size()), b(u.size());
  for (int k = 0; k < kGroups; ++k) {
    // Every 4th group starts half a texel left of the right edge, so some lanes wrap.
    const float base_u = k % 4 == 0 ? 1.0f - 0.5f / width : 2.0f * Hash01(140000 + k) - 1.0f;
    const float base_v = 2.0f * Hash01(141000 + k) - 1.0f;
    const float shared_lod = 3.0f * Hash01(142000 + k) - 0.5f;  // fine levels, some <= 0
    for (int i = 0; i < kLanes; ++i) {
      const int at = kLanes * k + i;
      u[at] = base_u + static_cast<float>(i % 4) * 0.7f / width;
      v[at] = base_v + static_cast<float>(i / 4) * 0.7f / height;
      lod[at] = shared_lod + 0.01f * static_cast<float>(i);
    }
  }
  texture.SampleMany(u.data(), v.data(), lod.data(), static_cast<int>(u.size()), r.data(), g.data(), b.data());
  for (std::size_t at = 0; at < u.size(); ++at) {
    const Rgb one = texture.Sample(u[at], v[at], lod[at]);
    ASSERT_EQ(r[at], one.r) << "point " << at << " (AVX-512 build: " << Texture::HasSample16() << ")";
    ASSERT_EQ(g[at], one.g) << "point " << at;
    ASSERT_EQ(b[at], one.b) << "point " << at;
  }
}

// The grey copy's texel: the code of the luminance of the clamped linear channels.
float StoredGrey(const Rgb& c) { return Stored(0.2126f * c.r + 0.7152f * c.g + 0.0722f * c.b); }

TEST(Texture, GreyAtTexelCentresReturnsGreyTexelsAndBlendsAcrossBothWraps) {
  const int width = 8, height = 4;
  std::vector<Rgb> texels;
  for (int i = 0; i < width * height; ++i) texels.push_back({Hash01(3 * i + 1), Hash01(3 * i + 2), Hash01(3 * i + 3)});
  const Texture texture(width, height, texels);
  auto grey = [&](int x, int y) { return StoredGrey(texels[static_cast<std::size_t>(y) * width + x]); };
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      EXPECT_EQ(texture.SampleGrey((x + 0.5f) / width, (y + 0.5f) / height, 0.0f), grey(x, y)) << x << ", " << y;
    }
  }
  // Halfway between the last and the first column, and between the last and the first row:
  // the pairs of the stored rows hold the wrapped neighbours.
  for (int y = 0; y < height; ++y) {
    const float a = grey(width - 1, y), b = grey(0, y);
    EXPECT_EQ(texture.SampleGrey(1.0f, (y + 0.5f) / height, 0.0f), a + (b - a) * 0.5f) << "row " << y;
  }
  for (int x = 0; x < width; ++x) {
    const float a = grey(x, height - 1), b = grey(x, 0);
    EXPECT_EQ(texture.SampleGrey((x + 0.5f) / width, 1.0f, 0.0f), a + (b - a) * 0.5f) << "column " << x;
  }
  // The corner where both wrap: the four corner texels.
  const float top = grey(width - 1, height - 1) + (grey(0, height - 1) - grey(width - 1, height - 1)) * 0.5f;
  const float bottom = grey(width - 1, 0) + (grey(0, 0) - grey(width - 1, 0)) * 0.5f;
  EXPECT_EQ(texture.SampleGrey(1.0f, 1.0f, 0.0f), top + (bottom - top) * 0.5f);
}

// On every level and between levels, the grey sample is the luminance of the colour sample
// up to the two codes' rounding (the colour texels' and the grey texel's), and no closer than
// that on average would be expected of a different filter or a misplaced texel.
TEST(Texture, GreyIsTheLuminanceOfTheColourSampleWithinTheCodesRounding) {
  const int width = 64, height = 32;
  std::vector<Rgb> texels;
  for (int i = 0; i < width * height; ++i) texels.push_back({Hash01(9 * i + 1), Hash01(9 * i + 2), Hash01(9 * i + 3)});
  const Texture texture(width, height, texels);
  double sum_error = 0, worst = 0;
  const int points = 20000;
  for (int at = 0; at < points; ++at) {
    const float u = 4.0f * Hash01(200000 + at) - 2.0f, v = 4.0f * Hash01(210000 + at) - 2.0f;
    const float lod = 8.0f * Hash01(220000 + at) - 1.0f;
    const Rgb colour = texture.Sample(u, v, lod);
    const double luminance = 0.2126 * colour.r + 0.7152 * colour.g + 0.0722 * colour.b;
    const double error = std::abs(texture.SampleGrey(u, v, lod) - luminance);
    sum_error += error;
    worst = std::max(worst, error);
  }
  // Each texel's two roundings: at most QuantisationBound(1) each.
  EXPECT_LE(worst, 2 * Texture::QuantisationBound(1.0f));
  EXPECT_LT(sum_error / points, 0.5 * Texture::QuantisationBound(1.0f));
}

// Groups of sixteen through SampleGreyMany (SampleGrey16 in AVX-512 builds): every lane on its
// own level, then neighbouring lanes straddling the right and bottom edges.
TEST(Texture, SixteenGreyAtOnceGivesTheBitsOfOneAtATime) {
  const int width = 128, height = 8;
  std::vector<Rgb> texels;
  for (int i = 0; i < width * height; ++i) texels.push_back({Hash01(5 * i + 1), Hash01(5 * i + 2), Hash01(5 * i + 3)});
  const Texture texture(width, height, texels);
  constexpr int kGroups = 1000, kLanes = 16;
  std::vector<float> u(kGroups * kLanes), v(u.size()), lod(u.size()), grey(u.size());
  for (int k = 0; k < kGroups; ++k) {
    const bool scattered = k % 2 == 0;
    const float base_u = k % 4 == 1 ? 1.0f - 0.5f / width : 2.0f * Hash01(150000 + k) - 1.0f;
    const float base_v = k % 4 == 3 ? 1.0f - 0.5f / height : 2.0f * Hash01(151000 + k) - 1.0f;
    for (int i = 0; i < kLanes; ++i) {
      const int at = kLanes * k + i;
      if (scattered) {
        u[at] = 6.0f * Hash01(160000 + at) - 3.0f;
        v[at] = 6.0f * Hash01(170000 + at) - 3.0f;
        lod[at] = at % 97 == 5 ? static_cast<float>(at % 8) : 10.0f * Hash01(180000 + at) - 1.0f;
      } else {
        u[at] = base_u + static_cast<float>(i % 4) * 0.7f / width;
        v[at] = base_v + static_cast<float>(i / 4) * 0.7f / height;
        lod[at] = 2.0f * Hash01(190000 + k) - 0.5f + 0.01f * static_cast<float>(i);
      }
    }
  }
  texture.SampleGreyMany(u.data(), v.data(), lod.data(), static_cast<int>(u.size()), grey.data());
  for (std::size_t at = 0; at < u.size(); ++at) {
    ASSERT_EQ(grey[at], texture.SampleGrey(u[at], v[at], lod[at]))
        << "point " << at << " (AVX-512 build: " << Texture::HasSample16() << ")";
  }
}

TEST(Texture, WrapsManyRepeatsAndNegativeCoordinates) {
  const int size = 8;
  std::vector<Rgb> texels;
  for (int i = 0; i < size * size; ++i) texels.push_back({0.01f * i, 0.5f, 1.0f - 0.01f * i});
  const Texture texture(size, size, texels);
  for (int y = 0; y < size; ++y) {
    for (int x = 0; x < size; ++x) {
      const float u = (x + 0.5f) / size, v = (y + 0.5f) / size;
      const Rgb expected = Stored(texels[y * size + x]);
      // 4000 repeats leave float u with 2^-11 of resolution, i.e. 1/256 of a texel here; the
      // next row differs by under 0.09 (stored), so the blend moves by under 0.001.
      ExpectRgbNear(texture.Sample(u + 4000.0f, v - 4000.0f, 0.0f), expected, 0.001f);
      ExpectRgbNear(texture.Sample(u - 7.0f, v + 13.0f, 0.0f), expected, 1e-5f);
    }
  }
  // A hair below zero wraps to the last column's edge: the blend of the last and first column.
  const Rgb a = Stored(texels[size - 1]), b = Stored(texels[0]);
  ExpectRgbNear(texture.Sample(-1e-9f, 0.5f / size, 0.0f), {(a.r + b.r) / 2, (a.g + b.g) / 2, (a.b + b.b) / 2}, 1e-5f);
  // Not finite: texel (0, 0), never a crash.
  ExpectRgbEq(texture.Sample(std::nanf(""), 0.5f, 0.0f), Stored(texels[0]));
}

TEST(Texture, TrilinearBlendsTheTwoNearestLevels) {
  // 2 x 2 level 0 (checker) -> 1 x 1 level 1 (mean 0.5): lod 0.25 is 3/4 level 0, 1/4 level 1.
  const Rgb black{0, 0, 0}, white{1, 1, 1};
  const Texture texture(2, 2, {white, black, black, white});
  const float mean = Stored(0.5f);
  const float blend = 1.0f + (mean - 1.0f) * 0.25f;
  ExpectRgbEq(texture.Sample(0.25f, 0.25f, 0.25f), {blend, blend, blend});
  ExpectRgbEq(texture.Sample(0.25f, 0.25f, -3.0f), white);
  ExpectRgbEq(texture.Sample(0.25f, 0.25f, std::nanf("")), white);
}

TEST(Texture, NonPowerOfTwoKeepsMeanAndChainsToOneTexel) {
  std::vector<Rgb> texels(3 * 5, Rgb{0.4f, 0.4f, 0.4f});
  const Texture texture(3, 5, texels);
  EXPECT_EQ(texture.width_px(), 3);
  EXPECT_EQ(texture.height_px(), 5);
  EXPECT_EQ(texture.num_levels(), 4);  // 4x8 -> 2x4 -> 1x2 -> 1x1
  EXPECT_EQ(texture.level_width_px(1), 2);
  EXPECT_EQ(texture.level_height_px(1), 4);
  ExpectRgbNear(texture.Sample(0.5f, 0.5f, 100.0f), {0.4f, 0.4f, 0.4f}, Texture::QuantisationBound(0.4f));
}

}  // namespace
}  // namespace loopbench::sim
