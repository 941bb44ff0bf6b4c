#include "sim/render/stereo_renderer.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/partitioner.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstddef>
#include <cstring>
#include <limits>

#if defined(__SSE2__)
#include <xmmintrin.h>
#endif
#if defined(__AVX2__)
#include <immintrin.h>
#endif
// The 16-lane shading (one zmm register per Embree packet) in AVX-512 builds.
#if defined(__AVX512F__) && defined(__AVX512BW__) && defined(__AVX512DQ__) && defined(__AVX512VL__)
#define LOOPBENCH_SIM_AVX512 1
#endif

#include "sim/render/camera_rays.h"
#include "sim/render/embree_scene.h"
#include "sim/render/lightmap.h"
#include "slam/io/error.h"

namespace loopbench::sim {
namespace {

// Shadow rays start this far (relative to the hit distance, at least 0.1 mm) off the surface
// along its normal, so that a surface does not shadow itself through float round-off.
constexpr float kShadowOffset = 1e-4f;
// The cosine of incidence used for the texture footprint never drops below this: at grazing
// angles the footprint would grow without bound and blur the whole surface to its mean.
constexpr float kMinFootprintCos = 0.1f;
// Packets traced before any of them is shaded (see render_tile): a 16-pixel tile at 1 spp. Office
// render / trace 1.46 -> 1.42 against tracing one packet ahead of shading (1.59 -> 1.53 at 320 x 240).
constexpr int kBatch = 16;

struct Light {
  float position[3];
  float intensity[3];
};

// Where a 4x4 block's radiance and depth go: kPacketSide rows (row k starts at radiance + k *
// radiance_stride floats, pixel x at channels * x), and the same for depth (null: no depth).
struct BlockRows {
  float* radiance = nullptr;
  std::ptrdiff_t radiance_stride = 0;
  float* depth = nullptr;
  std::ptrdiff_t depth_stride = 0;
  float* Radiance(int row) const { return radiance + row * radiance_stride; }
  float* Depth(int row) const { return depth + row * depth_stride; }
};

// One row of a tile's strip into the image: non-temporal stores when the row covers whole cache
// lines of the image (a 16-pixel tile on a row aligned to 64 bytes: the usual case), so that
// the store does not first read lines it overwrites whole; else a plain copy. The caller fences
// (_mm_sfence) before the image is read.
void WriteStripRow(const float* strip_row, int num_floats, float* image_row) {
#if defined(__SSE2__)
  constexpr int kLineFloats = 16;
  if (reinterpret_cast<std::uintptr_t>(image_row) % 64 == 0 && num_floats % kLineFloats == 0) {
    for (int k = 0; k < num_floats; k += kLineFloats) {
#if defined(LOOPBENCH_SIM_AVX512)
      _mm512_stream_ps(image_row + k, _mm512_load_ps(strip_row + k));
#else
      for (int q = 0; q < kLineFloats; q += 4) _mm_stream_ps(image_row + k + q, _mm_load_ps(strip_row + k + q));
#endif
    }
    return;
  }
#endif
  std::memcpy(image_row, strip_row, sizeof(float) * static_cast<std::size_t>(num_floats));
}

// Everything the inner loop reads, gathered once so that shading is plain arithmetic and array
// lookups (no virtual calls, no allocation).
struct Shader {
  RTCScene scene = nullptr;
  const MeshShading* meshes = nullptr;
  std::vector<Light> lights;
  float ambient[3] = {0, 0, 0};
  float background[3] = {0, 0, 0};
  bool shadows = true;
  bool mipmapping = true;
  // Non-null: direct light from the baked lightmaps (shadows off, exact_lighting off).
  const Lightmaps* lightmaps = nullptr;
  // Grey radiance (StereoRenderer::grey_radiance()): only channel 0 of a sum is written, the
  // albedo's luminance (Texture::SampleGrey) times the irradiance's channel 0, which is every
  // channel when the lighting is grey; background[0] holds the background's luminance.
  bool grey = false;
};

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

#if defined(__AVX2__) && !defined(LOOPBENCH_SIM_AVX512)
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

// One float field of eight structs laid out `stride` floats apart, at `index` (in structs):
// a broadcast when every lane has the same index (the usual case: a 4x4 block on one
// triangle), else eight scalar loads (faster than vgatherdps on the AMD Zen machines measured).
struct FieldGather {
  const float* base;
  bool uniform;
  alignas(32) int offset[8];  // index * stride, in floats; only offset[0] when uniform
  FieldGather(const void* structs, __m256i index, int stride) : base(static_cast<const float*>(structs)) {
    const int first = _mm256_cvtsi256_si32(index);
    uniform = _mm256_movemask_epi8(_mm256_cmpeq_epi32(index, _mm256_set1_epi32(first))) == -1;
    if (uniform) {
      offset[0] = first * stride;
    } else {
      _mm256_store_si256(reinterpret_cast<__m256i*>(offset), _mm256_mullo_epi32(index, _mm256_set1_epi32(stride)));
    }
  }
  __m256 Float(int field) const {
    if (uniform) return _mm256_broadcast_ss(base + offset[0] + field);
    const float* b = base + field;
    return _mm256_setr_ps(b[offset[0]], b[offset[1]], b[offset[2]], b[offset[3]], b[offset[4]], b[offset[5]],
                          b[offset[6]], b[offset[7]]);
  }
  __m256i Int(int field) const { return _mm256_castps_si256(Float(field)); }
};

// ShadePacket() for baked lighting (shader.lightmaps set) in eight-lane SIMD over the
// structure-of-arrays hit data. Each half packet is shaded once per distinct mesh among its hit
// lanes (usually one): the lanes of other meshes borrow a hit of this mesh so that every lane
// computes valid values, and only this mesh's lanes keep the result. Lane by lane the same
// operations in the same order as ShadePacket(), so the same bits. kGrey: shader.grey (channel
// 0 only).
template <bool kGrey>
void ShadeBakedPacketAvx2(const Shader& shader, const RTCRayHit16& packet, const int* valid,
                          float footprint_per_depth, float (*sum)[kPacketSize]) {
  constexpr int kChannels = kGrey ? 1 : 3;
  const RTCRay16& ray = packet.ray;
  const RTCHit16& hit = packet.hit;
  static_assert(sizeof(TriangleShading) == 10 * sizeof(float), "TriangleShading: 10 packed floats");
  static_assert(sizeof(TriangleLightmap) % sizeof(float) == 0, "TriangleLightmap: whole floats");
  constexpr int kMapStride = static_cast<int>(sizeof(TriangleLightmap) / sizeof(float));
  constexpr int kNu = static_cast<int>(offsetof(TriangleLightmap, nu) / sizeof(float));
  constexpr int kNv = static_cast<int>(offsetof(TriangleLightmap, nv) / sizeof(float));
  constexpr int kMaxI = static_cast<int>(offsetof(TriangleLightmap, max_i) / sizeof(float));
  constexpr int kMaxJ = static_cast<int>(offsetof(TriangleLightmap, max_j) / sizeof(float));
  constexpr int kFront = static_cast<int>(offsetof(TriangleLightmap, front_index) / sizeof(float));
  constexpr int kBack = static_cast<int>(offsetof(TriangleLightmap, back_index) / sizeof(float));
  const float* lightmap_floats = shader.lightmaps->texel_floats();
  const LightmapTexel& ambient = shader.lightmaps->ambient();
  const __m256 zero = _mm256_setzero_ps(), one = _mm256_set1_ps(1.0f);
  const __m256 abs_mask = _mm256_castsi256_ps(_mm256_set1_epi32(0x7FFFFFFF));

  for (int h = 0; h < kPacketSize; h += 8) {
    const __m256i geom8 = _mm256_load_si256(reinterpret_cast<const __m256i*>(hit.geomID + h));
    const __m256i lane_valid = _mm256_xor_si256(
        _mm256_cmpeq_epi32(_mm256_load_si256(reinterpret_cast<const __m256i*>(valid + h)), _mm256_setzero_si256()),
        _mm256_set1_epi32(-1));
    const __m256i is_hit = _mm256_andnot_si256(
        _mm256_cmpeq_epi32(geom8, _mm256_set1_epi32(static_cast<int>(RTC_INVALID_GEOMETRY_ID))), lane_valid);
    int remaining = _mm256_movemask_ps(_mm256_castsi256_ps(is_hit));
    const int misses = _mm256_movemask_ps(_mm256_castsi256_ps(lane_valid)) & ~remaining;
    for (int k = 0; k < 8; ++k) {
      if ((misses >> k) & 1) {
        for (int c = 0; c < kChannels; ++c) sum[c][h + k] += shader.background[c];
      }
    }
    __m256 result[3] = {zero, zero, zero};
    while (remaining != 0) {
      const int first = __builtin_ctz(static_cast<unsigned>(remaining));
      const unsigned geom = hit.geomID[h + first];
      const __m256i mine_i = _mm256_and_si256(_mm256_cmpeq_epi32(geom8, _mm256_set1_epi32(static_cast<int>(geom))), is_hit);
      const __m256 mine = _mm256_castsi256_ps(mine_i);
      remaining &= ~_mm256_movemask_ps(mine);
      const MeshShading& mesh = shader.meshes[geom];
      const Texture* texture = mesh.albedo;
      if (texture == nullptr) continue;  // albedo 0: adds nothing
      // Other lanes borrow lane `first`'s hit.
      auto own = [&](const float* values) {
        return _mm256_blendv_ps(_mm256_set1_ps(values[h + first]), _mm256_load_ps(values + h), mine);
      };
      const __m256i prim = _mm256_blendv_epi8(_mm256_set1_epi32(static_cast<int>(hit.primID[h + first])),
                                              _mm256_load_si256(reinterpret_cast<const __m256i*>(hit.primID + h)), mine_i);
      const FieldGather tri(mesh.triangles, prim, 10);
      const __m256 u = own(hit.u), v = own(hit.v);
      const __m256 dx = own(ray.dir_x), dy = own(ray.dir_y), dz = own(ray.dir_z), t = own(ray.tfar);
      const __m256 nx = tri.Float(0), ny = tri.Float(1), nz = tri.Float(2), texels_per_m = tri.Float(3);
      const __m256 tex_u = _mm256_add_ps(_mm256_add_ps(tri.Float(4), _mm256_mul_ps(u, tri.Float(6))),
                                         _mm256_mul_ps(v, tri.Float(8)));
      const __m256 tex_v = _mm256_add_ps(_mm256_add_ps(tri.Float(5), _mm256_mul_ps(u, tri.Float(7))),
                                         _mm256_mul_ps(v, tri.Float(9)));
      const __m256 dir_length = _mm256_sqrt_ps(
          _mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(dx, dx), _mm256_mul_ps(dy, dy)), _mm256_mul_ps(dz, dz)));
      const __m256 n_dot_d =
          _mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(nx, dx), _mm256_mul_ps(ny, dy)), _mm256_mul_ps(nz, dz));
      const __m256 back = _mm256_cmp_ps(n_dot_d, zero, _CMP_GT_OQ);
      const __m256 cos_incidence = _mm256_div_ps(_mm256_and_ps(n_dot_d, abs_mask), dir_length);
      const __m256 texels = _mm256_div_ps(
          _mm256_mul_ps(_mm256_mul_ps(t, _mm256_set1_ps(footprint_per_depth)), texels_per_m),
          _mm256_max_ps(cos_incidence, _mm256_set1_ps(kMinFootprintCos)));
      __m256 lod = zero;
      if (shader.mipmapping) lod = _mm256_and_ps(_mm256_cmp_ps(texels, zero, _CMP_GT_OQ), FastLog2x8(texels));
      __m256 albedo[3];
      if constexpr (kGrey) {
        if (!texture->SampleGrey8(tex_u, tex_v, lod, &albedo[0])) {
          alignas(32) float uu[8], vv[8], ll[8], grey[8];
          _mm256_store_ps(uu, tex_u);
          _mm256_store_ps(vv, tex_v);
          _mm256_store_ps(ll, lod);
          for (int k = 0; k < 8; ++k) grey[k] = texture->SampleGrey(uu[k], vv[k], ll[k]);
          albedo[0] = _mm256_load_ps(grey);
        }
      } else if (!texture->Sample8(tex_u, tex_v, lod, &albedo[0], &albedo[1], &albedo[2])) {
        alignas(32) float uu[8], vv[8], ll[8], rgb[3][8];
        _mm256_store_ps(uu, tex_u);
        _mm256_store_ps(vv, tex_v);
        _mm256_store_ps(ll, lod);
        for (int k = 0; k < 8; k += 4) texture->Sample4(uu + k, vv + k, ll + k, rgb[0] + k, rgb[1] + k, rgb[2] + k);
        for (int c = 0; c < 3; ++c) albedo[c] = _mm256_load_ps(rgb[c]);
      }

