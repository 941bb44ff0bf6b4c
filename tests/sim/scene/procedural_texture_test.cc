#include "sim/scene/procedural_texture.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "slam/io/error.h"

namespace loopbench::sim {
namespace {

const char* const kFamilies[] = {"noise", "wood", "carpet", "bricks", "plaster", "tiles", "poster", "book_spines"};

ProceduralTextureOptions Options(const std::string& type, std::uint64_t seed) {
  ProceduralTextureOptions o;
  o.type = type;
  o.seed = seed;
  o.size_px = 64;
  o.stains = 0.5;
  return o;
}

bool BitIdentical(const std::vector<Rgb>& a, const std::vector<Rgb>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(Rgb)) == 0;
}

// Mean absolute difference of horizontally neighbouring texels: a crude "how much texture".
double MeanGradient(const std::vector<Rgb>& texels, int n) {
  double sum = 0;
  for (int y = 0; y < n; ++y) {
    for (int x = 0; x < n; ++x) {
      const Rgb& a = texels[y * n + x];
      const Rgb& b = texels[y * n + (x + 1) % n];
      sum += std::fabs(a.g - b.g);
    }
  }
  return sum / (n * n);
}

TEST(ProceduralTexture, SameSeedIsBitIdenticalDifferentSeedDiffers) {
  for (const char* family : kFamilies) {
    SCOPED_TRACE(family);
    const auto a = GenerateProceduralTexels(Options(family, 5));
    const auto b = GenerateProceduralTexels(Options(family, 5));
    const auto c = GenerateProceduralTexels(Options(family, 6));
    ASSERT_EQ(a.size(), 64u * 64u);
    EXPECT_TRUE(BitIdentical(a, b));
    EXPECT_FALSE(BitIdentical(a, c));
    for (const Rgb& t : a) {
      ASSERT_TRUE(t.r >= 0 && t.r <= 1 && t.g >= 0 && t.g <= 1 && t.b >= 0 && t.b <= 1);
    }
  }
}

TEST(ProceduralTexture, TilesWithoutASeam) {
  // The jump across the wrap-around edge is no larger than typical jumps inside the texture.
  for (const char* family : {"noise", "plaster", "carpet", "wood"}) {
    SCOPED_TRACE(family);
    const int n = 64;
    const auto t = GenerateProceduralTexels(Options(family, 9));
    double seam = 0, inside = 0;
    for (int y = 0; y < n; ++y) {
      seam += std::fabs(t[y * n + n - 1].g - t[y * n].g);
      inside += std::fabs(t[y * n + n / 2 - 1].g - t[y * n + n / 2].g);
    }
    EXPECT_LT(seam, 3.0 * inside + 0.05 * n);
  }
}

TEST(ProceduralTexture, PlasterIsNearlyBlankPostersAndBooksAreBusy) {
  const int n = 128;
  auto gradient = [&](const char* family) {
    ProceduralTextureOptions o = Options(family, 3);
    o.size_px = n;
    o.stains = 0;
    return MeanGradient(GenerateProceduralTexels(o), n);
  };
  const double plaster = gradient("plaster");
  EXPECT_LT(plaster, 0.01);
  EXPECT_GT(gradient("poster"), 5 * plaster);
  EXPECT_GT(gradient("book_spines"), 5 * plaster);
  EXPECT_GT(gradient("bricks"), 5 * plaster);
}

TEST(ProceduralTexture, SolidIsOneTexel) {
  ProceduralTextureOptions o = Options("solid", 0);
  o.color = {0.1f, 0.2f, 0.3f};
  const auto texture = MakeProceduralTexture(o);
  EXPECT_EQ(texture->width_px(), 1);
  // Stored as the 8-bit code of sqrt(0.2): 114, i.e. 114^2 / 255^2.
  EXPECT_EQ(texture->Sample(0.7f, 0.1f, 0).g, Texture::Decode(114));
  EXPECT_NEAR(texture->Sample(0.7f, 0.1f, 0).g, 0.2f, Texture::QuantisationBound(0.2f));
}

TEST(ProceduralTexture, JsonAcceptsOnlyTheFamilysKeys) {
  const auto ok = ReadProceduralTextureOptions(
      nlohmann::json::parse(R"({"type": "bricks", "seed": 2, "rows": 6, "color": [0.5, 0.2, 0.1]})"), "m.procedural", "f.json");
  EXPECT_EQ(ok.rows, 6);
  EXPECT_EQ(ok.seed, 2u);
  EXPECT_FLOAT_EQ(ok.color.r, 0.5f);
  EXPECT_THROW(ReadProceduralTextureOptions(nlohmann::json::parse(R"({"type": "bricks", "tiles": 3})"), "m", "f.json"), InputError);
  EXPECT_THROW(ReadProceduralTextureOptions(nlohmann::json::parse(R"({"type": "poster", "size_px": 3})"), "m", "f.json"), InputError);
  EXPECT_THROW(ReadProceduralTextureOptions(nlohmann::json::parse(R"({"type": "noise", "color": [2, 0, 0]})"), "m", "f.json"), InputError);
  EXPECT_THROW(ReadProceduralTextureOptions(nlohmann::json::parse(R"({"seed": 1})"), "m", "f.json"), InputError);
}

}  // namespace
}  // namespace loopbench::sim
