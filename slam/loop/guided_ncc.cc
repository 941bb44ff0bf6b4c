#include "slam/loop/guided_ncc.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <immintrin.h>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "slam/io/error.h"
#include "slam/loop/circle_descriptor.h"
#include "slam/loop/loop_verifier.h"

namespace loopbench::loop {
namespace {

constexpr int kMaxLevel = 3;  // the keyframe pyramid's levels above the image: down to 1/8
constexpr int kMinLevelSidePx = 16;

// Bilinear sample of a float image at (x, y), clamped to the border.
float Sample(const cv::Mat& image, double x, double y) {
  x = std::clamp(x, 0.0, image.cols - 1.0);
  y = std::clamp(y, 0.0, image.rows - 1.0);
  // Images here are at least 2 x 2 (level 0 is the keyframe image; the others at least 16 px).
  const int x0 = std::min(static_cast<int>(x), image.cols - 2), y0 = std::min(static_cast<int>(y), image.rows - 2);
  const int x1 = x0 + 1, y1 = y0 + 1;
  const double fx = x - x0, fy = y - y0;
  const float* r0 = image.ptr<float>(y0);
  const float* r1 = image.ptr<float>(y1);
  return static_cast<float>((1 - fy) * ((1 - fx) * r0[x0] + fx * r0[x1]) + fy * ((1 - fx) * r1[x0] + fx * r1[x1]));
}

// Offset of a parabola's vertex through (-1, a), (0, b), (1, c), within [-0.5, 0.5].
double PeakOffset(double a, double b, double c) {
  const double denominator = a - 2 * b + c;
  if (!(denominator < 0)) return 0;
  return std::clamp(0.5 * (a - c) / denominator, -0.5, 0.5);
}

// The cross term of NccSearch at positions ox .. ox + 3 of row oy: sum over v, then u, of
// centred[v w + u] * pixels[(oy + v) stride + ox + lane + u], in that order per lane and with a
// separate multiply and add (as the scalar loop compiles without FMA), so every lane holds the
// bits the scalar loop gives.
__attribute__((target("avx2"))) void CrossFourAvx2(const double* centred, int w, const double* pixels, int stride,
                                                   double* out) {
  __m256d cross = _mm256_setzero_pd();
  for (int v = 0; v < w; ++v) {
    const double* t = centred + static_cast<size_t>(v) * w;
    const double* row = pixels + static_cast<size_t>(v) * stride;
    for (int u = 0; u < w; ++u) {
      cross = _mm256_add_pd(cross, _mm256_mul_pd(_mm256_set1_pd(t[u]), _mm256_loadu_pd(row + u)));
    }
  }
  _mm256_storeu_pd(out, cross);
}

double CrossOne(const double* centred, int w, const double* pixels, int stride) {
  double cross = 0;
  for (int v = 0; v < w; ++v) {
    const double* t = centred + static_cast<size_t>(v) * w;
    const double* row = pixels + static_cast<size_t>(v) * stride;
    for (int u = 0; u < w; ++u) cross += t[u] * row[u];
  }
  return cross;
}

// NCC (zero-mean, normalised: TM_CCOEFF_NORMED's measure) of `templ` (side w) at every position
// of `region` (8-bit, side w + 2 r) into scores ((2 r + 1)^2, row-major). Written out rather than
// cv::matchTemplate so that the scores are the same whatever OpenCV's threads and build do.
// Each window's pixel sum and sum of squares are integers, taken from integral images (exact,
// so the same doubles as adding the pixels one by one); the cross term runs four positions at
// once where the CPU has AVX2, with each position's sum in the scalar order.
void NccSearch(const std::vector<double>& templ, int w, const cv::Mat& region, int r, std::vector<double>* scores) {
  const int n = w * w, side = 2 * r + 1, region_side = w + 2 * r;
  LB_CHECK(region.type() == CV_8UC1 && region.rows == region_side && region.cols == region_side, "search region of side w + 2 r");
  double t_sum = 0, t_sq = 0;
  for (const double v : templ) {
    t_sum += v;
    t_sq += v * v;
  }
  const double t_var = t_sq - t_sum * t_sum / n;
  scores->assign(static_cast<size_t>(side * side), -1.0);
  if (!(t_var > 1e-9)) return;  // a flat template matches nothing
  const double t_mean = t_sum / n, t_norm = std::sqrt(t_var);
  std::vector<double> centred(templ.size());
  for (size_t k = 0; k < templ.size(); ++k) centred[k] = (templ[k] - t_mean) / t_norm;

  // The region as doubles (exact) and the integral images of its pixels and their squares.
  const int stride = region_side + 4;  // room for the last 4-lane load of a row
  std::vector<double> pixels(static_cast<size_t>(region_side * stride), 0.0);
  const int integral_side = region_side + 1;
  std::vector<std::int64_t> integral(static_cast<size_t>(integral_side * integral_side), 0),
      integral_sq(integral.size(), 0);
  for (int y = 0; y < region_side; ++y) {
    const uchar* row = region.ptr<uchar>(y);
    std::int64_t line = 0, line_sq = 0;
    for (int x = 0; x < region_side; ++x) {
      pixels[static_cast<size_t>(y * stride + x)] = row[x];
      line += row[x];
      line_sq += static_cast<std::int64_t>(row[x]) * row[x];
      const size_t at = static_cast<size_t>((y + 1) * integral_side + x + 1);
      integral[at] = integral[at - static_cast<size_t>(integral_side)] + line;
      integral_sq[at] = integral_sq[at - static_cast<size_t>(integral_side)] + line_sq;
    }
  }
  auto window = [&](const std::vector<std::int64_t>& table, int ox, int oy) {
    const auto at = [&](int x, int y) { return table[static_cast<size_t>(y * integral_side + x)]; };
    return static_cast<double>(at(ox + w, oy + w) - at(ox, oy + w) - at(ox + w, oy) + at(ox, oy));
  };
  static const bool avx2 = __builtin_cpu_supports("avx2");
  double cross[4];
  for (int oy = 0; oy < side; ++oy) {
    for (int ox = 0; ox < side;) {
      const double* origin = pixels.data() + static_cast<size_t>(oy * stride + ox);
      const int lanes = avx2 && ox + 4 <= side ? 4 : 1;
      if (lanes == 4) {
        CrossFourAvx2(centred.data(), w, origin, stride, cross);
      } else {
        cross[0] = CrossOne(centred.data(), w, origin, stride);
      }
      for (int k = 0; k < lanes; ++k, ++ox) {
        const double sum = window(integral, ox, oy), sq = window(integral_sq, ox, oy);
        const double var = sq - sum * sum / n;
        if (var > 1e-9) (*scores)[static_cast<size_t>(oy * side + ox)] = cross[k] / std::sqrt(var);
      }
    }
  }
}

}  // namespace

void GuidedNccOptions::Check() const {
  auto fail = [](const char* field, const std::string& expected) {
    throw InputError("options", std::string("loop.verify.") + field, "expected " + expected);
  };
  if (window_px < 5 || window_px % 2 == 0 || window_px > 31) fail("guided_ncc_window_px", "an odd size in [5, 31]");
  if (search_radius_px < 2 || search_radius_px > 64) fail("guided_ncc_search_px", "a radius in [2, 64]");
  if (!(min_score > 0 && min_score < 1)) fail("guided_ncc_min_score", "a score in (0, 1)");
  if (!(max_scale >= 1)) fail("guided_ncc_max_scale", "a ratio >= 1");
}

std::vector<PointMatch> GuidedNccMatches(const cv::Mat& current_left, const odometry::Keyframe& keyframe,
                                         const odometry::GlobalMap& map, const geometry::PinholeCamera& camera,
                                         const geometry::Rigid3d& world_from_cam, const GuidedNccOptions& options) {
  LB_CHECK(current_left.type() == CV_8UC1 && keyframe.left.type() == CV_8UC1, "expected 8-bit grey images");
  LB_CHECK(keyframe.landmark_ids.size() == keyframe.corners_px.size(), "keyframe arrays out of step");
  std::vector<PointMatch> matches;
  if (current_left.empty() || keyframe.left.empty()) return matches;
  // The keyframe's pyramid (the circle descriptor's), so that a template shrunk by the scale is
  // sampled from a level smoothed for it (pixel x of level l is x / 2^l of level 0).
  const std::vector<cv::Mat> pyramid = BuildPyramid(keyframe.left, kMaxLevel + 1, kMinLevelSidePx).levels;
  const int half = options.window_px / 2, radius = options.search_radius_px;
  const geometry::Rigid3d cam_from_world = world_from_cam.Inverse();
  const geometry::Rigid3d keyframe_from_world = keyframe.world_from_cam.Inverse();
  const int side = 2 * radius + 1;
  std::vector<double> templ(static_cast<size_t>(options.window_px * options.window_px)), scores;
  for (size_t c = 0; c < keyframe.landmark_ids.size(); ++c) {
    const odometry::Landmark* landmark = FindLandmark(map, keyframe.landmark_ids[c]);
    if (landmark == nullptr) continue;
    const Eigen::Vector3d in_current = cam_from_world * landmark->point_in_world;
    const Eigen::Vector3d in_keyframe = keyframe_from_world * landmark->point_in_world;
    if (!(in_current.z() > 0.05) || !(in_keyframe.z() > 0.05)) continue;
    const auto px = camera.Project(in_current);
    if (!px) continue;
    // The search window must lie inside the current image.
    const int cx = static_cast<int>(std::lround(px->x())), cy = static_cast<int>(std::lround(px->y()));
    if (cx - radius - half < 0 || cy - radius - half < 0 || cx + radius + half >= current_left.cols ||
        cy + radius + half >= current_left.rows) {
      continue;
    }
    // Size in the current image over size in the keyframe image.
    const double scale = in_keyframe.z() / in_current.z();
    if (scale > options.max_scale || scale < 1 / options.max_scale) continue;
    // A template pixel is 1 / scale keyframe pixels; on level l, 1 / (scale 2^l), kept >= 1.
    const int level = std::clamp(scale < 1 ? static_cast<int>(std::floor(std::log2(1 / scale))) : 0, 0,
                                 static_cast<int>(pyramid.size()) - 1);
    const double level_scale = std::ldexp(1.0, -level), step = level_scale / scale;
    const cv::Point2f& corner = keyframe.corners_px[c];
    for (int v = 0; v < options.window_px; ++v) {
      for (int u = 0; u < options.window_px; ++u) {
        templ[static_cast<size_t>(v * options.window_px + u)] =
            Sample(pyramid[static_cast<size_t>(level)], corner.x * level_scale + (u - half) * step,
                   corner.y * level_scale + (v - half) * step);
      }
    }
    const cv::Rect search(cx - radius - half, cy - radius - half, 2 * (radius + half) + 1, 2 * (radius + half) + 1);
    NccSearch(templ, options.window_px, current_left(search), radius, &scores);
    // The best score, the first in row-major order on ties.
    const size_t best_index = static_cast<size_t>(std::max_element(scores.begin(), scores.end()) - scores.begin());
    const double best = scores[best_index];
    if (!(best >= options.min_score)) continue;
    const cv::Point at(static_cast<int>(best_index) % side, static_cast<int>(best_index) / side);
    // A peak on the border of the search may be the slope of one outside it.
    if (at.x == 0 || at.y == 0 || at.x == side - 1 || at.y == side - 1) continue;
    auto score = [&](int x, int y) { return scores[static_cast<size_t>(y * side + x)]; };
    const double dx = PeakOffset(score(at.x - 1, at.y), best, score(at.x + 1, at.y));
    const double dy = PeakOffset(score(at.x, at.y - 1), best, score(at.x, at.y + 1));
    const cv::Point2f in_image(static_cast<float>(search.x + at.x + half + dx), static_cast<float>(search.y + at.y + half + dy));
    matches.push_back({corner, in_image, MatchOrigin::kGuided});
  }
  return matches;
}

}  // namespace loopbench::loop