      // Lightmap: bilinear on the side the ray sees, ambient where that side has no grid.
      const FieldGather map(shader.lightmaps->mesh(static_cast<int>(geom)), prim, kMapStride);
      const __m256i grid = _mm256_castps_si256(_mm256_blendv_ps(map.Float(kFront), map.Float(kBack), back));
      const __m256i has_grid = _mm256_cmpgt_epi32(grid, _mm256_set1_epi32(-1));
      const __m256 x = _mm256_mul_ps(_mm256_min_ps(_mm256_max_ps(u, zero), one), map.Float(kMaxI));
      const __m256 y = _mm256_mul_ps(_mm256_min_ps(_mm256_max_ps(v, zero), one), map.Float(kMaxJ));
      const __m256i nu = map.Int(kNu), two = _mm256_set1_epi32(2);
      const __m256i i = _mm256_min_epi32(_mm256_cvttps_epi32(x), _mm256_sub_epi32(nu, two));
      const __m256i j = _mm256_min_epi32(_mm256_cvttps_epi32(y), _mm256_sub_epi32(map.Int(kNv), two));
      const __m256 tx = _mm256_sub_ps(x, _mm256_cvtepi32_ps(i)), ty = _mm256_sub_ps(y, _mm256_cvtepi32_ps(j));
      // Lane by lane (16-byte loads of all channels beat gathers of one channel at a time):
      // the bilinear blend of Lightmaps::Fetch(), then transposed to one vector per channel.
      alignas(32) int cell[8], row[8];
      alignas(32) float wx[8], wy[8];
      _mm256_store_si256(reinterpret_cast<__m256i*>(cell),
                         _mm256_add_epi32(grid, _mm256_add_epi32(_mm256_mullo_epi32(j, nu), i)));
      _mm256_store_si256(reinterpret_cast<__m256i*>(row), nu);
      _mm256_store_ps(wx, tx);
      _mm256_store_ps(wy, ty);
      const int with_grid = _mm256_movemask_ps(_mm256_castsi256_ps(has_grid));
      __m128 e4[8];
      const __m128 ambient4 = _mm_load_ps(&ambient.r);
      for (int k = 0; k < 8; ++k) {
        if (!((with_grid >> k) & 1)) {
          e4[k] = ambient4;
          continue;
        }
        const float* row0 = lightmap_floats + 4 * static_cast<std::ptrdiff_t>(cell[k]);
        const float* row1 = row0 + 4 * static_cast<std::ptrdiff_t>(row[k]);
        const __m128 sx = _mm_set1_ps(wx[k]), sy = _mm_set1_ps(wy[k]);
        const __m128 a = _mm_load_ps(row0), b = _mm_load_ps(row0 + 4);
        const __m128 c = _mm_load_ps(row1), d = _mm_load_ps(row1 + 4);
        const __m128 top = _mm_add_ps(a, _mm_mul_ps(_mm_sub_ps(b, a), sx));
        const __m128 bottom = _mm_add_ps(c, _mm_mul_ps(_mm_sub_ps(d, c), sx));
        e4[k] = _mm_add_ps(top, _mm_mul_ps(_mm_sub_ps(bottom, top), sy));
      }
      _MM_TRANSPOSE4_PS(e4[0], e4[1], e4[2], e4[3]);
      _MM_TRANSPOSE4_PS(e4[4], e4[5], e4[6], e4[7]);
      for (int c = 0; c < kChannels; ++c) {
        const __m256 e = _mm256_set_m128(e4[4 + c], e4[c]);
        result[c] = _mm256_blendv_ps(result[c], _mm256_mul_ps(albedo[c], e), mine);
      }
    }
    // Lanes without a textured hit add +0, which leaves the sum's bits unchanged.
    for (int c = 0; c < kChannels; ++c) _mm256_store_ps(sum[c] + h, _mm256_add_ps(_mm256_load_ps(sum[c] + h), result[c]));
  }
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

// Per-lane fields of a table of structs (`stride` floats apart) indexed by a key vector, as one
// vector per field: one masked broadcast per distinct key among the lanes (a 4x4 block usually
// lies on one to three triangles), which beats a gather per field.
template <int kFields>
struct DistinctGather {
  __m512 field[kFields];
  DistinctGather(const float* structs, int stride, const int* field_offsets, __m512i key, __mmask16 lanes, int first) {
    int k = _mm512_cvtsi512_si32(_mm512_maskz_compress_epi32(static_cast<__mmask16>(1u << first), key));
    const float* s = structs + static_cast<std::ptrdiff_t>(k) * stride;
    for (int f = 0; f < kFields; ++f) field[f] = _mm512_set1_ps(s[field_offsets[f]]);
    __mmask16 todo = lanes & _mm512_cmpneq_epi32_mask(key, _mm512_set1_epi32(k));
    while (todo != 0) {
      k = _mm512_cvtsi512_si32(_mm512_maskz_compress_epi32(todo, key));
      const __mmask16 same = _mm512_mask_cmpeq_epi32_mask(todo, key, _mm512_set1_epi32(k));
      todo &= static_cast<__mmask16>(~same);
      s = structs + static_cast<std::ptrdiff_t>(k) * stride;
      for (int f = 0; f < kFields; ++f) field[f] = _mm512_mask_mov_ps(field[f], same, _mm512_set1_ps(s[field_offsets[f]]));
    }
  }
};

