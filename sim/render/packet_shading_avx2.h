// ShadePacket() for baked lighting in eight-lane AVX2 (AVX2 builds without AVX-512): the same
// bits as the scalar code.
#pragma once

#include "sim/render/packet_shading.h"

namespace loopbench::sim {

#if defined(__AVX2__) && !defined(LOOPBENCH_SIM_AVX512)
// kGrey: shader.grey (channel 0 only). Instantiated for both.
template <bool kGrey>
void ShadeBakedPacketAvx2(const Shader& shader, const RTCRayHit16& packet, const int* valid,
                          float footprint_per_depth, float (*sum)[kPacketSize]);
#endif

}  // namespace loopbench::sim
