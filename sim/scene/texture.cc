#include "sim/scene/texture.h"

#include <algorithm>
#include <cstdint>
#include <utility>

#include "slam/io/error.h"

namespace loopbench::sim {
namespace {

int Log2(int power_of_two) {
  int log = 0;
  while ((1 << log) < power_of_two) ++log;
  return log;
}

int NextPowerOfTwo(int n) {
  int p = 1;
  while (p < n) p *= 2;
  return p;
}

// Index modulo n that is non-negative for negative inputs (textures tile).
int Wrap(int i, int n) {
  const int m = i % n;
  return m < 0 ? m + n : m;
}

// The luminance of the channels clamped to [0, 1], as Encode() clamps each of them.
float ClampedLuminance(const Rgb& t) {
  auto clamp01 = [](float x) { return x > 0 ? (x < 1 ? x : 1.0f) : 0.0f; };  // NaN -> 0
  return Luminance({clamp01(t.r), clamp01(t.g), clamp01(t.b)});
}

Rgb Lerp(const Rgb& a, const Rgb& b, float t) {
  return {a.r + (b.r - a.r) * t, a.g + (b.g - a.g) * t, a.b + (b.b - a.b) * t};
}

// Bilinear with wrap-around on a texture of any size, for resampling a non-power-of-two image
// once at construction (the inline sampler needs power-of-two levels). u, v in [0, 1].
Rgb SampleAnySize(const std::vector<Rgb>& texels, int width, int height, float u, float v) {
  const float x = u * static_cast<float>(width) - 0.5f;
  const float y = v * static_cast<float>(height) - 0.5f;
  const float fx = std::floor(x), fy = std::floor(y);
  const float tx = x - fx, ty = y - fy;
  const int x0 = Wrap(static_cast<int>(fx), width), y0 = Wrap(static_cast<int>(fy), height);
  const int x1 = Wrap(x0 + 1, width), y1 = Wrap(y0 + 1, height);
  auto at = [&](int xi, int yi) -> const Rgb& { return texels[static_cast<size_t>(yi) * width + xi]; };
  return Lerp(Lerp(at(x0, y0), at(x1, y0), tx), Lerp(at(x0, y1), at(x1, y1), tx), ty);
}

}  // namespace

Texture::Texture(int width_px, int height_px, std::vector<Rgb> texels) : width_px_(width_px), height_px_(height_px) {
  LB_CHECK(width_px > 0 && height_px > 0, "texture size must be positive");
  LB_CHECK(texels.size() == static_cast<size_t>(width_px) * static_cast<size_t>(height_px),
           "texel count must be width * height");
  int width = NextPowerOfTwo(width_px), height = NextPowerOfTwo(height_px);
  std::vector<Rgb> fine = std::move(texels);
  if (width != width_px || height != height_px) {
    // Bilinear resampling with wrap keeps a tileable texture tileable at the new size.
    std::vector<Rgb> resized(static_cast<size_t>(width) * height);
    for (int y = 0; y < height; ++y) {
      for (int x = 0; x < width; ++x) {
        resized[static_cast<size_t>(y) * width + x] =
            SampleAnySize(fine, width_px, height_px, (x + 0.5f) / static_cast<float>(width),
                          (y + 0.5f) / static_cast<float>(height));
      }
    }
    fine = std::move(resized);
  }
  // The whole chain, plus room to align the first row; reserved up front so that the buffer
  // (and so its alignment) never moves.
  constexpr std::size_t kTexelsPerLine = 64 / sizeof(std::uint32_t);
  std::size_t chain = 0;
  for (int w = width, h = height;; w = std::max(1, w / 2), h = std::max(1, h / 2)) {
    chain += static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
    if (w == 1 && h == 1) break;
  }
  texels_.reserve(chain + kTexelsPerLine);
  texels_.resize(kTexelsPerLine);  // padding in front of base_
  const auto address = reinterpret_cast<std::uintptr_t>(texels_.data());
  base_ = ((64 - address % 64) % 64) / sizeof(std::uint32_t);  // reserve() fixed the buffer
  texels_.resize(base_);
  auto append_level = [this](int w, int h, const std::vector<Rgb>& level_texels) {
    Level level;
    level.width = w;
    level.height = h;
    level.width_shift = Log2(w);
    level.mask_x = static_cast<std::uint32_t>(w - 1);
    level.mask_y = static_cast<std::uint32_t>(h - 1);
    level.width_f = static_cast<float>(w);
    level.height_f = static_cast<float>(h);
    level.offset = texels_.size() - base_;
    for (const Rgb& t : level_texels) {
      texels_.push_back(static_cast<std::uint32_t>(Encode(t.r)) | static_cast<std::uint32_t>(Encode(t.g)) << 8 |
                        static_cast<std::uint32_t>(Encode(t.b)) << 16);
    }
    level.grey_offset = grey_pairs_.size();
    level.grey_stride = 2 * (w + 1);
    std::vector<std::uint8_t> grey(level_texels.size());
    for (std::size_t k = 0; k < grey.size(); ++k) grey[k] = Encode(ClampedLuminance(level_texels[k]));
    for (int y = 0; y < h; ++y) {
      const std::uint8_t* row0 = grey.data() + static_cast<std::size_t>(y) * w;
      const std::uint8_t* row1 = grey.data() + static_cast<std::size_t>((y + 1) % h) * w;
      for (int x = 0; x <= w; ++x) {
        grey_pairs_.push_back(row0[x % w]);
        grey_pairs_.push_back(row1[x % w]);
      }
    }
    levels_.push_back(level);
  };
  auto fill_table = [this] {
    table_.complete = levels_.size() <= kMaxTableLevels && texels_.size() - base_ <= 0x7FFFFFFFu &&
                      grey_pairs_.size() <= 0x7FFFFFFFu;
    if (!table_.complete) return;
    for (std::size_t k = 0; k < levels_.size(); ++k) {
      const Level& level = levels_[k];
      table_.width_f[k] = level.width_f;
      table_.height_f[k] = level.height_f;
      table_.mask_x[k] = static_cast<std::int32_t>(level.mask_x);
      table_.mask_y[k] = static_cast<std::int32_t>(level.mask_y);
      table_.width_shift[k] = level.width_shift;
      table_.offset[k] = static_cast<std::int32_t>(level.offset);
      table_.grey_offset[k] = static_cast<std::int32_t>(level.grey_offset);
      table_.grey_stride[k] = level.grey_stride;
    }
  };
  // 2^30 / the largest level side: u * width stays within int on every level (see Reduce).
  max_repeats_ = 1073741824.0f / static_cast<float>(std::max(width, height));
  append_level(width, height, fine);
  while (width > 1 || height > 1) {
    const int coarse_width = std::max(1, width / 2), coarse_height = std::max(1, height / 2);
    std::vector<Rgb> coarse(static_cast<size_t>(coarse_width) * coarse_height);
    // A dimension already at 1 is averaged over one texel, the other over two.
    const int sx = width > 1 ? 2 : 1, sy = height > 1 ? 2 : 1;
    const float weight = 1.0f / static_cast<float>(sx * sy);
    for (int y = 0; y < coarse_height; ++y) {
      for (int x = 0; x < coarse_width; ++x) {
        Rgb sum;
        for (int dy = 0; dy < sy; ++dy) {
          for (int dx = 0; dx < sx; ++dx) {
            const Rgb& t = fine[static_cast<size_t>(y * sy + dy) * width + (x * sx + dx)];
            sum.r += t.r;
            sum.g += t.g;
            sum.b += t.b;
          }
        }
        coarse[static_cast<size_t>(y) * coarse_width + x] = {sum.r * weight, sum.g * weight, sum.b * weight};
      }
    }
    append_level(coarse_width, coarse_height, coarse);
    fine = std::move(coarse);
    width = coarse_width;
    height = coarse_height;
  }
  fill_table();
}

bool Texture::HasSample8() {
#if defined(__AVX2__)
  return true;
#else
  return false;
#endif
}

bool Texture::HasSample16() {
#if defined(__AVX512F__) && defined(__AVX512BW__) && defined(__AVX512DQ__) && defined(__AVX512VL__)
  return true;
#else
  return false;
#endif
}

void Texture::SampleMany(const float* u, const float* v, const float* lod, int n, float* r, float* g, float* b) const {
  int k = 0;
#if defined(__AVX512F__) && defined(__AVX512BW__) && defined(__AVX512DQ__) && defined(__AVX512VL__)
  for (; k + 16 <= n; k += 16) {
    __m512 r16, g16, b16;
    Sample16(_mm512_loadu_ps(u + k), _mm512_loadu_ps(v + k), _mm512_loadu_ps(lod + k), &r16, &g16, &b16);
    _mm512_storeu_ps(r + k, r16);
    _mm512_storeu_ps(g + k, g16);
    _mm512_storeu_ps(b + k, b16);
  }
#endif
#if defined(__AVX2__)
  for (; k + 8 <= n; k += 8) {
    __m256 r8, g8, b8;
    if (!Sample8(_mm256_loadu_ps(u + k), _mm256_loadu_ps(v + k), _mm256_loadu_ps(lod + k), &r8, &g8, &b8)) {
      Sample4(u + k, v + k, lod + k, r + k, g + k, b + k);
      Sample4(u + k + 4, v + k + 4, lod + k + 4, r + k + 4, g + k + 4, b + k + 4);
      continue;
    }
    _mm256_storeu_ps(r + k, r8);
    _mm256_storeu_ps(g + k, g8);
    _mm256_storeu_ps(b + k, b8);
  }
#endif
  for (; k + 4 <= n; k += 4) Sample4(u + k, v + k, lod + k, r + k, g + k, b + k);
  for (; k < n; ++k) {
    const Rgb texel = Sample(u[k], v[k], lod[k]);
    r[k] = texel.r;
    g[k] = texel.g;
    b[k] = texel.b;
  }
}

void Texture::SampleGreyMany(const float* u, const float* v, const float* lod, int n, float* grey) const {
  int k = 0;
#if defined(__AVX512F__) && defined(__AVX512BW__) && defined(__AVX512DQ__) && defined(__AVX512VL__)
  for (; k + 16 <= n; k += 16) {
    _mm512_storeu_ps(grey + k, SampleGrey16(_mm512_loadu_ps(u + k), _mm512_loadu_ps(v + k), _mm512_loadu_ps(lod + k)));
  }
#endif
#if defined(__AVX2__)
  for (; k + 8 <= n; k += 8) {
    __m256 grey8;
    if (!SampleGrey8(_mm256_loadu_ps(u + k), _mm256_loadu_ps(v + k), _mm256_loadu_ps(lod + k), &grey8)) {
      for (int i = k; i < k + 8; ++i) grey[i] = SampleGrey(u[i], v[i], lod[i]);
      continue;
    }
    _mm256_storeu_ps(grey + k, grey8);
  }
#endif
  for (; k < n; ++k) grey[k] = SampleGrey(u[k], v[k], lod[k]);
}

Rgb Texture::Texel(int level_index, int x, int y) const {
  LB_CHECK(level_index >= 0 && level_index < num_levels(), "mip level out of range");
  const Level& level = levels_[static_cast<std::size_t>(level_index)];
  LB_CHECK(x >= 0 && x < level.width && y >= 0 && y < level.height, "texel out of range");
  return ToRgb(DecodeTexel(texels_[base_ + level.offset + (static_cast<std::size_t>(y) << level.width_shift) +
                                   static_cast<std::size_t>(x)]));
}

}  // namespace loopbench::sim
