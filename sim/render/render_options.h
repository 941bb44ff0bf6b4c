// Options of the stereo renderer (JSON stage "render").
#pragma once

#include <nlohmann/json.hpp>
#include <string>

namespace loopbench::sim {

struct RenderOptions {
  // Radiance samples per pixel on a regular n x n subpixel grid (stratified, no jitter, so a
  // frame is reproducible bit for bit); must be a square: 1, 4, 9 or 16. Depth always comes
  // from the single pixel-centre ray, whatever this is.
  int samples_per_pixel = 1;
  bool shadows = true;     // trace an occlusion ray to every point light from every hit
  bool mipmapping = true;  // pick the texture level from the pixel footprint; false = level 0 (aliases)
  // With shadows off, direct light comes from irradiance baked once per scene into per-triangle
  // grids (lightmap.h: relative error below 0.7 % of the exact value); true computes it per
  // sample from every light instead. With shadows on, lighting is always exact per sample
  // (shadow rays per light, so hard shadows stay hard) and this has no effect.
  bool exact_lighting = false;
  // Largest spacing of the baked irradiance grid along a triangle's edges, metres; finer near a
  // light (at most 6 % of the distance to it), which keeps the error bound.
  double lightmap_spacing_m = 0.05;
  int tile_size_px = 16;   // square tiles rendered as one task; a multiple of 4 (4x4 ray packets)
  int threads = 0;         // worker threads; 0 = all cores. Output is identical for any value
  // Render luminance (0.2126 R + 0.7152 G + 0.0722 B, one channel) instead of linear RGB, so
  // that shading reads and writes one channel (and the texture's grey copy: Texture::SampleGrey),
  // when the scene's lights and ambient term are grey (with coloured lighting the renderer
  // keeps RGB and the sensor takes the luminance). Not a JSON key: ReadSimOptions sets it from
  // the sensor's output (!sensor.rgb) for the render and bench commands.
  bool grey_radiance = false;
  void Check() const;      // InputError naming the field, source "render options"
};

RenderOptions ReadRenderOptions(const nlohmann::json& render, const std::string& source);
nlohmann::json ToJson(const RenderOptions& options);

}  // namespace loopbench::sim
