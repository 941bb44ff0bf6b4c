// Shading of one Embree packet: ShadePacket() adds the radiance of the 16 rays of a 4x4 block
// after rtcIntersect16 (baked lightmaps or exact point lights, grey or colour) with the scalar
// code below or its AVX2 and AVX-512 twins (packet_shading_avx2.h, packet_shading_avx512.h),
// which compute lane by lane the same operations in the same order, so every build gives the
// same bits.
// Definitions for one translation unit: stereo_renderer.cc includes this, and nothing else may.
// The shading stays in an anonymous namespace there so that it inlines into the render loop as
// before the split: compiled apart (its own .cc, external linkage) the 1-spp baked office render
// rose from 1.40-1.49 to 1.48-1.53 times the raw trace (loopbench-sim bench --case 1).
#pragma once

#include <algorithm>
#include <cmath>

#include "sim/render/packet_math.h"
#include "sim/render/packet_shader.h"
#include "sim/render/packet_shading_avx2.h"
#include "sim/render/packet_shading_avx512.h"

namespace loopbench::sim {
namespace {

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
}  // namespace loopbench::sim