// The lanes of a packet that hit something, and the packet's sums with the background added to
// the valid lanes that missed (kChannels of them: 1 for grey radiance).
template <int kChannels>
struct PacketLanes16 {
  __m512i geom;
  __mmask16 is_hit = 0;
  __m512 total[3];
  PacketLanes16(const Shader& shader, const RTCHit16& hit, const int* valid, float (*sum)[kPacketSize]) {
    geom = _mm512_load_si512(hit.geomID);
    const __mmask16 lane_valid = _mm512_test_epi32_mask(_mm512_loadu_si512(valid), _mm512_loadu_si512(valid));
    is_hit =
        _mm512_mask_cmpneq_epi32_mask(lane_valid, geom, _mm512_set1_epi32(static_cast<int>(RTC_INVALID_GEOMETRY_ID)));
    const __mmask16 misses = lane_valid & static_cast<__mmask16>(~is_hit);
    for (int c = 0; c < kChannels; ++c) {
      total[c] = _mm512_loadu_ps(sum[c]);
      total[c] = _mm512_mask_add_ps(total[c], misses, total[c], _mm512_set1_ps(shader.background[c]));
    }
  }
  // Calls visit(mesh, mine, first) once per distinct textured mesh among the hit lanes: `mine`
  // its lanes, `first` the lowest of them. Meshes without albedo add nothing and are skipped.
  template <class Visit>
  void ForEachTexturedMesh(const Shader& shader, const RTCHit16& hit, Visit&& visit) const {
    __mmask16 remaining = is_hit;
    while (remaining != 0) {
      const int first = __builtin_ctz(remaining);
      const __mmask16 mine =
          _mm512_mask_cmpeq_epi32_mask(is_hit, geom, _mm512_set1_epi32(static_cast<int>(hit.geomID[first])));
      remaining &= static_cast<__mmask16>(~mine);
      const MeshShading& mesh = shader.meshes[hit.geomID[first]];
      if (mesh.albedo != nullptr) visit(mesh, mine, first);
    }
  }
};

// The surface seen by the lanes `mine` of a packet, all on one textured mesh: the ray, the
// triangle's geometric normal and the albedo, as ShadePacket() computes them lane by lane. The
// other lanes borrow lane `first`'s hit, so that every lane holds valid values.
template <bool kGrey>
struct MeshSurface16 {
  __mmask16 mine;
  int first;
  __m512i prim;
  __m512 u, v;
  __m512 direction[3];  // of the ray, unnormalised
  __m512 t;             // hit distance in ray directions (the z-depth)
  __m512 normal[3];     // geometric, not yet facing the ray
  __mmask16 back = 0;   // the ray sees the side against the normal
  __m512 texture_u, texture_v, lod;  // where the albedo is sampled
  __m512 albedo[3];     // 1 channel (albedo[0], the luminance) when kGrey; set by SampleAlbedo()

  // One float per lane of a packet field: lane `first`'s in the lanes not `mine`.
  __m512 Own(const float* values) const { return _mm512_mask_loadu_ps(_mm512_set1_ps(values[first]), mine, values); }

  // Leaves albedo to SampleAlbedo(), so that a caller can sample the texture last: its gathers'
  // latency then overlaps with the packets shaded after this one.
  MeshSurface16(const Shader& shader, const RTCRayHit16& packet, const MeshShading& mesh, __mmask16 mine_in,
                int first_in, float footprint_per_depth)
      : mine(mine_in), first(first_in) {
    static const int kTriangleFields[10] = {0, 1, 2, 3, 4, 5, 6, 7, 8, 9};
    const RTCRay16& ray = packet.ray;
    const RTCHit16& hit = packet.hit;
    const __m512 zero = _mm512_setzero_ps();
    prim = _mm512_mask_mov_epi32(_mm512_set1_epi32(static_cast<int>(hit.primID[first])), mine,
                                 _mm512_load_si512(hit.primID));
    const DistinctGather<10> tri(reinterpret_cast<const float*>(mesh.triangles), 10, kTriangleFields, prim, mine, first);
    u = Own(hit.u);
    v = Own(hit.v);
    direction[0] = Own(ray.dir_x);
    direction[1] = Own(ray.dir_y);
    direction[2] = Own(ray.dir_z);
    t = Own(ray.tfar);
    for (int a = 0; a < 3; ++a) normal[a] = tri.field[a];
    const __m512 dx = direction[0], dy = direction[1], dz = direction[2];
    const __m512 tex_u =
        _mm512_add_ps(_mm512_add_ps(tri.field[4], _mm512_mul_ps(u, tri.field[6])), _mm512_mul_ps(v, tri.field[8]));
    const __m512 tex_v =
        _mm512_add_ps(_mm512_add_ps(tri.field[5], _mm512_mul_ps(u, tri.field[7])), _mm512_mul_ps(v, tri.field[9]));
    const __m512 dir_length = _mm512_sqrt_ps(
        _mm512_add_ps(_mm512_add_ps(_mm512_mul_ps(dx, dx), _mm512_mul_ps(dy, dy)), _mm512_mul_ps(dz, dz)));
    const __m512 n_dot_d = _mm512_add_ps(
        _mm512_add_ps(_mm512_mul_ps(normal[0], dx), _mm512_mul_ps(normal[1], dy)), _mm512_mul_ps(normal[2], dz));
    back = _mm512_cmp_ps_mask(n_dot_d, zero, _CMP_GT_OQ);
    const __m512 cos_incidence = _mm512_div_ps(_mm512_abs_ps(n_dot_d), dir_length);
    // t is the z-depth (unnormalised rays), so t * footprint_per_depth is the sample's width on
    // a surface facing the camera; tilting the surface stretches it by 1 / cos.
    const __m512 texels =
        _mm512_div_ps(_mm512_mul_ps(_mm512_mul_ps(t, _mm512_set1_ps(footprint_per_depth)), tri.field[3]),
                      _mm512_max_ps(_mm512_set1_ps(kMinFootprintCos), cos_incidence));
    lod = zero;
    if (shader.mipmapping) lod = _mm512_maskz_mov_ps(_mm512_cmp_ps_mask(texels, zero, _CMP_GT_OQ), FastLog2x16(texels));
    texture_u = tex_u;
    texture_v = tex_v;
  }

  // Fills albedo from the texture at (texture_u, texture_v, lod).
  void SampleAlbedo(const MeshShading& mesh) {
    if constexpr (kGrey) {
      albedo[0] = mesh.albedo->SampleGrey16(texture_u, texture_v, lod);
    } else {
      mesh.albedo->Sample16(texture_u, texture_v, lod, &albedo[0], &albedo[1], &albedo[2]);
    }
  }
};

