// What the packet shading (packet_shading.h) reads: the scene's lights, lightmaps and meshes
// gathered once, and the shading's constants; which SIMD width this build shades with.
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

}  // namespace loopbench::sim
