// Mip-mapped RGB textures in linear [0, 1] units, tiled (wrap-around) in both directions.
//
// Storage: 4 bytes per texel, each channel the 8-bit code of sqrt(linear value) ("gamma 2";
// its steps are at most 1.4 times sRGB's, around linear 0.005, and finer than sRGB's below
// 0.002 and above 0.2), row-major: a quarter of the memory of float texels (4 times as many
// texels per cache line), and decoding is a square, one SIMD multiply for all channels. The mip
// chain is filtered in float from the float input and each level encoded on its own, so the
// only loss is one rounding per texel: |decoded - linear| <= QuantisationBound(linear).
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <vector>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif
#if defined(__AVX2__)
#include <immintrin.h>
#endif

namespace loopbench::sim {

struct Rgb {
  float r = 0, g = 0, b = 0;
};

// Luminance of linear RGB with Rec. 709 weights, the sensor model's grey.
inline float Luminance(const Rgb& c) { return 0.2126f * c.r + 0.7152f * c.g + 0.0722f * c.b; }

class Texture {
 public:
  // `texels` row-major, width_px * height_px entries, linear (not sRGB) values; channels are
  // clamped to [0, 1] (an albedo above 1 is not physical).
  // Builds the full mip chain by 2x2 box filtering down to 1x1 (non-power-of-two sizes are
  // resampled bilinearly to the next power of two first so that every level halves exactly).
  Texture(int width_px, int height_px, std::vector<Rgb> texels);

  // The stored code of a linear value in [0, 1] and the value a code decodes to.
  static std::uint8_t Encode(float linear) {
    const float clamped = linear > 0 ? (linear < 1 ? linear : 1.0f) : 0.0f;  // NaN -> 0
    return static_cast<std::uint8_t>(std::lround(std::sqrt(clamped) * 255.0f));
  }
  static float Decode(std::uint8_t code) {
    const float q = static_cast<float>(code);
    return q * q * kDecodeScale;
  }
  // Largest |Decode(Encode(x)) - x| for x in [0, 1]: half a code step of sqrt(x), times
  // sqrt(x) + sqrt(decoded) <= 2 sqrt(x) + 1 / 510 (plus float round-off).
  static float QuantisationBound(float linear) {
    const float s = std::sqrt(linear > 0 ? linear : 0.0f);
    return (1.0f / 510.0f) * (2.0f * s + 1.0f / 510.0f) + 1e-6f;
  }

  // Trilinear sample: bilinear within mip level floor(lod) and floor(lod)+1, blended.
  // (u, v) in texture repeats: u = 1 is one texture width; v grows downwards in the image.
  // lod = log2(texels covered by one pixel footprint at level 0); lod <= 0 is plain bilinear.
  // Inline: the renderer calls it once per sample, and it is a few dozen instructions.
  Rgb Sample(float u, float v, float lod) const {
    if (!std::isfinite(u) || !std::isfinite(v)) return ToRgb(DecodeTexel(texels_[base_]));
    Reduce(&u, &v);
    const int last = static_cast<int>(levels_.size()) - 1;
    Vec4 texel;
    if (!(lod > 0)) {  // also catches NaN lod
      texel = SampleLevel(levels_[0], u, v);
    } else if (lod >= static_cast<float>(last)) {
      texel = SampleLevel(levels_[last], u, v);
    } else {
      const int level = static_cast<int>(lod);  // lod > 0: truncation is floor
      const float t = lod - static_cast<float>(level);
      texel = Lerp(SampleLevel(levels_[level], u, v), SampleLevel(levels_[level + 1], u, v), t);
    }
    return ToRgb(texel);
  }

  // The luminance 0.2126 R + 0.7152 G + 0.0722 B of Sample(u, v, lod), for grey rendering: the
  // same trilinear filter on a grey copy of the chain (the luminance of each level's clamped
  // channels, encoded like them), so it differs from the luminance of Sample() by one rounding
  // of the grey code (QuantisationBound of the luminance) and not by the colour codes' rounding.
  // Its texels are stored in pairs of rows (see grey_pairs_), so that one 4-byte load holds the
  // whole bilinear footprint of a sample on a level: a quarter of the colour path's loads.
  float SampleGrey(float u, float v, float lod) const {
    if (!std::isfinite(u) || !std::isfinite(v)) return Decode(grey_pairs_[0]);  // texel (0, 0), like Sample()
    Reduce(&u, &v);
    const int last = static_cast<int>(levels_.size()) - 1;
    if (!(lod > 0)) return SampleGreyLevel(levels_[0], u, v);  // also catches NaN lod
    if (lod >= static_cast<float>(last)) return SampleGreyLevel(levels_[last], u, v);
    const int level = static_cast<int>(lod);  // lod > 0: truncation is floor
    const float t = lod - static_cast<float>(level);
    const float fine = SampleGreyLevel(levels_[level], u, v);
    const float coarse = SampleGreyLevel(levels_[level + 1], u, v);
    return fine + (coarse - fine) * t;
  }