// ShadeBakedPacketAvx2() on all sixteen lanes at once: lane by lane the same operations in
// the same order (so the same bits as ShadePacket()), with the lightmap cells fetched once per
// distinct cell among the lanes instead of once per lane. kGrey: shader.grey (one channel).
template <bool kGrey>
void ShadeBakedPacketAvx512(const Shader& shader, const RTCRayHit16& packet, const int* valid,
                            float footprint_per_depth, float (*sum)[kPacketSize]) {
  constexpr int kChannels = kGrey ? 1 : 3;
  static_assert(sizeof(TriangleShading) == 10 * sizeof(float), "TriangleShading: 10 packed floats");
  static_assert(sizeof(TriangleLightmap) % sizeof(float) == 0, "TriangleLightmap: whole floats");
  constexpr int kMapStride = static_cast<int>(sizeof(TriangleLightmap) / sizeof(float));
  static const int kMapFields[6] = {
      static_cast<int>(offsetof(TriangleLightmap, nu) / sizeof(float)),
      static_cast<int>(offsetof(TriangleLightmap, nv) / sizeof(float)),
      static_cast<int>(offsetof(TriangleLightmap, max_i) / sizeof(float)),
      static_cast<int>(offsetof(TriangleLightmap, max_j) / sizeof(float)),
      static_cast<int>(offsetof(TriangleLightmap, front_index) / sizeof(float)),
      static_cast<int>(offsetof(TriangleLightmap, back_index) / sizeof(float))};
  const float* lightmap_floats = shader.lightmaps->texel_floats();
  const float* lightmap_red = shader.lightmaps->red_floats();  // the grey irradiance (kGrey)
  const LightmapTexel& ambient = shader.lightmaps->ambient();
  const __m512 zero = _mm512_setzero_ps(), one = _mm512_set1_ps(1.0f);

  PacketLanes16<kChannels> lanes(shader, packet.hit, valid, sum);
  __m512 result[3] = {zero, zero, zero};
  lanes.ForEachTexturedMesh(shader, packet.hit, [&](const MeshShading& mesh, __mmask16 mine, int first) {
    const int geom = static_cast<int>(packet.hit.geomID[first]);
    // The texture last (SampleAlbedo() below): measured 1.61 -> 1.54 render / trace on the office,
    // as the gathers' latency then overlaps with the work after it instead of the lightmap.
    MeshSurface16<kGrey> surface(shader, packet, mesh, mine, first, footprint_per_depth);
    const __m512i prim = surface.prim;
    const __m512 u = surface.u, v = surface.v;
    const __mmask16 back = surface.back;
    const __m512* albedo = surface.albedo;

    // Lightmap: bilinear on the side the ray sees, ambient where that side has no grid.
    const DistinctGather<6> map(reinterpret_cast<const float*>(shader.lightmaps->mesh(geom)),
                                kMapStride, kMapFields, prim, mine, first);
    const __m512i nu = _mm512_castps_si512(map.field[0]), nv = _mm512_castps_si512(map.field[1]);
    const __m512i grid = _mm512_castps_si512(_mm512_mask_blend_ps(back, map.field[4], map.field[5]));
    const __mmask16 with_grid = _mm512_mask_cmpgt_epi32_mask(mine, grid, _mm512_set1_epi32(-1));
    const __m512 x = _mm512_mul_ps(_mm512_min_ps(_mm512_max_ps(u, zero), one), map.field[2]);
    const __m512 y = _mm512_mul_ps(_mm512_min_ps(_mm512_max_ps(v, zero), one), map.field[3]);
    const __m512i two = _mm512_set1_epi32(2);
    const __m512i i = _mm512_min_epi32(_mm512_cvttps_epi32(x), _mm512_sub_epi32(nu, two));
    const __m512i j = _mm512_min_epi32(_mm512_cvttps_epi32(y), _mm512_sub_epi32(nv, two));
    const __m512 tx = _mm512_sub_ps(x, _mm512_cvtepi32_ps(i)), ty = _mm512_sub_ps(y, _mm512_cvtepi32_ps(j));
    const __m512i cell = _mm512_add_epi32(grid, _mm512_add_epi32(_mm512_mullo_epi32(j, nu), i));
    // The four samples of each lane's cell, per channel: broadcast once per distinct cell.
    __m512 corner[4][3];
    for (int k = 0; k < 4; ++k) {
      for (int c = 0; c < kChannels; ++c) corner[k][c] = _mm512_set1_ps((&ambient.r)[c]);
    }
    __mmask16 todo = with_grid;
    if constexpr (kGrey) {
      if (todo != 0) {
        // The lanes whose cell lies within one cell of the first lane's on the same grid (a
        // 4x4 block on one triangle: all of them, mostly) read their four samples from the 4 x 4
        // window of samples around that cell, one register, by permutes: no loop whose trip
        // count (one, two or four cells) the branch predictor cannot guess. A second window
        // serves the next remaining lane's grid (a block across a quad's diagonal: the other
        // triangle); what is left gathers its samples. Both measured faster than the loop
        // below, which RGB keeps (office render / trace 1.45 -> 1.42 for the second window).
        auto window_pass = [&] {
          auto first_of = [&](__m512i values) { return _mm512_cvtsi512_si32(_mm512_maskz_compress_epi32(todo, values)); };
          const int grid0 = first_of(grid), nu0 = first_of(nu), i0 = first_of(i), j0 = first_of(j);
          const __m512i two_i = _mm512_set1_epi32(2);
          const __m512i di = _mm512_add_epi32(_mm512_sub_epi32(i, _mm512_set1_epi32(i0)), _mm512_set1_epi32(1));
          const __m512i dj = _mm512_add_epi32(_mm512_sub_epi32(j, _mm512_set1_epi32(j0)), _mm512_set1_epi32(1));
          const __mmask16 in_window = _mm512_mask_cmpeq_epi32_mask(todo, grid, _mm512_set1_epi32(grid0)) &
                                      _mm512_cmple_epu32_mask(di, two_i) & _mm512_cmple_epu32_mask(dj, two_i);
          const float* top_left = lightmap_red + grid0 + static_cast<std::ptrdiff_t>(j0 - 1) * nu0 + (i0 - 1);
          __m512 window = _mm512_castps128_ps512(_mm_loadu_ps(top_left));
          window = _mm512_insertf32x4(window, _mm_loadu_ps(top_left + nu0), 1);
          window = _mm512_insertf32x4(window, _mm_loadu_ps(top_left + 2 * nu0), 2);
          window = _mm512_insertf32x4(window, _mm_loadu_ps(top_left + 3 * nu0), 3);
          const __m512i at = _mm512_add_epi32(_mm512_slli_epi32(dj, 2), di);
          const int corner_step[4] = {0, 1, 4, 5};
          for (int k = 0; k < 4; ++k) {
            const __m512 sample = _mm512_permutexvar_ps(_mm512_add_epi32(at, _mm512_set1_epi32(corner_step[k])), window);
            corner[k][0] = _mm512_mask_mov_ps(corner[k][0], in_window, sample);
          }
          todo &= static_cast<__mmask16>(~in_window);
        };
        window_pass();
        if (todo != 0) window_pass();
        if (todo != 0) {
          const __m512i one_i = _mm512_set1_epi32(1);
          const __m512i next_row = _mm512_add_epi32(cell, nu);
          const __m512i sample_index[4] = {cell, _mm512_add_epi32(cell, one_i), next_row,
                                           _mm512_add_epi32(next_row, one_i)};
          for (int k = 0; k < 4; ++k) {
            corner[k][0] = _mm512_mask_i32gather_ps(corner[k][0], todo, sample_index[k], lightmap_red, 4);
          }
          todo = 0;
        }
      }
    }
    while (todo != 0) {
      // The first remaining lane's cell and row length, kept in registers (compress, not a
      // store and reload, which stalls on store forwarding).
      const int first_cell = _mm512_cvtsi512_si32(_mm512_maskz_compress_epi32(todo, cell));
      const int first_row = _mm512_cvtsi512_si32(_mm512_maskz_compress_epi32(todo, nu));
      const __mmask16 same = _mm512_mask_cmpeq_epi32_mask(todo, cell, _mm512_set1_epi32(first_cell));
      todo &= static_cast<__mmask16>(~same);
      const float* row0 = lightmap_floats + 4 * static_cast<std::ptrdiff_t>(first_cell);
      const float* row1 = row0 + 4 * static_cast<std::ptrdiff_t>(first_row);
      const float* samples[4] = {row0, row0 + 4, row1, row1 + 4};
      for (int k = 0; k < 4; ++k) {
        for (int c = 0; c < kChannels; ++c) {
          corner[k][c] = _mm512_mask_mov_ps(corner[k][c], same, _mm512_set1_ps(samples[k][c]));
        }
      }
    }
    surface.SampleAlbedo(mesh);
    for (int c = 0; c < kChannels; ++c) {
      const __m512 top = _mm512_add_ps(corner[0][c], _mm512_mul_ps(_mm512_sub_ps(corner[1][c], corner[0][c]), tx));
      const __m512 bottom = _mm512_add_ps(corner[2][c], _mm512_mul_ps(_mm512_sub_ps(corner[3][c], corner[2][c]), tx));
      __m512 e = _mm512_add_ps(top, _mm512_mul_ps(_mm512_sub_ps(bottom, top), ty));
      e = _mm512_mask_blend_ps(with_grid, _mm512_set1_ps((&ambient.r)[c]), e);
      result[c] = _mm512_mask_mul_ps(result[c], mine, albedo[c], e);
    }
  });
  // Lanes without a textured hit add +0, which leaves the sum's bits unchanged.
  for (int c = 0; c < kChannels; ++c) _mm512_storeu_ps(sum[c], _mm512_add_ps(lanes.total[c], result[c]));
}

// StoreBlock() of grey radiance (channel 0 of the sum): per row four floats and four depths
// (none when rows.depth is null).
void StoreGreyBlock(const float* sum, const float* depth, const int* valid, float inv_count, int bx,
                    const BlockRows& rows) {
  const __m512 grey = _mm512_mul_ps(_mm512_loadu_ps(sum), _mm512_set1_ps(inv_count));
  alignas(64) float scaled[kPacketSize];
  _mm512_store_ps(scaled, grey);
  const __mmask16 lane_valid = _mm512_test_epi32_mask(_mm512_loadu_si512(valid), _mm512_loadu_si512(valid));
  for (int row = 0; row < kPacketSide; ++row) {
    const __mmask8 row_valid = static_cast<__mmask8>((lane_valid >> (kPacketSide * row)) & 0xFu);
    if (row_valid == 0) continue;
    const int p = kPacketSide * row;
    _mm_mask_storeu_ps(rows.Radiance(row) + bx, row_valid, _mm_load_ps(scaled + p));
    if (rows.depth != nullptr) _mm_mask_storeu_ps(rows.Depth(row) + bx, row_valid, _mm_loadu_ps(depth + p));
  }
}

