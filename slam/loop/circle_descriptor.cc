#include "slam/loop/circle_descriptor.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "slam/io/error.h"
#include "slam/loop/affine_warp.h"
#include "slam/loop/fast_atan2.h"

namespace loopbench::loop {
namespace {

constexpr int kCells = 4;
constexpr int kOrientationBins = 8;
constexpr int kHistogramBins = 36;

double HalfWindow(const CircleDescriptorOptions& options) {
  return options.canonical_radius_px * options.support_scale;
}

// For u in [1, cols - 1): the gradient of row `centre` by central differences, its magnitude times
// the column's and the row's Gaussian weight, and its orientation in bins of 2 pi / 8, in [0, 8].
// Compiled for AVX2 too where the machine has it (chosen at run time; no FMA, so the same bits).
__attribute__((target_clones("avx2", "default"))) void GradientRow(const float* above, const float* centre,
                                                                  const float* below, const float* column_weight,
                                                                  float row_weight, float bins_per_rad, int cols,
                                                                  float* magnitude, float* orientation) {
  for (int u = 1; u < cols - 1; ++u) {
    const float gx = centre[u + 1] - centre[u - 1];
    const float gy = below[u] - above[u];
    magnitude[u] = std::sqrt(gx * gx + gy * gy) * column_weight[u] * row_weight;
    const float bin = static_cast<float>(FastAtan2(gy, gx)) * bins_per_rad;
    orientation[u] = bin < 0 ? bin + kOrientationBins : bin;
  }
}

// For u in [1, cols - 1): the trilinear votes of the pixel's weighted magnitude into its 2 x 2
// cells and 2 orientation bins, w = magnitude wy wx times (1 - fo) and fo, in the order and
// association of the serial form (so the same bits), and its lower orientation bin (mod 8: the
// bin may round up to exactly kOrientationBins).
__attribute__((target_clones("avx2", "default"))) void SpreadVotes(const float* magnitude, const float* orientation,
                                                                  const float* column_lower, const float* column_upper,
                                                                  float row_lower, float row_upper, int cols,
                                                                  float* votes, int* lower_bin) {
  for (int u = 1; u < cols - 1; ++u) {
    const float weighted = magnitude[u];
    const float bin = orientation[u];
    const int o0 = static_cast<int>(bin);
    const float fo = bin - static_cast<float>(o0);
    lower_bin[u] = o0 & (kOrientationBins - 1);
    const float wy[2] = {row_lower, row_upper};
    const float wx[2] = {column_lower[u], column_upper[u]};
    float* vote = votes + static_cast<size_t>(u) * 8;
    for (int dy = 0; dy < 2; ++dy) {
      for (int dx = 0; dx < 2; ++dx) {
        const float w = weighted * wy[dy] * wx[dx];
        vote[(dy * 2 + dx) * 2] = w * (1 - fo);
        vote[(dy * 2 + dx) * 2 + 1] = w * fo;
      }
    }
  }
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
  // cv::warpAffine's bits (INTER_LINEAR, BORDER_REPLICATE) without its setup cost (affine_warp.h).
  cv::Mat patch;
  WarpAffineLinearReplicate(pyramid.levels[static_cast<size_t>(level)], patch_to_level, cv::Size(side, side), &patch);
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
  // The spatial part of SIFT's trilinear binning is separable too: a pixel's column alone fixes
  // its cell column and weight, its row its cell row. So each is computed once per column and
  // row, and the per-pixel work is the gradient, its orientation bin and eight additions. The
  // histogram carries a border cell on every side, so pixels of the outer half-cells need no
  // bounds tests; the border is dropped at the end.
  constexpr int kPadded = kCells + 2;
  float padded[kPadded * kPadded * kOrientationBins] = {};
  struct Axis {
    int cell = 0;         // padded index of the lower cell
    float weight = 0;     // Gaussian weight of the pixel
    float fraction = 0;   // share of the upper cell
    bool inside = false;  // within the window (cells -1 .. kCells)
  };
  std::vector<Axis> axis(static_cast<size_t>(patch.cols));
  for (int k = 0; k < patch.cols; ++k) {
    const double d = k - half;
    // Cell coordinate in [-0.5, kCells - 0.5] over the window [-radius, radius].
    const double c = (d + radius) / (2 * radius) * kCells - 0.5;
    Axis& entry = axis[static_cast<size_t>(k)];
    entry.inside = c > -1 && c < kCells;
    if (!entry.inside) continue;
    const int lower = static_cast<int>(std::floor(c));
    entry.cell = lower + 1;
    entry.fraction = static_cast<float>(c - lower);
    entry.weight = static_cast<float>(std::exp(-d * d / (2 * sigma * sigma)));
  }
  const float bins_per_rad = static_cast<float>(kOrientationBins / (2 * M_PI));
  // Per row, first every pixel's weighted gradient magnitude and orientation (in bins), a loop
  // without branches that vectorises, then the serial binning. The same operations in the same
  // order as one fused loop, so the same bits, at half the time: the arctangent's divisions and
  // selects dominated the fused loop.
  const int cols = patch.cols;
  std::vector<float> column_weight(static_cast<size_t>(cols));
  for (int u = 0; u < cols; ++u) column_weight[static_cast<size_t>(u)] = axis[static_cast<size_t>(u)].weight;
  std::vector<float> magnitude(static_cast<size_t>(cols)), orientation(static_cast<size_t>(cols));
  std::vector<float> column_lower(static_cast<size_t>(cols)), column_upper(static_cast<size_t>(cols));
  for (int u = 0; u < cols; ++u) {
    column_lower[static_cast<size_t>(u)] = 1 - axis[static_cast<size_t>(u)].fraction;
    column_upper[static_cast<size_t>(u)] = axis[static_cast<size_t>(u)].fraction;
  }
  // The eight votes of every pixel of a row, [pixel][dy][dx][o0 or o1], and its lower orientation
  // bin: computed in a second branch-free loop, so that only the additions stay serial.
  std::vector<float> votes(static_cast<size_t>(cols) * 8);
  std::vector<int> lower_bin(static_cast<size_t>(cols));
  for (int v = 1; v < patch.rows - 1; ++v) {
    const Axis& row = axis[static_cast<size_t>(v)];
    if (!row.inside) continue;
    GradientRow(patch.ptr<float>(v - 1), patch.ptr<float>(v), patch.ptr<float>(v + 1), column_weight.data(), row.weight,
                bins_per_rad, cols, magnitude.data(), orientation.data());
    SpreadVotes(magnitude.data(), orientation.data(), column_lower.data(), column_upper.data(), 1 - row.fraction,
                row.fraction, cols, votes.data(), lower_bin.data());
    for (int u = 1; u < cols - 1; ++u) {
      const Axis& column = axis[static_cast<size_t>(u)];
      if (!column.inside) continue;
      const float* vote = votes.data() + static_cast<size_t>(u) * 8;
      const int o0 = lower_bin[static_cast<size_t>(u)];
      const int o1 = (o0 + 1) & (kOrientationBins - 1);
      for (int dy = 0; dy < 2; ++dy) {
        float* cells = padded + ((row.cell + dy) * kPadded + column.cell) * kOrientationBins;
        for (int dx = 0; dx < 2; ++dx) {
          cells[dx * kOrientationBins + o0] += vote[(dy * 2 + dx) * 2];
          cells[dx * kOrientationBins + o1] += vote[(dy * 2 + dx) * 2 + 1];
        }
      }
    }
  }
  float histogram[kCells * kCells * kOrientationBins];
  for (int y = 0; y < kCells; ++y) {
    for (int x = 0; x < kCells; ++x) {
      std::copy_n(padded + ((y + 1) * kPadded + x + 1) * kOrientationBins, kOrientationBins,
                  histogram + (y * kCells + x) * kOrientationBins);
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
