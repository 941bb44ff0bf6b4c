// Shading of one Embree packet: the radiance of the 16 rays of a 4x4 block after rtcIntersect16,
// with baked lightmaps or exact point lights, grey or colour. One entry point (ShadePacket) over
// the scalar code and its AVX2 and AVX-512 twins (packet_shading_avx2.h, packet_shading_avx512.h),
// which compute lane by lane the same operations in the same order, so every build gives the
// same bits.
#pragma once

#include <vector>

#include "sim/render/camera_rays.h"
#include "sim/render/embree_scene.h"
#include "sim/render/lightmap.h"

// The 16-lane shading (one zmm register per Embree packet) in AVX-512 builds.
#if defined(__AVX512F__) && defined(__AVX512BW__) && defined(__AVX512DQ__) && defined(__AVX512VL__)
#define LOOPBENCH_SIM_AVX512 1
#endif

namespace loopbench::sim {

// Shadow rays start this far (relative to the hit distance, at least 0.1 mm) off the surface
// along its normal, so that a surface does not shadow itself through float round-off.
constexpr float kShadowOffset = 1e-4f;
// The cosine of incidence used for the texture footprint never drops below this: at grazing
// angles the footprint would grow without bound and blur the whole surface to its mean.
constexpr float kMinFootprintCos = 0.1f;

struct Light {
  float position[3];
  float intensity[3];
};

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

// Adds the radiance of the 16 rays of `packet` (after rtcIntersect16) to `sum`.
// `footprint_per_depth` is the width of one sample on a fronto-parallel surface at 1 m depth.
void ShadePacket(const Shader& shader, const RTCRayHit16& packet, const int* valid, float footprint_per_depth,
                 float (*sum)[kPacketSize]);

}  // namespace loopbench::sim