// The 4x4 block's radiance (sum times inv_count) and depth into `rows` (a tile's strip) at
// column bx: per row four pixels of interleaved R, G, B (12 floats) in one masked store, and
// four depths.
void StoreBlock(const float (*sum)[kPacketSize], const float* depth, const int* valid, float inv_count, int bx,
                const BlockRows& rows) {
  const __m512 scale = _mm512_set1_ps(inv_count);
  const __m512 r = _mm512_mul_ps(_mm512_loadu_ps(sum[0]), scale);
  const __m512 g = _mm512_mul_ps(_mm512_loadu_ps(sum[1]), scale);
  const __m512 b = _mm512_mul_ps(_mm512_loadu_ps(sum[2]), scale);
  const __mmask16 lane_valid = _mm512_test_epi32_mask(_mm512_loadu_si512(valid), _mm512_loadu_si512(valid));
  for (int row = 0; row < kPacketSide; ++row) {
    const unsigned row_valid = (lane_valid >> (kPacketSide * row)) & 0xFu;
    if (row_valid == 0) continue;
    // Element 3k + c of the row is channel c of pixel k: from r and g first (index < 16: r,
    // else g), then b (index >= 16) merged in.
    const int p = kPacketSide * row;
    const __m512i rg = _mm512_setr_epi32(p, p + 16, 0, p + 1, p + 17, 0, p + 2, p + 18, 0, p + 3, p + 19, 0, 0, 0, 0, 0);
    const __m512i with_b =
        _mm512_setr_epi32(0, 1, p + 16, 3, 4, p + 17, 6, 7, p + 18, 9, 10, p + 19, 12, 13, 14, 15);
    const __m512 pixels = _mm512_permutex2var_ps(_mm512_permutex2var_ps(r, rg, g), with_b, b);
    __mmask16 store = 0;
    for (int k = 0; k < kPacketSide; ++k) {
      if ((row_valid >> k) & 1u) store |= static_cast<__mmask16>(0x7u << (3 * k));
    }
    _mm512_mask_storeu_ps(rows.Radiance(row) + 3 * bx, store, pixels);
    if (rows.depth != nullptr) {
      _mm_mask_storeu_ps(rows.Depth(row) + bx, static_cast<__mmask8>(row_valid), _mm_loadu_ps(depth + p));
    }
  }
}
#endif

#if defined(LOOPBENCH_SIM_AVX512)
// ShadePacket() with exact lighting from every point light (shadow rays when shader.shadows),
// on all sixteen lanes at once: the surface of each lane per distinct mesh as in
// ShadeBakedPacketAvx512(), then every light for all lanes together. Lane by lane the same
// operations in the same order as ShadePacket() (std::max(a, b) as _mm512_max_ps(b, a)), so the
// same bits.
template <bool kGrey>
void ShadeExactPacketAvx512(const Shader& shader, const RTCRayHit16& packet, const int* valid,
                            float footprint_per_depth, float (*sum)[kPacketSize]) {
  constexpr int kChannels = kGrey ? 1 : 3;
  const RTCRay16& ray = packet.ray;
  const __m512 zero = _mm512_setzero_ps(), one = _mm512_set1_ps(1.0f);

  PacketLanes16<kChannels> lanes(shader, packet.hit, valid, sum);
  __m512* total = lanes.total;
  if (lanes.is_hit == 0) {
    for (int c = 0; c < kChannels; ++c) _mm512_storeu_ps(sum[c], total[c]);
    return;
  }
  // Per lane: the normal facing the ray, the hit point and the albedo (0 off textured hits).
  __m512 normal[3] = {zero, zero, zero}, point[3] = {zero, zero, zero}, albedo[3] = {zero, zero, zero};
  __mmask16 textured = 0;
  const __m512 t_all = _mm512_maskz_mov_ps(lanes.is_hit, _mm512_load_ps(ray.tfar));  // tfar is +inf on a miss
  lanes.ForEachTexturedMesh(shader, packet.hit, [&](const MeshShading& mesh, __mmask16 mine, int first) {
    textured |= mine;
    MeshSurface16<kGrey> surface(shader, packet, mesh, mine, first, footprint_per_depth);
    surface.SampleAlbedo(mesh);
    const __m512 flip = _mm512_mask_blend_ps(surface.back, one, _mm512_set1_ps(-1.0f));  // face the ray
    const float* origin[3] = {ray.org_x, ray.org_y, ray.org_z};
    for (int a = 0; a < 3; ++a) {
      normal[a] = _mm512_mask_mov_ps(normal[a], mine, _mm512_mul_ps(surface.normal[a], flip));
      point[a] = _mm512_mask_mov_ps(point[a], mine,
                                    _mm512_add_ps(surface.Own(origin[a]), _mm512_mul_ps(surface.t, surface.direction[a])));
    }
    for (int c = 0; c < kChannels; ++c) albedo[c] = _mm512_mask_mov_ps(albedo[c], mine, surface.albedo[c]);
  });
  if (textured == 0) {
    for (int c = 0; c < kChannels; ++c) _mm512_storeu_ps(sum[c], total[c]);
    return;
  }

  __m512 irradiance[3];
  for (int c = 0; c < kChannels; ++c) irradiance[c] = _mm512_set1_ps(shader.ambient[c]);
  // Shadow rays start off the surface by kShadowOffset of the hit distance, at least 0.1 mm.
  const __m512 offset = _mm512_mul_ps(_mm512_set1_ps(kShadowOffset), _mm512_max_ps(t_all, one));
  __m512 shadow_origin[3];
  for (int a = 0; a < 3; ++a) shadow_origin[a] = _mm512_add_ps(point[a], _mm512_mul_ps(offset, normal[a]));
  for (const Light& light : shader.lights) {
    __m512 to_light[3];
    for (int a = 0; a < 3; ++a) to_light[a] = _mm512_sub_ps(_mm512_set1_ps(light.position[a]), point[a]);
    const __m512 distance2 = _mm512_add_ps(
        _mm512_add_ps(_mm512_mul_ps(to_light[0], to_light[0]), _mm512_mul_ps(to_light[1], to_light[1])),
        _mm512_mul_ps(to_light[2], to_light[2]));
    const __m512 distance = _mm512_sqrt_ps(distance2);
    const __m512 n_dot_l = _mm512_add_ps(
        _mm512_add_ps(_mm512_mul_ps(normal[0], to_light[0]), _mm512_mul_ps(normal[1], to_light[1])),
        _mm512_mul_ps(normal[2], to_light[2]));
    // cos / d^2 with the unnormalised vector: (n . l) / (|l| d^2); 0 for a surface facing away.
    __m512 weight = _mm512_maskz_mov_ps(
        textured, _mm512_div_ps(_mm512_max_ps(zero, n_dot_l), _mm512_mul_ps(distance2, distance)));
    const __mmask16 facing = _mm512_cmp_ps_mask(weight, zero, _CMP_GT_OQ);
    if (facing == 0) continue;  // adds +0 to every lane
    if (shader.shadows) {
      alignas(64) int shadow_valid[kPacketSize];
      RTCRay16 shadow_ray;
      _mm512_store_si512(shadow_valid, _mm512_maskz_mov_epi32(facing, _mm512_set1_epi32(-1)));
      _mm512_store_ps(shadow_ray.org_x, shadow_origin[0]);
      _mm512_store_ps(shadow_ray.org_y, shadow_origin[1]);
      _mm512_store_ps(shadow_ray.org_z, shadow_origin[2]);
      // Unnormalised toward the light: the light sits at t = 1; stop just short of it.
      _mm512_store_ps(shadow_ray.dir_x, _mm512_sub_ps(_mm512_set1_ps(light.position[0]), shadow_origin[0]));
      _mm512_store_ps(shadow_ray.dir_y, _mm512_sub_ps(_mm512_set1_ps(light.position[1]), shadow_origin[1]));
      _mm512_store_ps(shadow_ray.dir_z, _mm512_sub_ps(_mm512_set1_ps(light.position[2]), shadow_origin[2]));
      _mm512_store_ps(shadow_ray.tnear, zero);
      _mm512_store_ps(shadow_ray.tfar, _mm512_set1_ps(1.0f - kShadowOffset));
      _mm512_store_ps(shadow_ray.time, zero);
      _mm512_store_si512(shadow_ray.mask, _mm512_set1_epi32(-1));
      _mm512_store_si512(shadow_ray.id, _mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15));
      _mm512_store_si512(shadow_ray.flags, _mm512_setzero_si512());
      RTCIntersectContext context;
      rtcInitIntersectContext(&context);
      context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;  // a 4x4 block's rays toward one light
      rtcOccluded16(shadow_valid, shader.scene, &context, &shadow_ray);
      // Embree sets tfar to -inf when occluded.
      weight = _mm512_mask_mov_ps(weight, _mm512_cmp_ps_mask(_mm512_load_ps(shadow_ray.tfar), zero, _CMP_NGE_UQ), zero);
    }
    for (int c = 0; c < kChannels; ++c) {
      irradiance[c] = _mm512_add_ps(irradiance[c], _mm512_mul_ps(_mm512_set1_ps(light.intensity[c]), weight));
    }
  }
  // Lanes without a textured hit add +0, which leaves the sum's bits unchanged.
  for (int c = 0; c < kChannels; ++c) {
    _mm512_storeu_ps(sum[c], _mm512_mask_add_ps(total[c], textured, total[c], _mm512_mul_ps(albedo[c], irradiance[c])));
  }
}
#endif

