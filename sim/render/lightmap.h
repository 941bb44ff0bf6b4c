// Direct irradiance from the point lights (no shadows), baked once per scene into a small grid
// per triangle, so that shading a pixel without shadows is one bilinear fetch instead of a loop
// over the lights.
//
// Why this is accurate: over a planar triangle the unshadowed irradiance of one light is
// I * delta / D^3 (delta = the light's distance to the plane, which is constant over the plane,
// D = distance to the light), a smooth function without kinks on either side. Its second
// derivative along any direction is at most 12 / D^2 times the function itself, so bilinear
// interpolation on a grid of spacing h errs by at most about (h^2 / 8) (12 + 3) / D^2 relative,
// i.e. 1.9 (h / D)^2. Each triangle's spacing is min(spacing_m, kRelativeSpacing * D_min), with
// D_min the distance from the nearest light to the triangle, so the relative error of every
// light's term, and hence of their sum (plus ambient, which is exact), stays below
// kRelativeErrorBound, unless a triangle would need more than kMaxSamplesPerAxis samples along
// an edge (a light almost touching a huge triangle), where the grid is capped.
#pragma once

#include <algorithm>
#include <cstddef>
#include <vector>

#if defined(__SSE2__)
#include <xmmintrin.h>
#endif

#include "sim/scene/scene.h"

namespace loopbench::sim {

// One grid sample: irradiance (ambient included) in R, G, B; padded to one 16-byte load.
struct alignas(16) LightmapTexel {
  float r = 0, g = 0, b = 0, pad = 0;
};

// The grid of one triangle over Embree's barycentrics (u, v) in [0, 1]^2 (the half with
// u + v > 1 lies outside the triangle but on its plane, where the same formula holds, so a
// bilinear cell that straddles the hypotenuse needs no special case). Sample (i, j) sits at
// p0 + (i / (nu - 1)) (p1 - p0) + (j / (nv - 1)) (p2 - p0), row-major in j.
struct TriangleLightmap {
  // Per side: `front` is the side the geometric normal (p1 - p0) x (p2 - p0) points to. A side
  // that no light reaches is null and receives the ambient term only.
  const LightmapTexel* front = nullptr;
  const LightmapTexel* back = nullptr;
  int nu = 2, nv = 2;              // samples along u and v, >= 2
  float max_i = 1, max_j = 1;      // nu - 1, nv - 1
  // The same grids as indices into Lightmaps::texels() (-1 for null), for SIMD gathers.
  int front_index = -1, back_index = -1;
};

class Lightmaps {
 public:
  // Spacing never exceeds this fraction of the distance to the nearest light.
  static constexpr double kRelativeSpacing = 0.06;
  // 1.9 * kRelativeSpacing^2 rounded up: the documented relative error bound.
  static constexpr double kRelativeErrorBound = 0.007;
  static constexpr int kMaxSamplesPerAxis = 512;

  Lightmaps() = default;
  // Bakes every triangle of every mesh (indexed like Embree's geomID, primID). Triangles are
  // baked in parallel in the caller's TBB context; every sample is computed on its own in
  // double precision, so the result does not depend on the thread count.
  Lightmaps(const Scene& scene, double spacing_m);
  Lightmaps(const Lightmaps&) = delete;
  Lightmaps& operator=(const Lightmaps&) = delete;

  // Per mesh, an array indexed by primID (empty meshes get an empty array).
  const TriangleLightmap* mesh(int geom_id) const { return triangles_[static_cast<std::size_t>(geom_id)].data(); }
  const LightmapTexel& ambient() const { return ambient_; }
  // Every grid's first float: texel k of texels() starts at texel_floats()[4 k].
  const float* texel_floats() const { return texels_.empty() ? &ambient_.r : &texels_[0].r; }
  // Channel r of every texel, texel k at red_floats()[k]: the whole irradiance under grey
  // lighting, in a quarter of texel_floats()'s memory. Readable from kRedPaddingFront floats
  // before texel 0 to kRedPaddingBack after the last (zeros), so that a 4 x 4 window around any
  // cell of any grid can be loaded without a bounds check.
  const float* red_floats() const { return red_.data() + kRedPaddingFront; }
  static constexpr int kRedPaddingFront = kMaxSamplesPerAxis + 1;
  static constexpr int kRedPaddingBack = 2 * kMaxSamplesPerAxis + 4;
  // Every grid of every triangle, in mesh and primID order (for tests and statistics).
  const std::vector<LightmapTexel>& texels() const { return texels_; }