  // Sample() at four points of this texture, into r, g, b (4 each): with SIMD across the points
  // when they read the same mip levels (the usual case for neighbouring pixels), else one by
  // one. Either way every lane gets exactly the bits Sample() returns.
  void Sample4(const float* u, const float* v, const float* lod, float* r, float* g, float* b) const {
#if defined(__SSE2__)
    if (Sample4Simd(u, v, lod, r, g, b)) return;
#endif
    for (int k = 0; k < 4; ++k) {
      const Rgb texel = Sample(u[k], v[k], lod[k]);
      r[k] = texel.r;
      g[k] = texel.g;
      b[k] = texel.b;
    }
  }

#if defined(__AVX2__)
  // Sample() at eight points given as vectors, when all eight read the same mip levels and
  // need no Reduce(): writes r, g, b and returns true, with exactly the bits of Sample() in
  // every lane (the same operations in the same order); else returns false and writes nothing.
  // Only in AVX2 builds (the renderer's SoA shading).
  bool Sample8(__m256 u, __m256 v, __m256 lod, __m256* r, __m256* g, __m256* b) const {
    int level;
    if (!CommonLevel8(u, v, lod, &level)) return false;
    const int last = static_cast<int>(levels_.size()) - 1;
    Vec8x3 out;
    if (level < 0 || level == last) {
      out = SampleLevel8(levels_[level < 0 ? 0 : last], u, v);
    } else {
      const __m256 t = _mm256_sub_ps(lod, _mm256_set1_ps(static_cast<float>(level)));
      const Vec8x3 fine = SampleLevel8(levels_[level], u, v);
      const Vec8x3 coarse = SampleLevel8(levels_[level + 1], u, v);
      for (int c = 0; c < 3; ++c) out.c[c] = Lerp8(fine.c[c], coarse.c[c], t);
    }
    *r = out.c[0];
    *g = out.c[1];
    *b = out.c[2];
    return true;
  }

  // SampleGrey() at eight points when all eight read the same mip levels and need no Reduce()
  // (as Sample8()): writes grey with exactly the bits of SampleGrey() and returns true, else
  // returns false and writes nothing.
  bool SampleGrey8(__m256 u, __m256 v, __m256 lod, __m256* grey) const {
    int level;
    if (!CommonLevel8(u, v, lod, &level)) return false;
    const int last = static_cast<int>(levels_.size()) - 1;
    if (level < 0 || level == last) {
      *grey = SampleGreyLevel8(levels_[level < 0 ? 0 : last], u, v);
    } else {
      const __m256 t = _mm256_sub_ps(lod, _mm256_set1_ps(static_cast<float>(level)));
      const __m256 fine = SampleGreyLevel8(levels_[level], u, v);
      *grey = Lerp8(fine, SampleGreyLevel8(levels_[level + 1], u, v), t);
    }
    return true;
  }
#endif

#if defined(__AVX512F__) && defined(__AVX512BW__) && defined(__AVX512DQ__) && defined(__AVX512VL__)
  // Sample() at sixteen points given as vectors, each on its own mip levels: exactly the bits
  // of Sample() in every lane (the same operations in the same order; the rare lane that needs
  // Reduce() or is not finite goes through Sample() itself). Only in AVX-512 builds (the
  // renderer's 16-lane shading of a whole Embree packet).
  void Sample16(__m512 u, __m512 v, __m512 lod, __m512* r, __m512* g, __m512* b) const {
    const __m512 limit = _mm512_set1_ps(max_repeats_);
    // Within max_repeats_ also means finite (NaN and inf fail the ordered comparison).
    const __mmask16 inside = _mm512_cmp_ps_mask(_mm512_abs_ps(u), limit, _CMP_LT_OQ) &
                             _mm512_cmp_ps_mask(_mm512_abs_ps(v), limit, _CMP_LT_OQ);
    if (inside != 0xFFFF || !table_.complete) {
      Sample16Slow(u, v, lod, r, g, b);
      return;
    }
    const int last = static_cast<int>(levels_.size()) - 1;
    // Per lane as in Sample(): level 0 alone (lod <= 0 or NaN), the last alone, or floor(lod)
    // and the next one blended by the fraction.
    const __mmask16 positive = _mm512_cmp_ps_mask(lod, _mm512_setzero_ps(), _CMP_GT_OQ);
    const __mmask16 at_last = _mm512_cmp_ps_mask(lod, _mm512_set1_ps(static_cast<float>(last)), _CMP_GE_OQ);
    const __mmask16 blended = positive & static_cast<__mmask16>(~at_last);
    const __m512i last_i = _mm512_set1_epi32(last);
    __m512i fine = _mm512_maskz_mov_epi32(positive, last_i);  // 0 or last where not blended
    fine = _mm512_mask_cvttps_epi32(fine, blended, lod);       // lod > 0: truncation is floor
    const __m512 t = _mm512_sub_ps(lod, _mm512_cvtepi32_ps(fine));
    const Vec16x3 a = SampleLevel16(fine, u, v);
    if (blended == 0) {
      *r = a.c[0];
      *g = a.c[1];
      *b = a.c[2];
      return;
    }
    const __m512i coarse = _mm512_min_epi32(_mm512_add_epi32(fine, _mm512_set1_epi32(1)), last_i);
    const Vec16x3 c = SampleLevel16(coarse, u, v);
    *r = _mm512_mask_blend_ps(blended, a.c[0], Lerp16(a.c[0], c.c[0], t));
    *g = _mm512_mask_blend_ps(blended, a.c[1], Lerp16(a.c[1], c.c[1], t));
    *b = _mm512_mask_blend_ps(blended, a.c[2], Lerp16(a.c[2], c.c[2], t));
  }

