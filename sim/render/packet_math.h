// Arithmetic of the shading's inner loop that libm would make slow or scalar: a log2 for the mip
// level and a square root over a packet, each SIMD twin giving the scalar code's bits.
#pragma once

#include <cmath>
#include <cstdint>
#include <cstring>

#if defined(__SSE2__)
#include <xmmintrin.h>
#endif
#if defined(__AVX2__)
#include <immintrin.h>
#endif

#include "sim/render/camera_rays.h"
#include "sim/render/packet_shader.h"

namespace loopbench::sim {

// The cubic of FastLog2 and its SIMD twins, ((c3 m - c2) m + c1) m - c0 for the mantissa m in
// [1, 2): one set of coefficients, so the three stay the same bits.
constexpr float kLog2C3 = 0.15824871f, kLog2C2 = 1.05187502f, kLog2C1 = 3.04788107f, kLog2C0 = 2.15425476f;

// log2 to within 2e-3 (plenty for a mip level) without a libm call: exponent bits plus a cubic
// in the mantissa. Pure arithmetic, so bit-identical on every thread.
inline float FastLog2(float x) {
  std::uint32_t bits;
  std::memcpy(&bits, &x, sizeof(bits));
  const float exponent = static_cast<float>(static_cast<int>((bits >> 23) & 0xFFu) - 127);
  bits = (bits & 0x007FFFFFu) | 0x3F800000u;  // mantissa m in [1, 2)
  float m;
  std::memcpy(&m, &bits, sizeof(m));
  // A cubic for log2(m) on [1, 2), exact at m = 1, continuous to 3e-6 at m = 2.
  const float p = ((kLog2C3 * m - kLog2C2) * m + kLog2C1) * m - kLog2C0;
  return exponent + p;
}

// In place square root of 16 values. std::sqrt in a loop keeps the loop scalar (it may have to
// set errno); the SIMD square root is correctly rounded like the scalar one, so the results are
// the same bits.
inline void SqrtPacket(float* values) {
#if defined(__SSE2__)
  for (int i = 0; i < kPacketSize; i += 4) _mm_store_ps(values + i, _mm_sqrt_ps(_mm_load_ps(values + i)));
#else
  for (int i = 0; i < kPacketSize; ++i) values[i] = std::sqrt(values[i]);
#endif
}

#if defined(__AVX2__)
// FastLog2 on eight lanes: the same operations, so the same bits.
inline __m256 FastLog2x8(__m256 x) {
  const __m256i bits = _mm256_castps_si256(x);
  const __m256 exponent = _mm256_cvtepi32_ps(
      _mm256_sub_epi32(_mm256_and_si256(_mm256_srli_epi32(bits, 23), _mm256_set1_epi32(0xFF)), _mm256_set1_epi32(127)));
  const __m256 m = _mm256_castsi256_ps(
      _mm256_or_si256(_mm256_and_si256(bits, _mm256_set1_epi32(0x007FFFFF)), _mm256_set1_epi32(0x3F800000)));
  __m256 p = _mm256_sub_ps(_mm256_mul_ps(_mm256_set1_ps(kLog2C3), m), _mm256_set1_ps(kLog2C2));
  p = _mm256_add_ps(_mm256_mul_ps(p, m), _mm256_set1_ps(kLog2C1));
  p = _mm256_sub_ps(_mm256_mul_ps(p, m), _mm256_set1_ps(kLog2C0));
  return _mm256_add_ps(exponent, p);
}
#endif

#if defined(LOOPBENCH_SIM_AVX512)
// FastLog2 on sixteen lanes: the same operations, so the same bits.
inline __m512 FastLog2x16(__m512 x) {
  const __m512i bits = _mm512_castps_si512(x);
  const __m512 exponent = _mm512_cvtepi32_ps(
      _mm512_sub_epi32(_mm512_and_si512(_mm512_srli_epi32(bits, 23), _mm512_set1_epi32(0xFF)), _mm512_set1_epi32(127)));
  const __m512 m = _mm512_castsi512_ps(
      _mm512_or_si512(_mm512_and_si512(bits, _mm512_set1_epi32(0x007FFFFF)), _mm512_set1_epi32(0x3F800000)));
  __m512 p = _mm512_sub_ps(_mm512_mul_ps(_mm512_set1_ps(kLog2C3), m), _mm512_set1_ps(kLog2C2));
  p = _mm512_add_ps(_mm512_mul_ps(p, m), _mm512_set1_ps(kLog2C1));
  p = _mm512_sub_ps(_mm512_mul_ps(p, m), _mm512_set1_ps(kLog2C0));
  return _mm512_add_ps(exponent, p);
}
#endif

}  // namespace loopbench::sim
