// ShadePacket() for baked lighting in eight-lane AVX2 (AVX2 builds without AVX-512): the same
// bits as the scalar code.
// Definitions for one translation unit: stereo_renderer.cc includes this, and nothing else may.
// The shading stays in an anonymous namespace there so that it inlines into the render loop as
// before the split: compiled apart (its own .cc, external linkage) the 1-spp baked office render
// rose from 1.40-1.49 to 1.48-1.53 times the raw trace (loopbench-sim bench --case 1).
#pragma once

#include "sim/render/packet_math.h"
#include "sim/render/packet_shader.h"

namespace loopbench::sim {

#if defined(__AVX2__) && !defined(LOOPBENCH_SIM_AVX512)
namespace {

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

}  // namespace
#endif

}  // namespace loopbench::sim
