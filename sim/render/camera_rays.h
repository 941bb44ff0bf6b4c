// Primary rays of a pinhole camera in 4x4 Embree packets, shared by the renderer and the
// benchmark so that both trace exactly the same rays.
#pragma once

#include <embree3/rtcore.h>

#include <limits>

#if defined(__AVX512F__)
#include <immintrin.h>
#endif

#include "slam/geometry/pinhole_camera.h"
#include "slam/geometry/rigid3.h"

namespace loopbench::sim {

// A packet of 16 rays covers a 4x4 pixel block: lane i is pixel (x0 + i % 4, y0 + i / 4).
inline constexpr int kPacketSide = 4;
inline constexpr int kPacketSize = 16;

class CameraRays {
 public:
  CameraRays(const geometry::PinholeCamera& camera, const geometry::Rigid3d& world_from_cam) {
    const Eigen::Matrix3d rotation = world_from_cam.RotationMatrix();
    for (int r = 0; r < 3; ++r) {
      origin_[r] = static_cast<float>(world_from_cam.translation[r]);
      for (int c = 0; c < 3; ++c) world_from_cam_[r][c] = static_cast<float>(rotation(r, c));
    }
    inv_fx_ = static_cast<float>(1.0 / camera.fx_px);
    inv_fy_ = static_cast<float>(1.0 / camera.fy_px);
    cx_ = static_cast<float>(camera.cx_px);
    cy_ = static_cast<float>(camera.cy_px);
    width_ = camera.width_px;
    height_ = camera.height_px;
  }

  const float* origin() const { return origin_; }

  // Direction through image point (x, y) in the world frame, NOT normalised: its camera-frame z is
  // 1, so the hit distance tfar is the z-depth.
  void Direction(float x, float y, float* direction) const {
    const float a = (x - cx_) * inv_fx_;
    const float b = (y - cy_) * inv_fy_;
    for (int r = 0; r < 3; ++r) direction[r] = world_from_cam_[r][0] * a + world_from_cam_[r][1] * b + world_from_cam_[r][2];
  }

  // The 4x4 block at (x0, y0), every ray through its pixel shifted by (dx, dy) subpixels.
  // `valid` is Embree's lane mask: -1 for pixels inside the image, 0 outside.
  void FillPacket(int x0, int y0, float dx, float dy, RTCRayHit16* packet, int* valid) const {
    RTCRay16& ray = packet->ray;
#if defined(__AVX512F__)
    // All sixteen lanes at once: the same operations as Direction(), so the same bits.
    const __m512i lane = _mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);
    const __m512i x = _mm512_add_epi32(_mm512_set1_epi32(x0), _mm512_and_si512(lane, _mm512_set1_epi32(kPacketSide - 1)));
    const __m512i y = _mm512_add_epi32(_mm512_set1_epi32(y0), _mm512_srli_epi32(lane, 2));
    const __mmask16 inside = _mm512_cmplt_epi32_mask(x, _mm512_set1_epi32(width_)) &
                             _mm512_cmplt_epi32_mask(y, _mm512_set1_epi32(height_));
    _mm512_storeu_si512(valid, _mm512_maskz_mov_epi32(inside, _mm512_set1_epi32(-1)));
    const __m512 a = _mm512_mul_ps(
        _mm512_sub_ps(_mm512_add_ps(_mm512_cvtepi32_ps(x), _mm512_set1_ps(dx)), _mm512_set1_ps(cx_)), _mm512_set1_ps(inv_fx_));
    const __m512 b = _mm512_mul_ps(
        _mm512_sub_ps(_mm512_add_ps(_mm512_cvtepi32_ps(y), _mm512_set1_ps(dy)), _mm512_set1_ps(cy_)), _mm512_set1_ps(inv_fy_));
    float* directions[3] = {ray.dir_x, ray.dir_y, ray.dir_z};
    for (int r = 0; r < 3; ++r) {
      const __m512 d = _mm512_add_ps(_mm512_add_ps(_mm512_mul_ps(_mm512_set1_ps(world_from_cam_[r][0]), a),
                                                   _mm512_mul_ps(_mm512_set1_ps(world_from_cam_[r][1]), b)),
                                     _mm512_set1_ps(world_from_cam_[r][2]));
      _mm512_store_ps(directions[r], d);
    }
    _mm512_store_ps(ray.org_x, _mm512_set1_ps(origin_[0]));
    _mm512_store_ps(ray.org_y, _mm512_set1_ps(origin_[1]));
    _mm512_store_ps(ray.org_z, _mm512_set1_ps(origin_[2]));
    _mm512_store_ps(ray.tnear, _mm512_setzero_ps());
    _mm512_store_ps(ray.tfar, _mm512_set1_ps(std::numeric_limits<float>::infinity()));
    _mm512_store_ps(ray.time, _mm512_setzero_ps());
    _mm512_store_si512(ray.mask, _mm512_set1_epi32(-1));
    _mm512_store_si512(ray.id, lane);
    _mm512_store_si512(ray.flags, _mm512_setzero_si512());
    _mm512_store_si512(packet->hit.geomID, _mm512_set1_epi32(static_cast<int>(RTC_INVALID_GEOMETRY_ID)));
    _mm512_store_si512(packet->hit.instID[0], _mm512_set1_epi32(static_cast<int>(RTC_INVALID_GEOMETRY_ID)));
#else
    for (int i = 0; i < kPacketSize; ++i) {
      const int x = x0 + i % kPacketSide;
      const int y = y0 + i / kPacketSide;
      valid[i] = (x < width_ && y < height_) ? -1 : 0;
      float direction[3];
      Direction(static_cast<float>(x) + dx, static_cast<float>(y) + dy, direction);
      ray.org_x[i] = origin_[0];
      ray.org_y[i] = origin_[1];
      ray.org_z[i] = origin_[2];
      ray.dir_x[i] = direction[0];
      ray.dir_y[i] = direction[1];
      ray.dir_z[i] = direction[2];
      ray.tnear[i] = 0;
      ray.tfar[i] = std::numeric_limits<float>::infinity();
      ray.time[i] = 0;
      ray.mask[i] = ~0u;
      ray.id[i] = static_cast<unsigned>(i);
      ray.flags[i] = 0;
      packet->hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
      packet->hit.instID[0][i] = RTC_INVALID_GEOMETRY_ID;
    }
#endif
  }

  void FillRay(int x, int y, RTCRayHit* ray_hit) const {
    float direction[3];
    Direction(static_cast<float>(x), static_cast<float>(y), direction);
    RTCRay& ray = ray_hit->ray;
    ray.org_x = origin_[0];
    ray.org_y = origin_[1];
    ray.org_z = origin_[2];
    ray.dir_x = direction[0];
    ray.dir_y = direction[1];
    ray.dir_z = direction[2];
    ray.tnear = 0;
    ray.tfar = std::numeric_limits<float>::infinity();
    ray.time = 0;
    ray.mask = ~0u;
    ray.id = 0;
    ray.flags = 0;
    ray_hit->hit.geomID = RTC_INVALID_GEOMETRY_ID;
    ray_hit->hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  }

 private:
  float origin_[3];
  float world_from_cam_[3][3];
  float inv_fx_, inv_fy_, cx_, cy_;
  int width_, height_;
};

}  // namespace loopbench::sim