// Adds the radiance of the 16 rays of `packet` (after rtcIntersect16) to `sum`.
// `footprint_per_depth` is the width of one sample on a fronto-parallel surface at 1 m depth.
// Laid out as structure-of-arrays over the 16 lanes with branch-free arithmetic, so that the
// compiler vectorises everything but the per-lane table lookups and texture fetches.
void ShadePacket(const Shader& shader, const RTCRayHit16& packet, const int* valid, float footprint_per_depth,
                 float (*sum)[kPacketSize]) {
#if defined(LOOPBENCH_SIM_AVX512)
  if (shader.lightmaps != nullptr) {
    if (shader.grey) {
      ShadeBakedPacketAvx512<true>(shader, packet, valid, footprint_per_depth, sum);
    } else {
      ShadeBakedPacketAvx512<false>(shader, packet, valid, footprint_per_depth, sum);
    }
  } else if (shader.grey) {
    ShadeExactPacketAvx512<true>(shader, packet, valid, footprint_per_depth, sum);
  } else {
    ShadeExactPacketAvx512<false>(shader, packet, valid, footprint_per_depth, sum);
  }
  return;
#elif defined(__AVX2__)
  if (shader.lightmaps != nullptr) {
    if (shader.grey) {
      ShadeBakedPacketAvx2<true>(shader, packet, valid, footprint_per_depth, sum);
    } else {
      ShadeBakedPacketAvx2<false>(shader, packet, valid, footprint_per_depth, sum);
    }
    return;
  }
#endif
  const RTCRay16& ray = packet.ray;
  const RTCHit16& hit = packet.hit;
  alignas(64) float lit[kPacketSize];  // 1 for a lane that hit a surface, else 0
  alignas(64) float nx[kPacketSize], ny[kPacketSize], nz[kPacketSize];
  alignas(64) float texels_per_m[kPacketSize];
  alignas(64) float tex_u[kPacketSize], tex_v[kPacketSize];
  alignas(64) float px[kPacketSize], py[kPacketSize], pz[kPacketSize];
  alignas(64) float lod[kPacketSize];
  alignas(64) float irr_r[kPacketSize], irr_g[kPacketSize], irr_b[kPacketSize];
  alignas(64) float alb_r[kPacketSize], alb_g[kPacketSize], alb_b[kPacketSize];
  const TriangleShading* triangles[kPacketSize];
  const Texture* textures[kPacketSize];
  const TriangleLightmap* lightmaps[kPacketSize];
  bool back[kPacketSize];  // the ray sees the side against the geometric normal
  bool any_hit = false;

  // Gather: the only per-lane table lookups.
  static const TriangleShading kNoTriangle;
  for (int i = 0; i < kPacketSize; ++i) {
    const bool is_hit = valid[i] != 0 && hit.geomID[i] != RTC_INVALID_GEOMETRY_ID;
    lit[i] = is_hit ? 1.0f : 0.0f;
    any_hit |= is_hit;
    const MeshShading* mesh = is_hit ? &shader.meshes[hit.geomID[i]] : nullptr;
    triangles[i] = is_hit ? &mesh->triangles[hit.primID[i]] : &kNoTriangle;
    textures[i] = is_hit ? mesh->albedo : nullptr;
    if (shader.lightmaps != nullptr) lightmaps[i] = is_hit ? shader.lightmaps->mesh(static_cast<int>(hit.geomID[i])) : nullptr;
    if (valid[i] != 0 && !is_hit) {
      for (int c = 0; c < (shader.grey ? 1 : 3); ++c) sum[c][i] += shader.background[c];
    }
  }
  if (!any_hit) return;
  for (int i = 0; i < kPacketSize; ++i) {
    const TriangleShading& triangle = *triangles[i];
    nx[i] = triangle.normal_in_world.x();
    ny[i] = triangle.normal_in_world.y();
    nz[i] = triangle.normal_in_world.z();
    texels_per_m[i] = triangle.texels_per_m;
    const float u = hit.u[i];
    const float v = hit.v[i];
    tex_u[i] = triangle.uv0.x() + u * triangle.uv_du.x() + v * triangle.uv_dv.x();
    tex_v[i] = triangle.uv0.y() + u * triangle.uv_du.y() + v * triangle.uv_dv.y();
  }

  // Geometry: two-sided normal, hit point, mip level.
  alignas(64) float dir_length[kPacketSize];  // squared, then (SqrtPacket) the length of the ray direction
  for (int i = 0; i < kPacketSize; ++i) {
    dir_length[i] = ray.dir_x[i] * ray.dir_x[i] + ray.dir_y[i] * ray.dir_y[i] + ray.dir_z[i] * ray.dir_z[i];
  }
  SqrtPacket(dir_length);
  for (int i = 0; i < kPacketSize; ++i) {
    const float dx = ray.dir_x[i], dy = ray.dir_y[i], dz = ray.dir_z[i];
    const float t = lit[i] != 0 ? ray.tfar[i] : 0.0f;  // tfar is +inf on a miss
    const float n_dot_d = nx[i] * dx + ny[i] * dy + nz[i] * dz;
    back[i] = n_dot_d > 0;
    const float flip = n_dot_d > 0 ? -1.0f : 1.0f;  // face the ray
    nx[i] *= flip;
    ny[i] *= flip;
    nz[i] *= flip;
    px[i] = ray.org_x[i] + t * dx;
    py[i] = ray.org_y[i] + t * dy;
    pz[i] = ray.org_z[i] + t * dz;
    const float cos_incidence = std::abs(n_dot_d) / dir_length[i];
    // t is the z-depth (unnormalised rays), so t * footprint_per_depth is the sample's width on
    // a surface facing the camera; tilting the surface stretches it by 1 / cos.
    const float texels = t * footprint_per_depth * texels_per_m[i] / std::max(cos_incidence, kMinFootprintCos);
    lod[i] = texels;
    irr_r[i] = shader.ambient[0];
    irr_g[i] = shader.ambient[1];
    irr_b[i] = shader.ambient[2];
  }
  for (int i = 0; i < kPacketSize; ++i) {
    // A triangle without UV area (texels 0) and mipmapping off both read level 0.
    lod[i] = (shader.mipmapping && lod[i] > 0) ? FastLog2(lod[i]) : 0.0f;
  }

  // Texture fetches, per lane; all the packet's loads are started first (see Texture::Prefetch).
  for (int i = 0; !shader.grey && i < kPacketSize; ++i) {  // (the colour texels)
    if (textures[i] != nullptr) textures[i]->Prefetch(tex_u[i], tex_v[i], lod[i]);
  }
  if (shader.lightmaps != nullptr) {
    for (int i = 0; i < kPacketSize; ++i) {
      if (lit[i] != 0) shader.lightmaps->Prefetch(lightmaps[i][hit.primID[i]], back[i], hit.u[i], hit.v[i]);
    }
  }
  if (shader.grey) {
    for (int i = 0; i < kPacketSize; ++i) {
      alb_r[i] = textures[i] != nullptr ? textures[i]->SampleGrey(tex_u[i], tex_v[i], lod[i]) : 0.0f;
    }
  } else {
    for (int i = 0; i < kPacketSize; i += 4) {
      const Texture* texture = textures[i];
      if (texture != nullptr && textures[i + 1] == texture && textures[i + 2] == texture && textures[i + 3] == texture) {
        // A row of the 4x4 block on one material: four samples at once.
        texture->Sample4(tex_u + i, tex_v + i, lod + i, alb_r + i, alb_g + i, alb_b + i);
        continue;
      }
      for (int k = i; k < i + 4; ++k) {
        if (textures[k] == nullptr) {
          alb_r[k] = alb_g[k] = alb_b[k] = 0;
          continue;
        }
        const Rgb texel = textures[k]->Sample(tex_u[k], tex_v[k], lod[k]);
        alb_r[k] = texel.r;
        alb_g[k] = texel.g;
        alb_b[k] = texel.b;
      }
    }
  }

  if (shader.lightmaps != nullptr) {
    // Baked irradiance: one bilinear fetch per lane on the side the ray sees.
    for (int i = 0; i < kPacketSize; ++i) {
      if (lit[i] == 0) continue;
      const TriangleLightmap& map = lightmaps[i][hit.primID[i]];
      const LightmapTexel e = shader.lightmaps->Fetch(map, back[i], hit.u[i], hit.v[i]);
      sum[0][i] += alb_r[i] * e.r;
      if (shader.grey) continue;
      sum[1][i] += alb_g[i] * e.g;
      sum[2][i] += alb_b[i] * e.b;
    }
    return;
  }

  for (const Light& light : shader.lights) {
    alignas(64) float weight[kPacketSize];
    alignas(64) float lx[kPacketSize], ly[kPacketSize], lz[kPacketSize];
    alignas(64) float distance2[kPacketSize], distance[kPacketSize];
    bool any_facing = false;
    for (int i = 0; i < kPacketSize; ++i) {
      lx[i] = light.position[0] - px[i];
      ly[i] = light.position[1] - py[i];
      lz[i] = light.position[2] - pz[i];
      distance2[i] = distance[i] = lx[i] * lx[i] + ly[i] * ly[i] + lz[i] * lz[i];
    }
    SqrtPacket(distance);
    for (int i = 0; i < kPacketSize; ++i) {
      const float n_dot_l = nx[i] * lx[i] + ny[i] * ly[i] + nz[i] * lz[i];
      // cos / d^2 with the unnormalised vector: (n . l) / (|l| d^2); 0 for a surface facing away.
      const float w = std::max(n_dot_l, 0.0f) / (distance2[i] * distance[i]);
      weight[i] = lit[i] != 0 ? w : 0.0f;
      any_facing |= weight[i] > 0;
    }
    if (shader.shadows && any_facing) {
      alignas(64) int shadow_valid[kPacketSize];
      RTCRay16 shadow_ray;
      for (int i = 0; i < kPacketSize; ++i) {
        shadow_valid[i] = weight[i] > 0 ? -1 : 0;
        const float offset = kShadowOffset * std::max(1.0f, lit[i] != 0 ? ray.tfar[i] : 0.0f);
        const float ox = px[i] + offset * nx[i], oy = py[i] + offset * ny[i], oz = pz[i] + offset * nz[i];
        shadow_ray.org_x[i] = ox;
        shadow_ray.org_y[i] = oy;
        shadow_ray.org_z[i] = oz;
        // Unnormalised toward the light: the light sits at t = 1; stop just short of it.
        shadow_ray.dir_x[i] = light.position[0] - ox;
        shadow_ray.dir_y[i] = light.position[1] - oy;
        shadow_ray.dir_z[i] = light.position[2] - oz;
        shadow_ray.tnear[i] = 0;
        shadow_ray.tfar[i] = 1.0f - kShadowOffset;
        shadow_ray.time[i] = 0;
        shadow_ray.mask[i] = ~0u;
        shadow_ray.id[i] = static_cast<unsigned>(i);
        shadow_ray.flags[i] = 0;
      }
      RTCIntersectContext context;
      rtcInitIntersectContext(&context);
      // A 4x4 block's rays toward one point light start close together and converge.
      context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
      rtcOccluded16(shadow_valid, shader.scene, &context, &shadow_ray);
      for (int i = 0; i < kPacketSize; ++i) {
        if (!(shadow_ray.tfar[i] >= 0)) weight[i] = 0;  // Embree sets tfar to -inf when occluded
      }
    }
    for (int i = 0; i < kPacketSize; ++i) {
      irr_r[i] += light.intensity[0] * weight[i];
      irr_g[i] += light.intensity[1] * weight[i];
      irr_b[i] += light.intensity[2] * weight[i];
    }
  }

  for (int i = 0; i < kPacketSize; ++i) {
    if (lit[i] == 0) continue;
    sum[0][i] += alb_r[i] * irr_r[i];
    if (shader.grey) continue;
    sum[1][i] += alb_g[i] * irr_g[i];
    sum[2][i] += alb_b[i] * irr_b[i];
  }
}

}  // namespace

