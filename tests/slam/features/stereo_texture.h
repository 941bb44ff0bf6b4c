// Exact synthetic stereo pairs for the feature tests: a band-limited texture given analytically,
// so the right image is the left one shifted by an exact sub-pixel disparity.
#pragma once

#include <cmath>
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "slam/geometry/pinhole_camera.h"
#include "tests/testing/uniform_lcg.h"

namespace loopbench::testing {

struct Wave {
  double kx, ky, phase, amplitude;
};

// Sum of 24 plane waves with wavelengths 6 to 40 px, directions and phases from `seed` (a fixed
// linear congruential sequence, so the image is the same on every machine).
inline std::vector<Wave> TextureWaves(std::uint64_t seed) {
  std::vector<Wave> waves;
  loopbench::testing::UniformLcg next(loopbench::testing::UniformLcg::Step(seed));
  for (int i = 0; i < 24; ++i) {
    const double wavelength = 6 + 34 * next();
    const double angle = 2 * M_PI * next();
    const double k = 2 * M_PI / wavelength;
    waves.push_back({k * std::cos(angle), k * std::sin(angle), 2 * M_PI * next(), 5 + 4 * next()});
  }
  return waves;
}

// Pixel (x, y) shows the texture at (x + shift_x_px, y).
inline cv::Mat RenderTexture(const std::vector<Wave>& waves, int width, int height, double shift_x_px) {
  cv::Mat image(height, width, CV_8UC1);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      double value = 128;
      for (const Wave& w : waves) value += w.amplitude * std::sin(w.kx * (x + shift_x_px) + w.ky * y + w.phase);
      image.at<std::uint8_t>(y, x) = cv::saturate_cast<std::uint8_t>(value);
    }
  }
  return image;
}

// A textured wall at z = wall_z_m in the world, seen by a camera at (camera_x_m, 0, 0) looking
// along +z: each pixel's intensity is the wall texture (200 texture px per metre) where its ray
// hits, so stereo pairs and sequences along x are exact.
inline cv::Mat RenderWall(const std::vector<Wave>& waves, const geometry::PinholeCamera& camera, double camera_x_m,
                          double wall_z_m) {
  cv::Mat image(camera.height_px, camera.width_px, CV_8UC1);
  constexpr double kTexturePxPerM = 200;
  for (int y = 0; y < camera.height_px; ++y) {
    for (int x = 0; x < camera.width_px; ++x) {
      const double wx = camera_x_m + (x - camera.cx_px) / camera.fx_px * wall_z_m;
      const double wy = (y - camera.cy_px) / camera.fy_px * wall_z_m;
      double value = 128;
      for (const auto& w : waves) value += w.amplitude * std::sin(w.kx * wx * kTexturePxPerM + w.ky * wy * kTexturePxPerM + w.phase);
      image.at<std::uint8_t>(y, x) = cv::saturate_cast<std::uint8_t>(value);
    }
  }
  return image;
}

}  // namespace loopbench::testing
