#include "slam/loop/circle_descriptor.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "slam/io/error.h"
#include "slam/loop/fast_atan2.h"

namespace loopbench::loop {
namespace {

constexpr int kCells = 4;
constexpr int kOrientationBins = 8;
constexpr int kHistogramBins = 36;

double HalfWindow(const CircleDescriptorOptions& options) {
  return options.canonical_radius_px * options.support_scale;
}

}  // namespace

ImagePyramid BuildPyramid(const cv::Mat& grey_u8, int max_levels, int min_side_px) {
  LB_CHECK(grey_u8.type() == CV_8UC1 && !grey_u8.empty(), "expected a non-empty CV_8UC1 image");
  ImagePyramid pyramid;
  cv::Mat level;
  grey_u8.convertTo(level, CV_32FC1);
  pyramid.levels.push_back(level);
  while (static_cast<int>(pyramid.levels.size()) < max_levels) {
    const cv::Mat& last = pyramid.levels.back();
    if ((last.cols + 1) / 2 < min_side_px || (last.rows + 1) / 2 < min_side_px) break;
    cv::Mat next;
    cv::pyrDown(last, next);
    pyramid.levels.push_back(next);
  }
  return pyramid;
}

cv::Mat CanonicalPatch(const ImagePyramid& pyramid, const Circle& circle, double orientation_rad,
                       const CircleDescriptorOptions& options) {
  LB_CHECK(!pyramid.levels.empty() && circle.radius_px > 0, "empty pyramid or degenerate circle");
  // The level on which the circle is at least canonical size, so sampling never skips pixels by
  // more than a factor of 2 (the level's own smoothing covers that).
  const double ratio = circle.radius_px / options.canonical_radius_px;
  int level = ratio > 1 ? static_cast<int>(std::floor(std::log2(ratio))) : 0;
  level = std::clamp(level, 0, static_cast<int>(pyramid.levels.size()) - 1);
  const double level_scale = std::ldexp(1.0, -level);
  // pyrDown keeps the even pixels of the smoothed level, so pixel x of level l is x / 2 of level l + 1.
  const cv::Point2d centre = circle.centre_px * level_scale;
  const double step = circle.radius_px * level_scale / options.canonical_radius_px;
  const int half = static_cast<int>(std::ceil(HalfWindow(options))) + 1;
  const int side = 2 * half + 1;
  const double c = std::cos(orientation_rad) * step, s = std::sin(orientation_rad) * step;
  // Inverse map: patch (u, v) relative to its centre -> level pixel centre + step R(theta) (u, v).
  const cv::Matx23d patch_to_level(c, -s, centre.x - (c * half - s * half), s, c, centre.y - (s * half + c * half));
  cv::Mat patch;
  cv::warpAffine(pyramid.levels[static_cast<size_t>(level)], patch, patch_to_level, cv::Size(side, side),
                 cv::INTER_LINEAR | cv::WARP_INVERSE_MAP, cv::BORDER_REPLICATE);
  return patch;
}

double DominantOrientationRad(const ImagePyramid& pyramid, const Circle& circle,
                              const CircleDescriptorOptions& options) {
  const cv::Mat patch = CanonicalPatch(pyramid, circle, 0.0, options);
  const int half = patch.cols / 2;
  const double radius = HalfWindow(options);
  const double sigma = 0.5 * radius;
  double histogram[kHistogramBins] = {};
  for (int v = 1; v < patch.rows - 1; ++v) {
    for (int u = 1; u < patch.cols - 1; ++u) {
      const double du = u - half, dv = v - half;
      if (du * du + dv * dv > radius * radius) continue;
      const double gx = patch.at<float>(v, u + 1) - patch.at<float>(v, u - 1);
      const double gy = patch.at<float>(v + 1, u) - patch.at<float>(v - 1, u);
      const double weight = std::exp(-(du * du + dv * dv) / (2 * sigma * sigma));
      double bin = FastAtan2(gy, gx) / (2 * M_PI) * kHistogramBins;
      if (bin < 0) bin += kHistogramBins;
      histogram[static_cast<int>(bin) % kHistogramBins] += weight * std::sqrt(gx * gx + gy * gy);
    }
  }
  // SIFT smooths the histogram before taking the peak.
  double smooth[kHistogramBins];
  for (int k = 0; k < kHistogramBins; ++k) {
    const double prev = histogram[(k + kHistogramBins - 1) % kHistogramBins];
    const double next = histogram[(k + 1) % kHistogramBins];
    const double prev2 = histogram[(k + kHistogramBins - 2) % kHistogramBins];
    const double next2 = histogram[(k + 2) % kHistogramBins];
    smooth[k] = (prev2 + next2) / 16 + 4 * (prev + next) / 16 + 6 * histogram[k] / 16;
  }
  const int peak = static_cast<int>(std::max_element(smooth, smooth + kHistogramBins) - smooth);
  const double left = smooth[(peak + kHistogramBins - 1) % kHistogramBins];
  const double right = smooth[(peak + 1) % kHistogramBins];
  const double denominator = left - 2 * smooth[peak] + right;
  const double offset = denominator != 0 ? 0.5 * (left - right) / denominator : 0.0;
  return (peak + 0.5 + offset) * 2 * M_PI / kHistogramBins;
}

cv::Mat CircleSiftDescriptor(const ImagePyramid& pyramid, const Circle& circle, double orientation_rad,
                             const CircleDescriptorOptions& options) {
  const cv::Mat patch = CanonicalPatch(pyramid, circle, orientation_rad, options);
  const int half = patch.cols / 2;
  const double radius = HalfWindow(options);
  const double sigma = radius;
  float histogram[kCells * kCells * kOrientationBins] = {};
  // The Gaussian weight is separable: one exp per row and column instead of one per pixel.
  std::vector<double> weight_1d(static_cast<size_t>(patch.cols));
  for (int k = 0; k < patch.cols; ++k) weight_1d[static_cast<size_t>(k)] = std::exp(-(k - half) * (k - half) / (2 * sigma * sigma));
  for (int v = 1; v < patch.rows - 1; ++v) {
    for (int u = 1; u < patch.cols - 1; ++u) {
      const double du = u - half, dv = v - half;
      // Cell coordinates in [-0.5, kCells - 0.5] over the window [-radius, radius].
      const double cx = (du + radius) / (2 * radius) * kCells - 0.5;
      const double cy = (dv + radius) / (2 * radius) * kCells - 0.5;
      if (cx <= -1 || cx >= kCells || cy <= -1 || cy >= kCells) continue;
      const double gx = patch.at<float>(v, u + 1) - patch.at<float>(v, u - 1);
      const double gy = patch.at<float>(v + 1, u) - patch.at<float>(v - 1, u);
      const double magnitude =
          std::sqrt(gx * gx + gy * gy) * weight_1d[static_cast<size_t>(u)] * weight_1d[static_cast<size_t>(v)];
      double co = FastAtan2(gy, gx) / (2 * M_PI) * kOrientationBins;
      if (co < 0) co += kOrientationBins;
      const int x0 = static_cast<int>(std::floor(cx)), y0 = static_cast<int>(std::floor(cy));
      const int o0 = static_cast<int>(std::floor(co));
      const double fx = cx - x0, fy = cy - y0, fo = co - o0;
      for (int dy = 0; dy < 2; ++dy) {
        const int y = y0 + dy;
        if (y < 0 || y >= kCells) continue;
        const double wy = dy ? fy : 1 - fy;
        for (int dx = 0; dx < 2; ++dx) {
          const int x = x0 + dx;
          if (x < 0 || x >= kCells) continue;
          const double wx = dx ? fx : 1 - fx;
          for (int dorient = 0; dorient < 2; ++dorient) {
            const int o = (o0 + dorient) % kOrientationBins;
            const double wo = dorient ? fo : 1 - fo;
            histogram[(y * kCells + x) * kOrientationBins + o] += static_cast<float>(magnitude * wx * wy * wo);
          }
        }
      }
    }
  }
  cv::Mat descriptor(1, kCells * kCells * kOrientationBins, CV_32FC1, histogram);
  descriptor = descriptor.clone();
  const double norm = cv::norm(descriptor);
  if (!(norm > 1e-9)) return cv::Mat::zeros(descriptor.size(), CV_32FC1);
  descriptor /= norm;
  cv::min(descriptor, 0.2, descriptor);
  const double clipped_norm = cv::norm(descriptor);
  descriptor /= clipped_norm;
  return descriptor;
}

}  // namespace loopbench::loop