struct StereoRenderer::Impl {
  explicit Impl(const Scene& scene, int threads)
      : embree(scene), arena(threads > 0 ? threads : tbb::task_arena::automatic) {}
  EmbreeScene embree;
  mutable tbb::task_arena arena;
  std::unique_ptr<Lightmaps> lightmaps;  // baked lighting, when used
  Shader shader;
};

StereoRenderer::StereoRenderer(const Scene& scene, const geometry::StereoRig& rig, RenderOptions options)
    : rig_(rig), options_(options) {
  options_.Check();
  LB_CHECK(rig_.camera.width_px > 0 && rig_.camera.height_px > 0 && rig_.camera.fx_px > 0 && rig_.camera.fy_px > 0,
           "the stereo rig needs a positive image size and focal length");
  impl_ = std::make_unique<Impl>(scene, options_.threads);
  Shader& shader = impl_->shader;
  if (!options_.shadows && !options_.exact_lighting) {
    impl_->arena.execute([&] { impl_->lightmaps = std::make_unique<Lightmaps>(scene, options_.lightmap_spacing_m); });
    shader.lightmaps = impl_->lightmaps.get();
  }
  shader.scene = impl_->embree.handle();
  shader.meshes = impl_->embree.meshes();
  for (const PointLight& light : scene.lights) {
    Light data;
    for (int c = 0; c < 3; ++c) data.position[c] = static_cast<float>(light.position_in_world_m[c]);
    data.intensity[0] = light.intensity.r;
    data.intensity[1] = light.intensity.g;
    data.intensity[2] = light.intensity.b;
    shader.lights.push_back(data);
  }
  shader.ambient[0] = scene.ambient.r;
  shader.ambient[1] = scene.ambient.g;
  shader.ambient[2] = scene.ambient.b;
  shader.background[0] = scene.background.r;
  shader.background[1] = scene.background.g;
  shader.background[2] = scene.background.b;
  shader.shadows = options_.shadows;
  shader.mipmapping = options_.mipmapping;
  // Grey radiance is the luminance of the colour render only when every light and the ambient
  // term are grey: then the irradiance is grey, and luminance(albedo * E) = luminance(albedo) E.
  auto is_grey = [](const Rgb& c) { return c.r == c.g && c.g == c.b; };
  bool grey_lighting = is_grey(scene.ambient);
  for (const PointLight& light : scene.lights) grey_lighting = grey_lighting && is_grey(light.intensity);
  shader.grey = options_.grey_radiance && grey_lighting;
  if (shader.grey) {
    shader.background[0] = Luminance(scene.background);
  }
}

bool StereoRenderer::grey_radiance() const { return impl_->shader.grey; }

StereoRenderer::~StereoRenderer() = default;

const EmbreeScene& StereoRenderer::embree_scene() const { return impl_->embree; }

void StereoRenderer::RunInArena(const std::function<void()>& work) const { impl_->arena.execute(work); }

RenderedView StereoRenderer::RenderView(const geometry::Rigid3d& world_from_cam) const {
  RenderedView view;
  Render({{{world_from_cam}, true, &view}});
  return view;
}

void StereoRenderer::RenderView(const geometry::Rigid3d& world_from_cam, RenderedView* view) const {
  Render({{{world_from_cam}, true, view}});
}

StereoRenderer::StereoViews StereoRenderer::RenderStereo(const geometry::Rigid3d& world_from_left_cam) const {
  StereoViews views;
  RenderStereo(world_from_left_cam, &views);
  return views;
}

void StereoRenderer::RenderStereo(const geometry::Rigid3d& world_from_left_cam, StereoViews* views) const {
  const geometry::Rigid3d world_from_right_cam = world_from_left_cam * rig_.RightFromLeft().Inverse();
  Render({{{world_from_left_cam}, true, &views->left}, {{world_from_right_cam}, false, &views->right}});
}

RenderedView StereoRenderer::RenderViewBlurred(const std::vector<geometry::Rigid3d>& world_from_cam_samples) const {
  LB_CHECK(!world_from_cam_samples.empty(), "motion blur needs at least one pose");
  RenderedView view;
  Render({{world_from_cam_samples, true, &view}});
  return view;
}

namespace {

// A thread's staging rows for one row of blocks of a tile (see render_tile): radiance and depth,
// each row starting on a 64-byte boundary.
struct TileStrip {
  std::vector<float> storage;
  BlockRows rows;  // into storage
  void Allocate(int tile_px, int channels) {
    auto round_up = [](std::ptrdiff_t n) { return (n + 15) / 16 * 16; };  // whole 64-byte lines
    rows.radiance_stride = round_up(static_cast<std::ptrdiff_t>(tile_px) * channels);
    rows.depth_stride = round_up(tile_px);
    storage.assign(static_cast<std::size_t>(kPacketSide * (rows.radiance_stride + rows.depth_stride) + 16), 0.0f);
    const std::uintptr_t start = reinterpret_cast<std::uintptr_t>(storage.data());
    rows.radiance = storage.data() + ((64 - start % 64) % 64) / sizeof(float);
    rows.depth = rows.radiance + kPacketSide * rows.radiance_stride;
  }
};

// One view of a Render() call, set up for its tiles.
struct ViewSetup {
  std::vector<CameraRays> cameras;  // one per pose sample (motion blur)
  bool with_depth = true;
  RenderedView* view = nullptr;
};

}  // namespace

