// ShadePacket() on all sixteen lanes at once in AVX-512 builds, for baked and for exact lighting:
// the same bits as the scalar code.
// Definitions for one translation unit: stereo_renderer.cc includes this, and nothing else may.
// The shading stays in an anonymous namespace there so that it inlines into the render loop as
// before the split: compiled apart (its own .cc, external linkage) the 1-spp baked office render
// rose from 1.40-1.49 to 1.48-1.53 times the raw trace (loopbench-sim bench --case 1).
#pragma once

#include "sim/render/packet_math.h"
#include "sim/render/packet_shader.h"

namespace loopbench::sim {

#if defined(LOOPBENCH_SIM_AVX512)
namespace {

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

}  // namespace
#endif

}  // namespace loopbench::sim
