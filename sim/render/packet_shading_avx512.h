// ShadePacket() on all sixteen lanes at once in AVX-512 builds, for baked and for exact lighting:
// the same bits as the scalar code.
#pragma once

#include "sim/render/packet_shading.h"

namespace loopbench::sim {

#if defined(LOOPBENCH_SIM_AVX512)
// kGrey: shader.grey (channel 0 only). Instantiated for both.
template <bool kGrey>
void ShadeBakedPacketAvx512(const Shader& shader, const RTCRayHit16& packet, const int* valid,
                            float footprint_per_depth, float (*sum)[kPacketSize]);
template <bool kGrey>
void ShadeExactPacketAvx512(const Shader& shader, const RTCRayHit16& packet, const int* valid,
                            float footprint_per_depth, float (*sum)[kPacketSize]);
#endif

}  // namespace loopbench::sim