void StereoRenderer::Render(const std::vector<ViewJob>& jobs) const {
  const geometry::PinholeCamera& camera = rig_.camera;
  const int width = camera.width_px;
  const int height = camera.height_px;
  std::vector<ViewSetup> setups(jobs.size());
  for (std::size_t k = 0; k < jobs.size(); ++k) {
    const ViewJob& job = jobs[k];
    LB_CHECK(!job.world_from_cam_samples.empty() && job.out != nullptr, "a view to render needs a pose and an output");
    ViewSetup& setup = setups[k];
    for (const geometry::Rigid3d& pose : job.world_from_cam_samples) setup.cameras.emplace_back(camera, pose);
    setup.with_depth = job.with_depth;
    setup.view = job.out;
    // A no-op when the buffer fits already.
    setup.view->radiance.create(height, width, impl_->shader.grey ? CV_32FC1 : CV_32FC3);
    if (job.with_depth) {
      setup.view->depth_m.create(height, width, CV_32FC1);
    } else {
      setup.view->depth_m.release();
    }
  }

  const int side = static_cast<int>(std::lround(std::sqrt(options_.samples_per_pixel)));
  // Depth must be the pixel-centre ray; an odd grid has a sample there, an even one does not.
  const bool centre_is_a_sample = side % 2 == 1;
  const float footprint_per_depth = static_cast<float>(1.0 / (camera.fx_px * side));
  float offsets[4];
  for (int s = 0; s < side; ++s) offsets[s] = (static_cast<float>(s) + 0.5f) / static_cast<float>(side) - 0.5f;

  const int tile = options_.tile_size_px;
  const int tiles_x = (width + tile - 1) / tile;
  const int tiles_y = (height + tile - 1) / tile;
  const Shader& shader = impl_->shader;
  std::vector<TileStrip> strips(static_cast<std::size_t>(impl_->arena.max_concurrency()));
  for (TileStrip& strip : strips) strip.Allocate(tile, shader.grey ? 1 : 3);

  auto render_tile = [&](const ViewSetup& setup, int tile_index) {
    const std::vector<CameraRays>& cameras = setup.cameras;
    const bool with_depth = setup.with_depth;
    RenderedView& view = *setup.view;
    const float inv_count = 1.0f / static_cast<float>(cameras.size() * side * side);
    const int tx0 = (tile_index % tiles_x) * tile;
    const int ty0 = (tile_index / tiles_x) * tile;
    const int x_end = std::min(tx0 + tile, width);
    const int y_end = std::min(ty0 + tile, height);
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;  // primary rays of a 4x4 block
    // Each row of blocks is stored into a strip of kPacketSide rows first and then written to
    // the image row by row (WriteStripRow): a block alone writes a quarter of a cache line per
    // row, which made the store read every line of the image first.
    const int channels = shader.grey ? 1 : 3;
    TileStrip& strip = strips[static_cast<std::size_t>(tbb::this_task_arena::current_thread_index())];
    BlockRows rows = strip.rows;
    if (!with_depth) rows.depth = nullptr;

    // The tile's blocks row by row, each traced `samples` times (pose, then subpixel row and
    // column), in batches of packets: a batch is traced, then shaded, so that the shading's
    // chains of dependent loads (hit, triangle, lightmap, texture) of consecutive packets overlap
    // instead of each waiting at the end of its own packet's trace. The order of the additions
    // into each block's sum is unchanged, so are the bits.
    const int blocks_x = (x_end - tx0 + kPacketSide - 1) / kPacketSide;
    const int blocks_y = (y_end - ty0 + kPacketSide - 1) / kPacketSide;
    const int samples = static_cast<int>(cameras.size()) * side * side;
    const int depth_sample = (side / 2) * side + side / 2;  // pose 0's centre ray, if a sample
    const int num_packets = blocks_x * blocks_y * samples;
    struct Block {
      alignas(64) float sum[3][kPacketSize];  // per channel, per lane
      alignas(64) float depth[kPacketSize];
      alignas(64) int valid[kPacketSize];
    };
    struct Traced {
      RTCRayHit16 packet;
      alignas(64) int valid[kPacketSize];
    };
    // A batch's packets belong to at most kBatch consecutive blocks (the first may have begun in
    // the batch before), and every earlier block is complete and stored: kBatch slots suffice.
    Traced traced[kBatch];  // packet n in traced[n % kBatch]
    Block blocks[kBatch];   // block b in blocks[b % kBatch]
    for (int n0 = 0; n0 < num_packets; n0 += kBatch) {
      const int n1 = std::min(n0 + kBatch, num_packets);
      for (int n = n0; n < n1; ++n) {
        const int b = n / samples, s = n % samples;
        const int bx = tx0 + kPacketSide * (b % blocks_x), by = ty0 + kPacketSide * (b / blocks_x);
        Block& block = blocks[b % kBatch];
        Traced& out = traced[n % kBatch];
        if (s == 0) {
          std::memset(block.sum, 0, sizeof(block.sum));
          if (with_depth && !centre_is_a_sample) {
            cameras[0].FillPacket(bx, by, 0, 0, &out.packet, out.valid);
            rtcIntersect16(out.valid, shader.scene, &context, &out.packet);
            std::memcpy(block.depth, out.packet.ray.tfar, sizeof(block.depth));
          }
        }
        const int pose = s / (side * side), sy = (s / side) % side, sx = s % side;
        cameras[static_cast<std::size_t>(pose)].FillPacket(bx, by, offsets[sx], offsets[sy], &out.packet, out.valid);
        rtcIntersect16(out.valid, shader.scene, &context, &out.packet);
        if (s == 0) std::memcpy(block.valid, out.valid, sizeof(block.valid));
        if (with_depth && centre_is_a_sample && s == depth_sample) {
          std::memcpy(block.depth, out.packet.ray.tfar, sizeof(block.depth));  // +inf on a miss
        }
      }
      for (int n = n0; n < n1; ++n) {
        const int b = n / samples;
        Block& block = blocks[b % kBatch];
        const Traced& in = traced[n % kBatch];
        ShadePacket(shader, in.packet, in.valid, footprint_per_depth, block.sum);
        if (n % samples != samples - 1) continue;
        // The block is complete: into the strip, and the strip into the image after a row's last.
        const int column = b % blocks_x;
        const int sx0 = kPacketSide * column;  // the block's first column in the strip
#if defined(LOOPBENCH_SIM_AVX512)
        if (shader.grey) {
          StoreGreyBlock(block.sum[0], block.depth, block.valid, inv_count, sx0, rows);
        } else {
          StoreBlock(block.sum, block.depth, block.valid, inv_count, sx0, rows);
        }
#else
        for (int i = 0; i < kPacketSize; ++i) {
          if (block.valid[i] == 0) continue;
          const int x = sx0 + i % kPacketSide;
          const int row = i / kPacketSide;
          float* pixel = rows.Radiance(row) + channels * x;
          for (int c = 0; c < channels; ++c) pixel[c] = block.sum[c][i] * inv_count;
          if (with_depth) rows.Depth(row)[x] = block.depth[i];
        }
#endif
        if (column != blocks_x - 1) continue;
        const int by = ty0 + kPacketSide * (b / blocks_x);
        const int tile_width = x_end - tx0;
        for (int row = 0; row < kPacketSide && by + row < y_end; ++row) {
          WriteStripRow(rows.Radiance(row), channels * tile_width, view.radiance.ptr<float>(by + row) + channels * tx0);
          if (with_depth) WriteStripRow(rows.Depth(row), tile_width, view.depth_m.ptr<float>(by + row) + tx0);
        }
      }
    }
#if defined(__SSE2__)
    _mm_sfence();  // the non-temporal stores of WriteStripRow() are visible before the tile ends
#endif
  };

  // One pass over the tiles for all views (a stereo pair: one parallel loop instead of two), each
  // tile in every view before the next. Measured on the office at 640x480 against a pass per view
  // and against prefetching the next packet's texels: no difference beyond the noise (the shading
  // is bound by arithmetic, not by cache misses).
  impl_->arena.execute([&] {
    tbb::parallel_for(
        tbb::blocked_range<int>(0, tiles_x * tiles_y, 1),
        [&](const tbb::blocked_range<int>& range) {
          for (int t = range.begin(); t != range.end(); ++t) {
            for (const ViewSetup& setup : setups) render_tile(setup, t);
          }
        },
        tbb::simple_partitioner());
  });
  impl_->embree.device().ThrowIfError("rendering");
}

}  // namespace loopbench::sim