  // SampleGrey() at sixteen points, each on its own mip levels: exactly the bits of SampleGrey()
  // in every lane (the lanes needing Reduce() or not finite go through SampleGrey() itself).
  __m512 SampleGrey16(__m512 u, __m512 v, __m512 lod) const {
    const __m512 limit = _mm512_set1_ps(max_repeats_);
    const __mmask16 inside = _mm512_cmp_ps_mask(_mm512_abs_ps(u), limit, _CMP_LT_OQ) &
                             _mm512_cmp_ps_mask(_mm512_abs_ps(v), limit, _CMP_LT_OQ);
    if (inside != 0xFFFF || !table_.complete) return SampleGrey16Slow(u, v, lod);
    const int last = static_cast<int>(levels_.size()) - 1;
    const __mmask16 positive = _mm512_cmp_ps_mask(lod, _mm512_setzero_ps(), _CMP_GT_OQ);
    const __mmask16 at_last = _mm512_cmp_ps_mask(lod, _mm512_set1_ps(static_cast<float>(last)), _CMP_GE_OQ);
    const __mmask16 blended = positive & static_cast<__mmask16>(~at_last);
    const __m512i last_i = _mm512_set1_epi32(last);
    __m512i fine = _mm512_maskz_mov_epi32(positive, last_i);  // 0 or last where not blended
    fine = _mm512_mask_cvttps_epi32(fine, blended, lod);       // lod > 0: truncation is floor
    const __m512 t = _mm512_sub_ps(lod, _mm512_cvtepi32_ps(fine));
    const __m512i coarse = _mm512_min_epi32(_mm512_add_epi32(fine, _mm512_set1_epi32(1)), last_i);
    // Both levels' loads are issued before either is used, so that their latencies overlap.
    const GreyFootprint16 at_fine = GreyFootprint(fine, u, v), at_coarse = GreyFootprint(coarse, u, v);
    const __m512i words_fine = _mm512_i32gather_epi32(at_fine.byte_index, grey_pairs_.data(), 1);
    const __m512i words_coarse =
        _mm512_mask_i32gather_epi32(_mm512_setzero_si512(), blended, at_coarse.byte_index, grey_pairs_.data(), 1);
    const __m512 a = BilinearFromWords(words_fine, at_fine);
    if (blended == 0) return a;
    return _mm512_mask_blend_ps(blended, a, Lerp16(a, BilinearFromWords(words_coarse, at_coarse), t));
  }
#endif

  // Starts loading the texels Sample(u, v, lod) will read (both levels) without waiting for
  // them: a caller that prefetches a whole packet first keeps many cache misses in flight
  // instead of one after the other. No effect on results.
  void Prefetch(float u, float v, float lod) const {
    if (!std::isfinite(u) || !std::isfinite(v)) return;
    Reduce(&u, &v);
    const int last = static_cast<int>(levels_.size()) - 1;
    const int level = !(lod > 0) ? 0 : (lod >= static_cast<float>(last) ? last : static_cast<int>(lod));
    PrefetchLevel(levels_[level], u, v);
    if (level < last && lod > 0) PrefetchLevel(levels_[level + 1], u, v);
  }

  // Sample() at n points into r, g, b (n each) through the widest SIMD paths of this build
  // (Sample16() in AVX-512 builds, then Sample8() in AVX2 builds, Sample4(), one at a time for
  // the rest), so that tests compiled without them can check those paths against Sample() bit
  // for bit.
  void SampleMany(const float* u, const float* v, const float* lod, int n, float* r, float* g, float* b) const;
  // SampleGrey() at n points into grey (n values), through SampleGrey16() in AVX-512 builds and
  // SampleGrey8() in AVX2 builds (tests check them against SampleGrey() bit for bit).
  void SampleGreyMany(const float* u, const float* v, const float* lod, int n, float* grey) const;
  // True if this build has Sample8() (the sim targets were compiled with AVX2).
  static bool HasSample8();
  // True if this build has Sample16() (the sim targets were compiled with AVX-512).
  static bool HasSample16();

  // The decoded texel (x, y) of mip level `level` (for tests and statistics).
  Rgb Texel(int level, int x, int y) const;

  int width_px() const { return width_px_; }
  int height_px() const { return height_px_; }
  int num_levels() const { return static_cast<int>(levels_.size()); }
  int level_width_px(int level) const { return levels_[static_cast<std::size_t>(level)].width; }
  int level_height_px(int level) const { return levels_[static_cast<std::size_t>(level)].height; }

 private:
  static constexpr float kDecodeScale = 1.0f / 65025.0f;  // 1 / 255^2

#if defined(__SSE2__)
  using Vec4 = __m128;
  static Vec4 DecodeTexel(std::uint32_t texel) {
    const __m128i zero = _mm_setzero_si128();
    const __m128i bytes = _mm_cvtsi32_si128(static_cast<int>(texel));
    const __m128 q = _mm_cvtepi32_ps(_mm_unpacklo_epi16(_mm_unpacklo_epi8(bytes, zero), zero));
    return _mm_mul_ps(_mm_mul_ps(q, q), _mm_set1_ps(kDecodeScale));
  }
  static Vec4 Lerp(Vec4 a, Vec4 b, float t) { return _mm_add_ps(a, _mm_mul_ps(_mm_sub_ps(b, a), _mm_set1_ps(t))); }
  static Rgb ToRgb(Vec4 v) {
    alignas(16) float out[4];
    _mm_store_ps(out, v);
    return {out[0], out[1], out[2]};
  }
#else
  // The same arithmetic lane by lane, so results match the SIMD path bit for bit.
  struct Vec4 {
    float c[4];
  };
  static Vec4 DecodeTexel(std::uint32_t texel) {
    Vec4 out;
    for (int k = 0; k < 4; ++k) {
      const float q = static_cast<float>((texel >> (8 * k)) & 0xFFu);
      out.c[k] = q * q * kDecodeScale;
    }
    return out;
  }
  static Vec4 Lerp(const Vec4& a, const Vec4& b, float t) {
    Vec4 out;
    for (int k = 0; k < 4; ++k) out.c[k] = a.c[k] + (b.c[k] - a.c[k]) * t;
    return out;
  }
  static Rgb ToRgb(const Vec4& v) { return {v.c[0], v.c[1], v.c[2]}; }
#endif

