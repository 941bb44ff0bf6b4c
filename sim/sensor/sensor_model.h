// The camera sensor between the renderer's linear radiance and the 8-bit images of a dataset:
// exposure (gain, per-frame jitter), vignetting, shot and read noise, gamma, quantisation.
//
// Order of operations per pixel (DESIGN.md: seeded per frame, independent of threads):
//   x * gain * frame_jitter -> * vignetting(r) -> electrons (* full_well_e)
//   -> + N(0, electrons + read_noise_e^2) -> / full_well_e, clamp to [0, 1] -> ^(1/gamma) -> round(255 v)
// With `enabled = false` only the last three steps remain: round(clamp(x)^(1/gamma) * 255).
#pragma once

#include <cstdint>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <string>

#include "sim/sensor/gamma_encoder.h"

namespace loopbench::sim {

struct SensorOptions {
  // false: an ideal sensor (clamp, gamma and quantisation only, no gain, vignetting or noise),
  // so that tests can predict every pixel exactly.
  bool enabled = true;
  // Per-frame exposure change (auto-exposure hunting, flicker): gain multiplied by
  // 1 + N(0, (pct/100)^2), seeded by (seed, frame index) only, shared by both cameras of the rig.
  double exposure_jitter_pct = 3;
  // Electrons at full scale. Shot noise is Gaussian with variance = signal electrons, so the
  // relative noise at full scale is 1/sqrt(full_well_e) (~0.9 % for 12000 e-, the order of the
  // 1/3" machine-vision CCDs of Bumblebee-class rigs: about 1 grey level at mid grey). 4000 e-
  // (a small phone-class pixel) drowns the stereo signal of low-contrast texture in noise.
  double full_well_e = 12000;
  // Gaussian read noise sigma in electrons, added to every pixel whatever its signal.
  double read_noise_e = 6;
  // Global exposure multiplier applied to the linear radiance before anything else.
  double gain = 1.0;
  // Output encoding: value = linear^(1/gamma); 1 keeps the output linear.
  double gamma = 2.2;
  // Relative fall-off at the image corner, in [0, 1): the corner pixel gets 1 - vignetting of the
  // centre's exposure. Shape: cos^4 of a lens whose corner ray is at 45 deg, normalised so the
  // corner value is exactly 1 - vignetting (see VignettingFactor).
  double vignetting = 0.25;
  // >1: the renderer averages this many sub-poses over the exposure; the sensor only carries it.
  int motion_blur_samples = 1;
  // Exposure time as a fraction of the frame interval, in [0, 1], for motion blur.
  double exposure_time_fraction = 0.5;
  // Output 3-channel BGR instead of grey (grey = luminance of linear RGB, before noise and gamma).
  bool rgb = false;

  // InputError naming the field ("sensor.read_noise_e") on a value out of range; `source` is the
  // file (or "--set") named in the error.
  void Check(const std::string& source = "sensor options") const;
};

// `j` is the "sensor" object of a config (null: defaults). Unknown keys are errors.
SensorOptions ReadSensorOptions(const nlohmann::json& j, const std::string& source);
nlohmann::json ToJson(const SensorOptions& options);

// Multiplier of the exposure at pixel (x, y) of a width x height image: 1 at the centre,
// 1 - vignetting at the corner pixel centres.
double VignettingFactor(double vignetting, int x, int y, int width, int height);

// The exposure multiplier of a frame: gain * (1 + jitter), the same for every camera of the rig.
double FrameGain(const SensorOptions& options, std::uint64_t seed, int frame_index);

class SensorModel {
 public:
  explicit SensorModel(SensorOptions options);

  // radiance: CV_32FC3 linear RGB (R, G, B channel order), 1.0 = full scale, or CV_32FC1
  // linear luminance (grey output only). Returns CV_8UC1 (grey, from the luminance
  // 0.2126 R + 0.7152 G + 0.0722 B of linear RGB), or CV_8UC3 BGR when options.rgb. The noise
  // of each pixel and channel is a counter-based hash of (seed, frame_index, camera_index,
  // pixel, channel), so the output never depends on thread count or order.
  // camera_index: 0 left, 1 right.
  cv::Mat Apply(const cv::Mat& radiance, std::uint64_t seed, int frame_index, int camera_index) const;

  const SensorOptions& options() const { return options_; }

 private:
  // VignettingFactor() of every pixel of a width x height image, computed at the first frame of
  // that size (the same values, without two divisions per pixel and frame).
  std::shared_ptr<const cv::Mat> VignettingTable(int width, int height) const;

  SensorOptions options_;
  GammaEncoder encoder_;  // of 1 / options_.gamma
  mutable std::mutex vignetting_mutex_;
  mutable std::shared_ptr<const cv::Mat> vignetting_;  // CV_64FC1, of the last size asked for
};

}  // namespace loopbench::sim
