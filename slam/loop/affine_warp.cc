#include "slam/loop/affine_warp.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <immintrin.h>
#include <vector>

#include "slam/io/error.h"

namespace loopbench::loop {
namespace {

// OpenCV's warpAffine constants: INTER_BITS, INTER_TAB_SIZE, AB_BITS and its rounding offset.
constexpr int kInterBits = 5;
constexpr int kTabSize = 1 << kInterBits;
constexpr int kAbBits = 10;
constexpr double kAbScale = 1 << kAbBits;
constexpr int kRoundDelta = (1 << kAbBits) / kTabSize / 2;

// saturate_cast<int>(double): round half to even, as cvRound does.
int RoundToInt(double value) { return static_cast<int>(std::lrint(value)); }

// OpenCV's 2-D float table: for fractions (fy, fx) in 1/32 px, the products of the 1-D linear
// coefficients (1 - t, t), t = i / 32 (exact in float, as OpenCV's own products are).
struct LinearTable {
  float weights[kTabSize * kTabSize][4];
  LinearTable() {
    const float scale = 1.f / kTabSize;
    for (int fy = 0; fy < kTabSize; ++fy) {
      const float ty = static_cast<float>(fy) * scale, vy[2] = {1.f - ty, ty};
      for (int fx = 0; fx < kTabSize; ++fx) {
        const float tx = static_cast<float>(fx) * scale, vx[2] = {1.f - tx, tx};
        float* w = weights[fy * kTabSize + fx];
        w[0] = vy[0] * vx[0];
        w[1] = vy[0] * vx[1];
        w[2] = vy[1] * vx[0];
        w[3] = vy[1] * vx[1];
      }
    }
  }
};

// OpenCV's fixed-point weights for 8-bit images are the float table times 2^15:
// (32 - fy)(32 - fx) 32, (32 - fy) fx 32, fy (32 - fx) 32, fy fx 32, exact integers summing to
// 2^15 (at fraction (0, 0) OpenCV stores {32767, 0, 0, 1} instead, as 2^15 saturates in a short,
// which rounds to the same byte: 16384 + S3 - S0 stays within [0, 2^15)). The pixel is
// (sum + 2^14) >> 15, i.e. with the common factor 32 taken out, the same integer as
// ((32 - fy) h0 + fy h1 + 2^9) >> 10 for the row blends h = (32 - fx) S_left + fx S_right.
constexpr int kBlendBits = 2 * kInterBits;

// One destination pixel of WarpAffineLinearZero from its fixed-point source position.
inline uchar ZeroBorderPixel(const cv::Mat& src, int fixed_x, int fixed_y) {
  const int width = src.cols, height = src.rows;
  const int sx = fixed_x >> kInterBits, sy = fixed_y >> kInterBits;
  const int fx = fixed_x & (kTabSize - 1), fy = fixed_y & (kTabSize - 1);
  int s0, s1, s2, s3;
  if (static_cast<unsigned>(sx) < static_cast<unsigned>(width - 1) &&
      static_cast<unsigned>(sy) < static_cast<unsigned>(height - 1)) {
    const uchar* p = src.ptr<uchar>(sy) + sx;
    s0 = p[0];
    s1 = p[1];
    s2 = p[src.step[0]];
    s3 = p[src.step[0] + 1];
  } else if (sx >= width || sx < -1 || sy >= height || sy < -1) {
    return 0;  // every tap outside
  } else {
    auto tap = [&](int x, int y) -> int { return x >= 0 && x < width && y >= 0 && y < height ? src.ptr<uchar>(y)[x] : 0; };
    s0 = tap(sx, sy);
    s1 = tap(sx + 1, sy);
    s2 = tap(sx, sy + 1);
    s3 = tap(sx + 1, sy + 1);
  }
  const int top = (kTabSize - fx) * s0 + fx * s1, bottom = (kTabSize - fx) * s2 + fx * s3;
  return static_cast<uchar>(((kTabSize - fy) * top + fy * bottom + (1 << (kBlendBits - 1))) >> kBlendBits);
}

// Eight destination pixels' source coordinates in 1/32 px fixed point (fixed_x, fixed_y), their
// integer parts (sx, sy), and whether all eight have their four taps inside the image
// (-1 < s < size - 1 on both axes); shared by both AVX2 rows.
struct Lanes8 {
  __m256i fixed_x, fixed_y, sx, sy;
  bool all_inside;
};
__attribute__((target("avx2"))) inline Lanes8 LaneCoordinatesAvx2(__m256i vx0, __m256i vy0, const int* adelta,
                                                                   const int* bdelta, __m256i max_x, __m256i max_y) {
  Lanes8 l;
  l.fixed_x = _mm256_srai_epi32(_mm256_add_epi32(vx0, _mm256_loadu_si256(reinterpret_cast<const __m256i*>(adelta))),
                                kAbBits - kInterBits);
  l.fixed_y = _mm256_srai_epi32(_mm256_add_epi32(vy0, _mm256_loadu_si256(reinterpret_cast<const __m256i*>(bdelta))),
                                kAbBits - kInterBits);
  l.sx = _mm256_srai_epi32(l.fixed_x, kInterBits);
  l.sy = _mm256_srai_epi32(l.fixed_y, kInterBits);
  const __m256i minus_one = _mm256_set1_epi32(-1);
  const __m256i inside = _mm256_and_si256(
      _mm256_and_si256(_mm256_cmpgt_epi32(l.sx, minus_one), _mm256_cmpgt_epi32(max_x, l.sx)),
      _mm256_and_si256(_mm256_cmpgt_epi32(l.sy, minus_one), _mm256_cmpgt_epi32(max_y, l.sy)));
  l.all_inside = _mm256_movemask_epi8(inside) == -1;
  return l;
}

// The row loop, 8 pixels at a time with AVX2 where all 8 have their four taps inside the image
// (the same integers: (32 - f) a + f b = 32 a + f (b - a)); the rest pixel by pixel.
__attribute__((target("avx2"))) void ZeroBorderRowAvx2(const cv::Mat& src, int x0, int y0, const int* adelta,
                                                       const int* bdelta, int n, uchar* out) {
  const int width = src.cols, height = src.rows;
  const int step = static_cast<int>(src.step[0]);
  const auto* base = reinterpret_cast<const int*>(src.data);
  const __m256i vx0 = _mm256_set1_epi32(x0), vy0 = _mm256_set1_epi32(y0);
  const __m256i max_x = _mm256_set1_epi32(width - 1), max_y = _mm256_set1_epi32(height - 1);
  const __m256i byte = _mm256_set1_epi32(0xFF);
  const __m256i fraction = _mm256_set1_epi32(kTabSize - 1), vstep = _mm256_set1_epi32(step);
  const __m256i half = _mm256_set1_epi32(1 << (kBlendBits - 1));
  int x = 0;
  for (; x + 8 <= n; x += 8) {
    const Lanes8 lanes = LaneCoordinatesAvx2(vx0, vy0, adelta + x, bdelta + x, max_x, max_y);
    const __m256i fixed_x = lanes.fixed_x, fixed_y = lanes.fixed_y, sx = lanes.sx, sy = lanes.sy;
    if (!lanes.all_inside) {
      alignas(32) int fx_s[8], fy_s[8];
      _mm256_store_si256(reinterpret_cast<__m256i*>(fx_s), fixed_x);
      _mm256_store_si256(reinterpret_cast<__m256i*>(fy_s), fixed_y);
      for (int k = 0; k < 8; ++k) out[x + k] = ZeroBorderPixel(src, fx_s[k], fy_s[k]);
      continue;
    }
    const __m256i offset = _mm256_add_epi32(_mm256_mullo_epi32(sy, vstep), sx);
    // Four bytes from the top-left tap (s0, s1, ...) and four ending at the bottom-right tap
    // (..., s2, s3): both stay within the image's rows for inside pixels.
    const __m256i top_bytes = _mm256_i32gather_epi32(base, offset, 1);
    const __m256i bottom_bytes =
        _mm256_i32gather_epi32(base, _mm256_add_epi32(offset, _mm256_set1_epi32(step - 2)), 1);
    const __m256i s0 = _mm256_and_si256(top_bytes, byte), s1 = _mm256_and_si256(_mm256_srli_epi32(top_bytes, 8), byte);
    const __m256i s2 = _mm256_and_si256(_mm256_srli_epi32(bottom_bytes, 16), byte), s3 = _mm256_srli_epi32(bottom_bytes, 24);
    const __m256i fx = _mm256_and_si256(fixed_x, fraction), fy = _mm256_and_si256(fixed_y, fraction);
    const __m256i top = _mm256_add_epi32(_mm256_slli_epi32(s0, kInterBits), _mm256_mullo_epi32(fx, _mm256_sub_epi32(s1, s0)));
    const __m256i bottom =
        _mm256_add_epi32(_mm256_slli_epi32(s2, kInterBits), _mm256_mullo_epi32(fx, _mm256_sub_epi32(s3, s2)));
    const __m256i blend = _mm256_add_epi32(_mm256_slli_epi32(top, kInterBits), _mm256_mullo_epi32(fy, _mm256_sub_epi32(bottom, top)));
    const __m256i value = _mm256_srai_epi32(_mm256_add_epi32(blend, half), kBlendBits);
    const __m256i words = _mm256_packus_epi32(value, value);
    const __m256i bytes = _mm256_packus_epi16(words, words);
    const int low = _mm_cvtsi128_si32(_mm256_castsi256_si128(bytes));
    const int high = _mm_cvtsi128_si32(_mm256_extracti128_si256(bytes, 1));
    std::memcpy(out + x, &low, 4);
    std::memcpy(out + x + 4, &high, 4);
  }
  for (; x < n; ++x) out[x] = ZeroBorderPixel(src, (x0 + adelta[x]) >> (kAbBits - kInterBits), (y0 + bdelta[x]) >> (kAbBits - kInterBits));
}

}  // namespace

void WarpAffineLinearZero(const cv::Mat& src, const cv::Matx23d& m, cv::Size size, cv::Mat* dst) {
  LB_CHECK(src.type() == CV_8UC1 && !src.empty(), "expected a non-empty CV_8UC1 image");
  dst->create(size, CV_8UC1);
  std::vector<int> adelta(static_cast<size_t>(size.width)), bdelta(static_cast<size_t>(size.width));
  for (int x = 0; x < size.width; ++x) {
    adelta[static_cast<size_t>(x)] = RoundToInt(m(0, 0) * x * kAbScale);
    bdelta[static_cast<size_t>(x)] = RoundToInt(m(1, 0) * x * kAbScale);
  }
  static const bool avx2 = __builtin_cpu_supports("avx2");
  for (int y = 0; y < size.height; ++y) {
    const int x0 = RoundToInt((m(0, 1) * y + m(0, 2)) * kAbScale) + kRoundDelta;
    const int y0 = RoundToInt((m(1, 1) * y + m(1, 2)) * kAbScale) + kRoundDelta;
    uchar* out = dst->ptr<uchar>(y);
    if (avx2) {
      ZeroBorderRowAvx2(src, x0, y0, adelta.data(), bdelta.data(), size.width, out);
      continue;
    }
    for (int x = 0; x < size.width; ++x) {
      out[x] = ZeroBorderPixel(src, (x0 + adelta[static_cast<size_t>(x)]) >> (kAbBits - kInterBits),
                               (y0 + bdelta[static_cast<size_t>(x)]) >> (kAbBits - kInterBits));
    }
  }
}

namespace {

// One destination pixel of WarpAffineLinearReplicate from its fixed-point source position.
inline float ReplicatePixel(const cv::Mat& src, const LinearTable& table, int fixed_x, int fixed_y) {
  const int width = src.cols, height = src.rows;
  const int sx = fixed_x >> kInterBits, sy = fixed_y >> kInterBits;
  const float* w = table.weights[(fixed_y & (kTabSize - 1)) * kTabSize + (fixed_x & (kTabSize - 1))];
  float s0, s1, s2, s3;
  if (static_cast<unsigned>(sx) < static_cast<unsigned>(width - 1) &&
      static_cast<unsigned>(sy) < static_cast<unsigned>(height - 1)) {
    const float* row0 = src.ptr<float>(sy);
    const float* row1 = src.ptr<float>(sy + 1);
    s0 = row0[sx];
    s1 = row0[sx + 1];
    s2 = row1[sx];
    s3 = row1[sx + 1];
  } else {
    // BORDER_REPLICATE clamps each tap.
    const int sx0 = std::clamp(sx, 0, width - 1), sx1 = std::clamp(sx + 1, 0, width - 1);
    const float* row0 = src.ptr<float>(std::clamp(sy, 0, height - 1));
    const float* row1 = src.ptr<float>(std::clamp(sy + 1, 0, height - 1));
    s0 = row0[sx0];
    s1 = row0[sx1];
    s2 = row1[sx0];
    s3 = row1[sx1];
  }
  // OpenCV's order of the four terms.
  return s0 * w[0] + s1 * w[1] + s2 * w[2] + s3 * w[3];
}

// The row loop, 8 pixels at a time with AVX2 where all 8 have their four taps inside the image:
// the weights recomputed as the table's exact products, then the same multiplications and
// additions in the same order (no FMA: AVX2 alone does not enable it); the rest pixel by pixel.
__attribute__((target("avx2"))) void ReplicateRowAvx2(const cv::Mat& src, const LinearTable& table, int x0, int y0,
                                                      const int* adelta, const int* bdelta, int n, float* out) {
  const int width = src.cols, height = src.rows;
  const int step = static_cast<int>(src.step[0] / sizeof(float));
  const auto* base = reinterpret_cast<const float*>(src.data);
  const __m256i vx0 = _mm256_set1_epi32(x0), vy0 = _mm256_set1_epi32(y0);
  const __m256i max_x = _mm256_set1_epi32(width - 1), max_y = _mm256_set1_epi32(height - 1);
  const __m256i fraction = _mm256_set1_epi32(kTabSize - 1);
  const __m256i vstep = _mm256_set1_epi32(step), one_i = _mm256_set1_epi32(1);
  const __m256 scale = _mm256_set1_ps(1.f / kTabSize), one = _mm256_set1_ps(1.f);
  int x = 0;
  for (; x + 8 <= n; x += 8) {
    const Lanes8 lanes = LaneCoordinatesAvx2(vx0, vy0, adelta + x, bdelta + x, max_x, max_y);
    const __m256i fixed_x = lanes.fixed_x, fixed_y = lanes.fixed_y, sx = lanes.sx, sy = lanes.sy;
    if (!lanes.all_inside) {
      alignas(32) int fx_s[8], fy_s[8];
      _mm256_store_si256(reinterpret_cast<__m256i*>(fx_s), fixed_x);
      _mm256_store_si256(reinterpret_cast<__m256i*>(fy_s), fixed_y);
      for (int k = 0; k < 8; ++k) out[x + k] = ReplicatePixel(src, table, fx_s[k], fy_s[k]);
      continue;
    }
    const __m256i offset = _mm256_add_epi32(_mm256_mullo_epi32(sy, vstep), sx);
    const __m256 s0 = _mm256_i32gather_ps(base, offset, 4);
    const __m256 s1 = _mm256_i32gather_ps(base, _mm256_add_epi32(offset, one_i), 4);
    const __m256 s2 = _mm256_i32gather_ps(base, _mm256_add_epi32(offset, vstep), 4);
    const __m256 s3 = _mm256_i32gather_ps(base, _mm256_add_epi32(_mm256_add_epi32(offset, vstep), one_i), 4);
    const __m256 tx = _mm256_mul_ps(_mm256_cvtepi32_ps(_mm256_and_si256(fixed_x, fraction)), scale);
    const __m256 ty = _mm256_mul_ps(_mm256_cvtepi32_ps(_mm256_and_si256(fixed_y, fraction)), scale);
    const __m256 vx_0 = _mm256_sub_ps(one, tx), vy_0 = _mm256_sub_ps(one, ty);
    const __m256 w0 = _mm256_mul_ps(vy_0, vx_0), w1 = _mm256_mul_ps(vy_0, tx);
    const __m256 w2 = _mm256_mul_ps(ty, vx_0), w3 = _mm256_mul_ps(ty, tx);
    __m256 sum = _mm256_add_ps(_mm256_mul_ps(s0, w0), _mm256_mul_ps(s1, w1));
    sum = _mm256_add_ps(sum, _mm256_mul_ps(s2, w2));
    sum = _mm256_add_ps(sum, _mm256_mul_ps(s3, w3));
    _mm256_storeu_ps(out + x, sum);
  }
  for (; x < n; ++x) {
    out[x] = ReplicatePixel(src, table, (x0 + adelta[x]) >> (kAbBits - kInterBits), (y0 + bdelta[x]) >> (kAbBits - kInterBits));
  }
}

}  // namespace

void WarpAffineLinearReplicate(const cv::Mat& src, const cv::Matx23d& m, cv::Size size, cv::Mat* dst) {
  LB_CHECK(src.type() == CV_32FC1 && !src.empty(), "expected a non-empty CV_32FC1 image");
  LB_CHECK(src.step[0] % sizeof(float) == 0, "expected rows aligned to floats");
  static const LinearTable table;
  static const bool avx2 = __builtin_cpu_supports("avx2");
  dst->create(size, CV_32FC1);
  std::vector<int> adelta(static_cast<size_t>(size.width)), bdelta(static_cast<size_t>(size.width));
  for (int x = 0; x < size.width; ++x) {
    adelta[static_cast<size_t>(x)] = RoundToInt(m(0, 0) * x * kAbScale);
    bdelta[static_cast<size_t>(x)] = RoundToInt(m(1, 0) * x * kAbScale);
  }
  for (int y = 0; y < size.height; ++y) {
    const int x0 = RoundToInt((m(0, 1) * y + m(0, 2)) * kAbScale) + kRoundDelta;
    const int y0 = RoundToInt((m(1, 1) * y + m(1, 2)) * kAbScale) + kRoundDelta;
    float* out = dst->ptr<float>(y);
    if (avx2) {
      ReplicateRowAvx2(src, table, x0, y0, adelta.data(), bdelta.data(), size.width, out);
      continue;
    }
    for (int x = 0; x < size.width; ++x) {
      out[x] = ReplicatePixel(src, table, (x0 + adelta[static_cast<size_t>(x)]) >> (kAbBits - kInterBits),
                              (y0 + bdelta[static_cast<size_t>(x)]) >> (kAbBits - kInterBits));
    }
  }
}

}  // namespace loopbench::loop