  struct Level {
    int width = 0, height = 0;             // powers of two
    int width_shift = 0;                   // log2(width)
    std::uint32_t mask_x = 0, mask_y = 0;  // width - 1, height - 1
    float width_f = 0, height_f = 0;
    std::size_t offset = 0;  // of the level's texel (0, 0) in texels_, from base_; row-major
    std::size_t grey_offset = 0;  // of the level's first byte in grey_pairs_
    int grey_stride = 0;          // bytes from one row's pairs to the next's: 2 (width + 1)
  };

  // Bilinear within one level. Every level is a power of two, so wrapping is a mask on the
  // integer texel coordinate (two's complement: also right for negative coordinates). Sample()
  // has reduced u, v to a range where u * width stays far inside int.
  Vec4 SampleLevel(const Level& level, float u, float v) const {
    // Texel centres sit at (i + 0.5) / width, so a sample there returns texel i exactly.
    const float x = u * level.width_f - 0.5f;
    const float y = v * level.height_f - 0.5f;
    const int ix = FloorToInt(x), iy = FloorToInt(y);
    const float tx = x - static_cast<float>(ix), ty = y - static_cast<float>(iy);
    const std::uint32_t x0 = static_cast<std::uint32_t>(ix) & level.mask_x;
    const std::uint32_t y0 = static_cast<std::uint32_t>(iy) & level.mask_y;
    const std::uint32_t x1 = (x0 + 1) & level.mask_x, y1 = (y0 + 1) & level.mask_y;
    const std::uint32_t* texels = texels_.data() + base_ + level.offset;
    const std::uint32_t* row0 = texels + (static_cast<std::size_t>(y0) << level.width_shift);
    const std::uint32_t* row1 = texels + (static_cast<std::size_t>(y1) << level.width_shift);
    const Vec4 top = Lerp(DecodeTexel(row0[x0]), DecodeTexel(row0[x1]), tx);
    const Vec4 bottom = Lerp(DecodeTexel(row1[x0]), DecodeTexel(row1[x1]), tx);
    return Lerp(top, bottom, ty);
  }

  // SampleLevel() on the grey pairs: texel (x, y) is byte 2 x of row y's pairs and (x, y + 1)
  // the byte after it, so the four bytes from 2 x0 hold (x0, y0), (x0, y1), (x1, y0), (x1, y1).
  float SampleGreyLevel(const Level& level, float u, float v) const {
    const float x = u * level.width_f - 0.5f;
    const float y = v * level.height_f - 0.5f;
    const int ix = FloorToInt(x), iy = FloorToInt(y);
    const float tx = x - static_cast<float>(ix), ty = y - static_cast<float>(iy);
    const std::uint32_t x0 = static_cast<std::uint32_t>(ix) & level.mask_x;
    const std::uint32_t y0 = static_cast<std::uint32_t>(iy) & level.mask_y;
    const std::uint8_t* p = grey_pairs_.data() + level.grey_offset +
                            static_cast<std::size_t>(y0) * static_cast<std::size_t>(level.grey_stride) + 2 * x0;
    const float a = Decode(p[0]), c = Decode(p[1]), b = Decode(p[2]), d = Decode(p[3]);
    const float top = a + (b - a) * tx;
    const float bottom = c + (d - c) * tx;
    return top + (bottom - top) * ty;
  }

  void PrefetchLevel(const Level& level, float u, float v) const {
    const std::uint32_t x0 = static_cast<std::uint32_t>(FloorToInt(u * level.width_f - 0.5f)) & level.mask_x;
    const std::uint32_t y0 = static_cast<std::uint32_t>(FloorToInt(v * level.height_f - 0.5f)) & level.mask_y;
    const std::uint32_t* texels = texels_.data() + base_ + level.offset + x0;
    __builtin_prefetch(texels + (static_cast<std::size_t>(y0) << level.width_shift));
    __builtin_prefetch(texels + (static_cast<std::size_t>((y0 + 1) & level.mask_y) << level.width_shift));
  }

#if defined(__SSE2__)
  // Sample4() when all four points take the same branch of Sample() on the same levels and need
  // no Reduce(); false (nothing written) otherwise. Lane by lane the same operations in the same
  // order as Sample() and SampleLevel().
  bool Sample4Simd(const float* u, const float* v, const float* lod, float* r, float* g, float* b) const {
    const int last = static_cast<int>(levels_.size()) - 1;
    int level[4];
    for (int k = 0; k < 4; ++k) {
      // Within max_repeats_ also means finite (NaN and inf fail the comparison).
      if (!(std::abs(u[k]) < max_repeats_) || !(std::abs(v[k]) < max_repeats_)) return false;
      // -1: level 0 alone (lod <= 0 or NaN), last: the last alone, else floor(lod) and the next.
      level[k] = !(lod[k] > 0) ? -1 : (lod[k] >= static_cast<float>(last) ? last : static_cast<int>(lod[k]));
    }
    if (level[1] != level[0] || level[2] != level[0] || level[3] != level[0]) return false;
    const __m128 u4 = _mm_loadu_ps(u), v4 = _mm_loadu_ps(v);
    Vec4x3 out;
    if (level[0] < 0 || level[0] == last) {
      out = SampleLevel4(levels_[level[0] < 0 ? 0 : last], u4, v4);
    } else {
      const __m128 t = _mm_sub_ps(_mm_loadu_ps(lod), _mm_set1_ps(static_cast<float>(level[0])));
      const Vec4x3 fine = SampleLevel4(levels_[level[0]], u4, v4);
      const Vec4x3 coarse = SampleLevel4(levels_[level[0] + 1], u4, v4);
      for (int c = 0; c < 3; ++c) out.c[c] = Lerp4(fine.c[c], coarse.c[c], t);
    }
    _mm_storeu_ps(r, out.c[0]);
    _mm_storeu_ps(g, out.c[1]);
    _mm_storeu_ps(b, out.c[2]);
    return true;
  }

