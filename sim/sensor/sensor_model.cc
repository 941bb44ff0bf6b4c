#include "sim/sensor/sensor_model.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <numbers>
#include <mutex>
#include <opencv2/core/utility.hpp>

#include "slam/io/error.h"
#include "slam/io/json_file.h"

namespace loopbench::sim {
namespace {

constexpr std::uint64_t kGolden = 0x9E3779B97F4A7C15ull;

// splitmix64's finaliser: a bijective mix whose outputs on consecutive counters are independent
// enough for image noise, and which needs no state, so any pixel can be drawn in any order.
std::uint64_t Mix(std::uint64_t z) {
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

// A standard normal from one 64-bit hash (Box-Muller on its two 32-bit halves).
double NormalFromHash(std::uint64_t h) {
  const double u1 = (static_cast<double>(h >> 32) + 0.5) * (1.0 / 4294967296.0);
  const double u2 = (static_cast<double>(h & 0xFFFFFFFFull) + 0.5) * (1.0 / 4294967296.0);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
}

// Stream keys: the frame gain stream must not coincide with any camera's pixel stream.
constexpr std::uint64_t kGainStream = 0x6761696Eull;   // "gain"
constexpr std::uint64_t kPixelStream = 0x70697865ull;  // "pixe"

std::uint64_t StreamKey(std::uint64_t seed, std::uint64_t stream, int frame_index, int camera_index) {
  std::uint64_t key = Mix(seed + kGolden);
  key = Mix(key ^ (stream + kGolden));
  key = Mix(key ^ (static_cast<std::uint64_t>(static_cast<std::uint32_t>(frame_index)) + kGolden));
  key = Mix(key ^ (static_cast<std::uint64_t>(static_cast<std::uint32_t>(camera_index)) + 3 * kGolden));
  return key;
}

}  // namespace

void SensorOptions::Check(const std::string& source) const {
  auto fail = [&](const char* field, const std::string& expected) {
    throw InputError(source, std::string("sensor.") + field, "expected " + expected);
  };
  if (!(exposure_jitter_pct >= 0) || !std::isfinite(exposure_jitter_pct)) fail("exposure_jitter_pct", "a value >= 0");
  if (!(full_well_e > 0) || !std::isfinite(full_well_e)) fail("full_well_e", "a value > 0");
  if (!(read_noise_e >= 0) || !std::isfinite(read_noise_e)) fail("read_noise_e", "a value >= 0");
  if (!(gain > 0) || !std::isfinite(gain)) fail("gain", "a value > 0");
  if (!(gamma > 0) || !std::isfinite(gamma)) fail("gamma", "a value > 0");
  if (!(vignetting >= 0 && vignetting < 1)) fail("vignetting", "a value in [0, 1)");
  if (motion_blur_samples < 1) fail("motion_blur_samples", "an integer >= 1");
  if (!(exposure_time_fraction >= 0 && exposure_time_fraction <= 1)) fail("exposure_time_fraction", "a value in [0, 1]");
}

SensorOptions ReadSensorOptions(const nlohmann::json& j, const std::string& source) {
  SensorOptions options;
  io::JsonFields fields(j, "sensor", source);
  fields.Read("enabled", &options.enabled);
  fields.Read("exposure_jitter_pct", &options.exposure_jitter_pct);
  fields.Read("full_well_e", &options.full_well_e);
  fields.Read("read_noise_e", &options.read_noise_e);
  fields.Read("gain", &options.gain);
  fields.Read("gamma", &options.gamma);
  fields.Read("vignetting", &options.vignetting);
  fields.Read("motion_blur_samples", &options.motion_blur_samples);
  fields.Read("exposure_time_fraction", &options.exposure_time_fraction);
  fields.Read("rgb", &options.rgb);
  fields.Finish();
  options.Check(source);
  return options;
}

nlohmann::json ToJson(const SensorOptions& options) {
  return {{"enabled", options.enabled},
          {"exposure_jitter_pct", options.exposure_jitter_pct},
          {"full_well_e", options.full_well_e},
          {"read_noise_e", options.read_noise_e},
          {"gain", options.gain},
          {"gamma", options.gamma},
          {"vignetting", options.vignetting},
          {"motion_blur_samples", options.motion_blur_samples},
          {"exposure_time_fraction", options.exposure_time_fraction},
          {"rgb", options.rgb}};
}

double VignettingFactor(double vignetting, int x, int y, int width, int height) {
  const double cx = 0.5 * (width - 1), cy = 0.5 * (height - 1);
  const double corner2 = cx * cx + cy * cy;
  if (corner2 <= 0) return 1.0;
  // rho = tan of the ray angle for a lens whose corner ray is at 45 deg; cos^4 = 1 / (1 + rho^2)^2.
  const double rho2 = ((x - cx) * (x - cx) + (y - cy) * (y - cy)) / corner2;
  const double cos4 = 1.0 / ((1.0 + rho2) * (1.0 + rho2));
  const double shape = (1.0 - cos4) / (1.0 - 0.25);  // 0 at the centre, 1 at the corner
  return 1.0 - vignetting * shape;
}

double FrameGain(const SensorOptions& options, std::uint64_t seed, int frame_index) {
  const double jitter = options.exposure_jitter_pct / 100.0 * NormalFromHash(Mix(StreamKey(seed, kGainStream, frame_index, 0)));
  return options.gain * std::max(0.0, 1.0 + jitter);
}

namespace {
SensorOptions Checked(SensorOptions options) {
  options.Check();
  return options;
}
}  // namespace

SensorModel::SensorModel(SensorOptions options) : options_(Checked(std::move(options))), encoder_(1.0 / options_.gamma) {}

std::shared_ptr<const cv::Mat> SensorModel::VignettingTable(int width, int height) const {
  const std::lock_guard<std::mutex> lock(vignetting_mutex_);
  if (vignetting_ == nullptr || vignetting_->cols != width || vignetting_->rows != height) {
    auto table = std::make_shared<cv::Mat>(height, width, CV_64FC1);
    for (int y = 0; y < height; ++y) {
      for (int x = 0; x < width; ++x) table->at<double>(y, x) = VignettingFactor(options_.vignetting, x, y, width, height);
    }
    vignetting_ = std::move(table);
  }
  return vignetting_;
}

cv::Mat SensorModel::Apply(const cv::Mat& radiance, std::uint64_t seed, int frame_index, int camera_index) const {
  LB_CHECK(radiance.type() == CV_32FC3 || (radiance.type() == CV_32FC1 && !options_.rgb),
           "SensorModel::Apply expects CV_32FC3 linear RGB, or CV_32FC1 luminance for grey output");
  const bool grey_in = radiance.type() == CV_32FC1;
  const int width = radiance.cols, height = radiance.rows;
  const int channels = options_.rgb ? 3 : 1;
  cv::Mat out(height, width, options_.rgb ? CV_8UC3 : CV_8UC1);
  const double gain = FrameGain(options_, seed, frame_index);
  const double full_well = options_.full_well_e;
  const double read_variance = options_.read_noise_e * options_.read_noise_e;
  const std::uint64_t key = StreamKey(seed, kPixelStream, frame_index, camera_index);
  const std::shared_ptr<const cv::Mat> vignetting = VignettingTable(width, height);

  // Rows are independent and every pixel draws its own hash, so the parallel loop is bit-identical
  // to a serial one.
  cv::parallel_for_(cv::Range(0, height), [&](const cv::Range& rows) {
    for (int y = rows.start; y < rows.end; ++y) {
      const auto* in = radiance.ptr<cv::Vec3f>(y);
      const auto* in_grey = radiance.ptr<float>(y);
      auto* row = out.ptr<std::uint8_t>(y);
      for (int x = 0; x < width; ++x) {
        double values[3];
        if (grey_in) {
          values[0] = in_grey[x];
        } else if (options_.rgb) {
          values[0] = in[x][2], values[1] = in[x][1], values[2] = in[x][0];  // B, G, R
        } else {
          values[0] = 0.2126 * in[x][0] + 0.7152 * in[x][1] + 0.0722 * in[x][2];
        }
        if (!options_.enabled) {
          for (int c = 0; c < channels; ++c) row[x * channels + c] = encoder_.Encode(values[c]);
          continue;
        }
        const double exposure = gain * vignetting->at<double>(y, x);
        const std::uint64_t pixel = static_cast<std::uint64_t>(y) * width + x;
        for (int c = 0; c < channels; ++c) {
          const double electrons = std::max(0.0, values[c] * exposure * full_well);
          const double noise = NormalFromHash(Mix(key + (pixel * 4 + c + 1) * kGolden));
          const double noisy = electrons + std::sqrt(electrons + read_variance) * noise;
          row[x * channels + c] = encoder_.Encode(noisy / full_well);
        }
      }
    }
  });
  return out;
}

}  // namespace loopbench::sim