  // Starts loading the samples Fetch(map, back, u, v) reads (see Texture::Prefetch).
  void Prefetch(const TriangleLightmap& map, bool back, float u, float v) const {
    const LightmapTexel* grid = back ? map.back : map.front;
    if (grid == nullptr) return;
    const int i = std::min(static_cast<int>(std::clamp(u, 0.0f, 1.0f) * map.max_i), map.nu - 2);
    const int j = std::min(static_cast<int>(std::clamp(v, 0.0f, 1.0f) * map.max_j), map.nv - 2);
    const LightmapTexel* row0 = grid + static_cast<std::size_t>(j) * map.nu + i;
    __builtin_prefetch(row0);
    __builtin_prefetch(row0 + map.nu);
  }

  // Bilinear irradiance on the side `back` (true: against the geometric normal) at Embree's
  // barycentrics (u, v).
  LightmapTexel Fetch(const TriangleLightmap& map, bool back, float u, float v) const {
    const LightmapTexel* grid = back ? map.back : map.front;
    if (grid == nullptr) return ambient_;
    const float x = std::clamp(u, 0.0f, 1.0f) * map.max_i;
    const float y = std::clamp(v, 0.0f, 1.0f) * map.max_j;
    const int i = std::min(static_cast<int>(x), map.nu - 2);
    const int j = std::min(static_cast<int>(y), map.nv - 2);
    const float tx = x - static_cast<float>(i), ty = y - static_cast<float>(j);
    const LightmapTexel* row0 = grid + static_cast<std::size_t>(j) * map.nu + i;
    const LightmapTexel* row1 = row0 + map.nu;
    LightmapTexel out;
#if defined(__SSE2__)
    // All channels at once; the same operations per channel as the scalar path below, so the
    // results are identical.
    const __m128 wx = _mm_set1_ps(tx), wy = _mm_set1_ps(ty);
    const __m128 a = _mm_load_ps(&row0[0].r), b = _mm_load_ps(&row0[1].r);
    const __m128 c = _mm_load_ps(&row1[0].r), d = _mm_load_ps(&row1[1].r);
    const __m128 top = _mm_add_ps(a, _mm_mul_ps(_mm_sub_ps(b, a), wx));
    const __m128 bottom = _mm_add_ps(c, _mm_mul_ps(_mm_sub_ps(d, c), wx));
    _mm_store_ps(&out.r, _mm_add_ps(top, _mm_mul_ps(_mm_sub_ps(bottom, top), wy)));
#else
    out.r = Bilinear(row0[0].r, row0[1].r, row1[0].r, row1[1].r, tx, ty);
    out.g = Bilinear(row0[0].g, row0[1].g, row1[0].g, row1[1].g, tx, ty);
    out.b = Bilinear(row0[0].b, row0[1].b, row1[0].b, row1[1].b, tx, ty);
#endif
    return out;
  }

 private:
  static float Bilinear(float a, float b, float c, float d, float tx, float ty) {
    const float top = a + (b - a) * tx;
    const float bottom = c + (d - c) * tx;
    return top + (bottom - top) * ty;
  }

  std::vector<std::vector<TriangleLightmap>> triangles_;
  std::vector<LightmapTexel> texels_;
  std::vector<float> red_;  // kRedPaddingFront zeros, texels_[k].r, kRedPaddingBack zeros
  LightmapTexel ambient_;
};

}  // namespace loopbench::sim