  struct Vec4x3 {
    __m128 c[3];  // r, g, b of four points
  };
  static __m128 Lerp4(__m128 a, __m128 b, __m128 t) { return _mm_add_ps(a, _mm_mul_ps(_mm_sub_ps(b, a), t)); }
  // FloorToInt on four lanes.
  static __m128i Floor4(__m128 x) {
    const __m128i truncated = _mm_cvttps_epi32(x);
    // The comparison is all ones (-1) where x < truncated: adding it subtracts 1.
    return _mm_add_epi32(truncated, _mm_castps_si128(_mm_cmplt_ps(x, _mm_cvtepi32_ps(truncated))));
  }
  // Four texels by index, decoded channel by channel.
  Vec4x3 Fetch4(const std::uint32_t* texels, __m128i index) const {
    alignas(16) std::uint32_t i[4];
    _mm_store_si128(reinterpret_cast<__m128i*>(i), index);
    const __m128i t = _mm_set_epi32(static_cast<int>(texels[i[3]]), static_cast<int>(texels[i[2]]),
                                    static_cast<int>(texels[i[1]]), static_cast<int>(texels[i[0]]));
    const __m128i byte = _mm_set1_epi32(0xFF);
    const __m128 scale = _mm_set1_ps(kDecodeScale);
    Vec4x3 out;
    for (int c = 0; c < 3; ++c) {
      const __m128 q = _mm_cvtepi32_ps(_mm_and_si128(_mm_srli_epi32(t, 8 * c), byte));
      out.c[c] = _mm_mul_ps(_mm_mul_ps(q, q), scale);
    }
    return out;
  }
  Vec4x3 SampleLevel4(const Level& level, __m128 u, __m128 v) const {
    const __m128 half = _mm_set1_ps(0.5f);
    const __m128 x = _mm_sub_ps(_mm_mul_ps(u, _mm_set1_ps(level.width_f)), half);
    const __m128 y = _mm_sub_ps(_mm_mul_ps(v, _mm_set1_ps(level.height_f)), half);
    const __m128i ix = Floor4(x), iy = Floor4(y);
    const __m128 tx = _mm_sub_ps(x, _mm_cvtepi32_ps(ix)), ty = _mm_sub_ps(y, _mm_cvtepi32_ps(iy));
    const __m128i mask_x = _mm_set1_epi32(static_cast<int>(level.mask_x));
    const __m128i mask_y = _mm_set1_epi32(static_cast<int>(level.mask_y));
    const __m128i one = _mm_set1_epi32(1);
    const __m128i x0 = _mm_and_si128(ix, mask_x), y0 = _mm_and_si128(iy, mask_y);
    const __m128i x1 = _mm_and_si128(_mm_add_epi32(x0, one), mask_x);
    const __m128i y1 = _mm_and_si128(_mm_add_epi32(y0, one), mask_y);
    const __m128i shift = _mm_cvtsi32_si128(level.width_shift);
    const __m128i row0 = _mm_sll_epi32(y0, shift), row1 = _mm_sll_epi32(y1, shift);
    const std::uint32_t* texels = texels_.data() + base_ + level.offset;
    const Vec4x3 a = Fetch4(texels, _mm_add_epi32(row0, x0)), b = Fetch4(texels, _mm_add_epi32(row0, x1));
    const Vec4x3 c = Fetch4(texels, _mm_add_epi32(row1, x0)), d = Fetch4(texels, _mm_add_epi32(row1, x1));
    Vec4x3 out;
    for (int k = 0; k < 3; ++k) {
      const __m128 top = Lerp4(a.c[k], b.c[k], tx);
      const __m128 bottom = Lerp4(c.c[k], d.c[k], tx);
      out.c[k] = Lerp4(top, bottom, ty);
    }
    return out;
  }
#endif

#if defined(__AVX2__)
  // The branch of Sample() that all eight points take, when they take the same one and need no
  // Reduce(): *level is -1 for level 0 alone, the last level alone, or floor(lod) blended with
  // the next one. False (nothing to do in SIMD) otherwise.
  bool CommonLevel8(__m256 u, __m256 v, __m256 lod, int* level) const {
    const __m256 limit = _mm256_set1_ps(max_repeats_);
    const __m256 abs_mask = _mm256_castsi256_ps(_mm256_set1_epi32(0x7FFFFFFF));
    // Within max_repeats_ also means finite (NaN and inf fail the ordered comparison).
    const __m256 inside = _mm256_and_ps(_mm256_cmp_ps(_mm256_and_ps(u, abs_mask), limit, _CMP_LT_OQ),
                                        _mm256_cmp_ps(_mm256_and_ps(v, abs_mask), limit, _CMP_LT_OQ));
    if (_mm256_movemask_ps(inside) != 0xFF) return false;
    const int last = static_cast<int>(levels_.size()) - 1;
    const int positive_bits = _mm256_movemask_ps(_mm256_cmp_ps(lod, _mm256_setzero_ps(), _CMP_GT_OQ));
    if (positive_bits == 0) {
      *level = -1;  // level 0 alone
      return true;
    }
    if (positive_bits != 0xFF) return false;
    const int last_bits = _mm256_movemask_ps(_mm256_cmp_ps(lod, _mm256_set1_ps(static_cast<float>(last)), _CMP_GE_OQ));
    if (last_bits == 0xFF) {
      *level = last;
      return true;
    }
    if (last_bits != 0) return false;
    const __m256i floor = _mm256_cvttps_epi32(lod);  // lod > 0: truncation is floor
    *level = _mm256_cvtsi256_si32(floor);
    return _mm256_movemask_epi8(_mm256_cmpeq_epi32(floor, _mm256_set1_epi32(*level))) == -1;
  }
  struct Vec8x3 {
    __m256 c[3];  // r, g, b of eight points
  };
  static __m256 Lerp8(__m256 a, __m256 b, __m256 t) { return _mm256_add_ps(a, _mm256_mul_ps(_mm256_sub_ps(b, a), t)); }
  // Eight texels by index (one gather), decoded channel by channel like DecodeTexel().
  static Vec8x3 Fetch8(const std::uint32_t* texels, __m256i index) {
    // Eight scalar loads: faster than vpgatherdd on the machines measured (AMD Zen).
    alignas(32) std::uint32_t i[8];
    _mm256_store_si256(reinterpret_cast<__m256i*>(i), index);
    const __m256i t = _mm256_setr_epi32(
        static_cast<int>(texels[i[0]]), static_cast<int>(texels[i[1]]), static_cast<int>(texels[i[2]]),
        static_cast<int>(texels[i[3]]), static_cast<int>(texels[i[4]]), static_cast<int>(texels[i[5]]),
        static_cast<int>(texels[i[6]]), static_cast<int>(texels[i[7]]));
    const __m256i byte = _mm256_set1_epi32(0xFF);
    const __m256 scale = _mm256_set1_ps(kDecodeScale);
    Vec8x3 out;
    for (int c = 0; c < 3; ++c) {
      const __m256 q = _mm256_cvtepi32_ps(_mm256_and_si256(_mm256_srli_epi32(t, 8 * c), byte));
      out.c[c] = _mm256_mul_ps(_mm256_mul_ps(q, q), scale);
    }
    return out;
  }
  Vec8x3 SampleLevel8(const Level& level, __m256 u, __m256 v) const {
    const __m256 half = _mm256_set1_ps(0.5f);
    const __m256 x = _mm256_sub_ps(_mm256_mul_ps(u, _mm256_set1_ps(level.width_f)), half);
    const __m256 y = _mm256_sub_ps(_mm256_mul_ps(v, _mm256_set1_ps(level.height_f)), half);
    const __m256 fx = _mm256_floor_ps(x), fy = _mm256_floor_ps(y);  // floor is exact: = FloorToInt
    const __m256i ix = _mm256_cvttps_epi32(fx), iy = _mm256_cvttps_epi32(fy);
    const __m256 tx = _mm256_sub_ps(x, fx), ty = _mm256_sub_ps(y, fy);
    const __m256i mask_x = _mm256_set1_epi32(static_cast<int>(level.mask_x));
    const __m256i mask_y = _mm256_set1_epi32(static_cast<int>(level.mask_y));
    const __m256i one = _mm256_set1_epi32(1);
    const __m256i x0 = _mm256_and_si256(ix, mask_x), y0 = _mm256_and_si256(iy, mask_y);
    const __m256i x1 = _mm256_and_si256(_mm256_add_epi32(x0, one), mask_x);
    const __m256i y1 = _mm256_and_si256(_mm256_add_epi32(y0, one), mask_y);
    const __m128i shift = _mm_cvtsi32_si128(level.width_shift);
    const __m256i row0 = _mm256_sll_epi32(y0, shift), row1 = _mm256_sll_epi32(y1, shift);
    const std::uint32_t* texels = texels_.data() + base_ + level.offset;
    const Vec8x3 a = Fetch8(texels, _mm256_add_epi32(row0, x0)), b = Fetch8(texels, _mm256_add_epi32(row0, x1));
    const Vec8x3 c = Fetch8(texels, _mm256_add_epi32(row1, x0)), d = Fetch8(texels, _mm256_add_epi32(row1, x1));
    Vec8x3 out;
    for (int k = 0; k < 3; ++k) {
      const __m256 top = Lerp8(a.c[k], b.c[k], tx);
      const __m256 bottom = Lerp8(c.c[k], d.c[k], tx);
      out.c[k] = Lerp8(top, bottom, ty);
    }
    return out;
  }
  // SampleGreyLevel() on eight lanes: one 4-byte load per lane (scalar loads, as Fetch8()).
  __m256 SampleGreyLevel8(const Level& level, __m256 u, __m256 v) const {
    const __m256 half = _mm256_set1_ps(0.5f);
    const __m256 x = _mm256_sub_ps(_mm256_mul_ps(u, _mm256_set1_ps(level.width_f)), half);
    const __m256 y = _mm256_sub_ps(_mm256_mul_ps(v, _mm256_set1_ps(level.height_f)), half);
    const __m256 fx = _mm256_floor_ps(x), fy = _mm256_floor_ps(y);  // floor is exact: = FloorToInt
    const __m256 tx = _mm256_sub_ps(x, fx), ty = _mm256_sub_ps(y, fy);
    const __m256i x0 = _mm256_and_si256(_mm256_cvttps_epi32(fx), _mm256_set1_epi32(static_cast<int>(level.mask_x)));
    const __m256i y0 = _mm256_and_si256(_mm256_cvttps_epi32(fy), _mm256_set1_epi32(static_cast<int>(level.mask_y)));
    alignas(32) std::uint32_t at[8];
    _mm256_store_si256(reinterpret_cast<__m256i*>(at),
                       _mm256_add_epi32(_mm256_mullo_epi32(y0, _mm256_set1_epi32(level.grey_stride)), _mm256_add_epi32(x0, x0)));
    const std::uint8_t* pairs = grey_pairs_.data() + level.grey_offset;
    alignas(32) std::uint32_t word[8];
    for (int k = 0; k < 8; ++k) std::memcpy(&word[k], pairs + at[k], sizeof(word[k]));
    const __m256i t = _mm256_load_si256(reinterpret_cast<const __m256i*>(word));
    const __m256i byte = _mm256_set1_epi32(0xFF);
    const __m256 scale = _mm256_set1_ps(kDecodeScale);
    __m256 texel[4];  // (x0, y0), (x0, y1), (x1, y0), (x1, y1), decoded like Decode()
    for (int k = 0; k < 4; ++k) {
      const __m256 q = _mm256_cvtepi32_ps(_mm256_and_si256(_mm256_srli_epi32(t, 8 * k), byte));
      texel[k] = _mm256_mul_ps(_mm256_mul_ps(q, q), scale);
    }
    const __m256 top = Lerp8(texel[0], texel[2], tx);
    const __m256 bottom = Lerp8(texel[1], texel[3], tx);
    return Lerp8(top, bottom, ty);
  }
#endif

#if defined(__AVX512F__) && defined(__AVX512BW__) && defined(__AVX512DQ__) && defined(__AVX512VL__)
  struct Vec16x3 {
    __m512 c[3];  // r, g, b of sixteen points
  };
  static __m512 Lerp16(__m512 a, __m512 b, __m512 t) { return _mm512_add_ps(a, _mm512_mul_ps(_mm512_sub_ps(b, a), t)); }
  // Sixteen texels by index (one gather), decoded channel by channel like DecodeTexel().
  static Vec16x3 Fetch16(const std::uint32_t* texels, __m512i index) {
    const __m512i t = _mm512_i32gather_epi32(index, texels, 4);
    const __m512i byte = _mm512_set1_epi32(0xFF);
    const __m512 scale = _mm512_set1_ps(kDecodeScale);
    Vec16x3 out;
    for (int c = 0; c < 3; ++c) {
      const __m512 q = _mm512_cvtepi32_ps(_mm512_and_si512(_mm512_srli_epi32(t, 8 * c), byte));
      out.c[c] = _mm512_mul_ps(_mm512_mul_ps(q, q), scale);
    }
    return out;
  }
  // Each lane's sample position on its own level (index into levels_, at most
  // kMaxTableLevels): the texel (x0, y0) below and left of it, wrapped, the bilinear weights
  // toward the next texels and the level's wrap masks.
  struct LevelPosition16 {
    __m512i x0, y0, mask_x, mask_y;
    __m512 tx, ty;
  };
  LevelPosition16 Position16(__m512i level, __m512 u, __m512 v) const {
    const __m512 half = _mm512_set1_ps(0.5f);
    const __m512 width_f = _mm512_permutexvar_ps(level, _mm512_loadu_ps(table_.width_f));
    const __m512 height_f = _mm512_permutexvar_ps(level, _mm512_loadu_ps(table_.height_f));
    LevelPosition16 p;
    p.mask_x = _mm512_permutexvar_epi32(level, _mm512_loadu_si512(table_.mask_x));
    p.mask_y = _mm512_permutexvar_epi32(level, _mm512_loadu_si512(table_.mask_y));
    const __m512 x = _mm512_sub_ps(_mm512_mul_ps(u, width_f), half);
    const __m512 y = _mm512_sub_ps(_mm512_mul_ps(v, height_f), half);
    const __m512 fx = _mm512_roundscale_ps(x, _MM_FROUND_TO_NEG_INF | _MM_FROUND_NO_EXC);  // exact: = FloorToInt
    const __m512 fy = _mm512_roundscale_ps(y, _MM_FROUND_TO_NEG_INF | _MM_FROUND_NO_EXC);
    p.x0 = _mm512_and_si512(_mm512_cvttps_epi32(fx), p.mask_x);
    p.y0 = _mm512_and_si512(_mm512_cvttps_epi32(fy), p.mask_y);
    p.tx = _mm512_sub_ps(x, fx);
    p.ty = _mm512_sub_ps(y, fy);
    return p;
  }
  // SampleLevel() with each lane on its own level.
  Vec16x3 SampleLevel16(__m512i level, __m512 u, __m512 v) const {
    const LevelPosition16 p = Position16(level, u, v);
    const __m512i shift = _mm512_permutexvar_epi32(level, _mm512_loadu_si512(table_.width_shift));
    const __m512i offset = _mm512_permutexvar_epi32(level, _mm512_loadu_si512(table_.offset));
    const __m512i one = _mm512_set1_epi32(1);
    const __m512i x1 = _mm512_and_si512(_mm512_add_epi32(p.x0, one), p.mask_x);
    const __m512i y1 = _mm512_and_si512(_mm512_add_epi32(p.y0, one), p.mask_y);
    const __m512i row0 = _mm512_add_epi32(offset, _mm512_sllv_epi32(p.y0, shift));
    const __m512i row1 = _mm512_add_epi32(offset, _mm512_sllv_epi32(y1, shift));
    const std::uint32_t* texels = texels_.data() + base_;
    const Vec16x3 a = Fetch16(texels, _mm512_add_epi32(row0, p.x0)), b = Fetch16(texels, _mm512_add_epi32(row0, x1));
    const Vec16x3 c = Fetch16(texels, _mm512_add_epi32(row1, p.x0)), d = Fetch16(texels, _mm512_add_epi32(row1, x1));
    Vec16x3 out;
    for (int k = 0; k < 3; ++k) {
      const __m512 top = Lerp16(a.c[k], b.c[k], p.tx);
      const __m512 bottom = Lerp16(c.c[k], d.c[k], p.tx);
      out.c[k] = Lerp16(top, bottom, p.ty);
    }
    return out;
  }
  // SampleGreyLevel() with each lane on its own level, in two steps: where its four bytes are
  // and the bilinear weights (GreyFootprint), then the blend of the gathered bytes.
  struct GreyFootprint16 {
    __m512i byte_index;  // of (x0, y0) in grey_pairs_
    __m512 tx, ty;
  };
  GreyFootprint16 GreyFootprint(__m512i level, __m512 u, __m512 v) const {
    const LevelPosition16 p = Position16(level, u, v);
    const __m512i stride = _mm512_permutexvar_epi32(level, _mm512_loadu_si512(table_.grey_stride));
    const __m512i offset = _mm512_permutexvar_epi32(level, _mm512_loadu_si512(table_.grey_offset));
    GreyFootprint16 footprint;
    footprint.byte_index =
        _mm512_add_epi32(_mm512_add_epi32(offset, _mm512_mullo_epi32(p.y0, stride)), _mm512_add_epi32(p.x0, p.x0));
    footprint.tx = p.tx;
    footprint.ty = p.ty;
    return footprint;
  }
  // `words`: each lane's four bytes (x0, y0), (x0, y1), (x1, y0), (x1, y1), decoded like Decode().
  static __m512 BilinearFromWords(__m512i words, const GreyFootprint16& footprint) {
    const __m512i byte = _mm512_set1_epi32(0xFF);
    const __m512 scale = _mm512_set1_ps(kDecodeScale);
    __m512 texel[4];
    for (int k = 0; k < 4; ++k) {
      const __m512 q = _mm512_cvtepi32_ps(_mm512_and_si512(_mm512_srli_epi32(words, 8 * k), byte));
      texel[k] = _mm512_mul_ps(_mm512_mul_ps(q, q), scale);
    }
    const __m512 top = Lerp16(texel[0], texel[2], footprint.tx);
    const __m512 bottom = Lerp16(texel[1], texel[3], footprint.tx);
    return Lerp16(top, bottom, footprint.ty);
  }
  __m512 SampleGrey16Slow(__m512 u, __m512 v, __m512 lod) const {
    alignas(64) float uu[16], vv[16], ll[16], grey[16];
    _mm512_store_ps(uu, u);
    _mm512_store_ps(vv, v);
    _mm512_store_ps(ll, lod);
    for (int k = 0; k < 16; ++k) grey[k] = SampleGrey(uu[k], vv[k], ll[k]);
    return _mm512_load_ps(grey);
  }
  // Sample16() through Sample(), lane by lane (rare: see Sample16()).
  void Sample16Slow(__m512 u, __m512 v, __m512 lod, __m512* r, __m512* g, __m512* b) const {
    alignas(64) float uu[16], vv[16], ll[16], rr[16], gg[16], bb[16];
    _mm512_store_ps(uu, u);
    _mm512_store_ps(vv, v);
    _mm512_store_ps(ll, lod);
    for (int k = 0; k < 16; ++k) {
      const Rgb texel = Sample(uu[k], vv[k], ll[k]);
      rr[k] = texel.r;
      gg[k] = texel.g;
      bb[k] = texel.b;
    }
    *r = _mm512_load_ps(rr);
    *g = _mm512_load_ps(gg);
    *b = _mm512_load_ps(bb);
  }
#endif

  // floor for |x| < 2^31 in three instructions (std::floor without SSE4.1 takes more).
  static int FloorToInt(float x) {
    const int truncated = static_cast<int>(x);
    return truncated - (x < static_cast<float>(truncated) ? 1 : 0);
  }

  // u, v reduced by whole repeats when they are so large that u * width could leave int range
  // (|u| * width < 2^30 keeps every level safe); within that range a whole repeat shifts the
  // integer texel coordinate by a multiple of the width, which the mask removes.
  void Reduce(float* u, float* v) const {
    if (!(std::abs(*u) < max_repeats_)) *u -= std::floor(*u);
    if (!(std::abs(*v) < max_repeats_)) *v -= std::floor(*v);
  }

  // The first kMaxTableLevels levels' parameters as arrays (for one-instruction per-lane
  // lookups in Sample16()); the same in every build, so the class layout does not depend on
  // the compile flags.
  static constexpr std::size_t kMaxTableLevels = 16;
  struct alignas(64) LevelTable {
    float width_f[kMaxTableLevels] = {}, height_f[kMaxTableLevels] = {};
    std::int32_t mask_x[kMaxTableLevels] = {}, mask_y[kMaxTableLevels] = {};
    std::int32_t width_shift[kMaxTableLevels] = {}, offset[kMaxTableLevels] = {};
    std::int32_t grey_offset[kMaxTableLevels] = {}, grey_stride[kMaxTableLevels] = {};
    bool complete = false;  // every level is in the table and its offsets (texels, grey bytes) fit int32
  };
  LevelTable table_;

  int width_px_ = 0, height_px_ = 0;
  std::vector<Level> levels_;
  float max_repeats_ = 0;  // see Reduce()
  // Every level, finest first, each row-major; texel k of the chain is texels_[base_ + k],
  // base_ chosen so that rows start on a 64-byte boundary (an index, not a pointer, so that a
  // copied Texture stays valid).
  std::vector<std::uint32_t> texels_;
  std::size_t base_ = 0;
  // The grey chain, level after level: row y of a level holds, for x = 0 .. width (column
  // width repeats column 0, for the wrap), the byte pair (grey(x, y), grey(x, y + 1 mod height)),
  // each the code of Encode(). A sample's four texels on a level are thus four adjacent bytes.
  std::vector<std::uint8_t> grey_pairs_;
};

}  // namespace loopbench::sim
