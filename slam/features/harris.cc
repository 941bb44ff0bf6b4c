#include "slam/features/harris.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <opencv2/imgproc.hpp>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "slam/features/harris_response.h"
#include "slam/io/error.h"
#include "slam/io/json_file.h"

namespace loopbench::features {
namespace {

constexpr const char* kPath = "features.harris";

struct Candidate {
  float response;
  int x;
  int y;
};

cv::Mat ToGrey(const cv::Mat& image) {
  LB_CHECK(!image.empty(), "empty image");
  if (image.type() == CV_8UC1) return image;
  LB_CHECK(image.type() == CV_8UC3, "expected CV_8UC1 or CV_8UC3");
  cv::Mat grey;
  cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
  return grey;
}

// Occupancy of kept corners on a grid of min_distance-sized buckets: a new corner only has to
// look at the 3x3 buckets around it. A bucket holds at most one corner (two corners in one bucket
// would be closer than min_distance on both axes), so the grid is one flat array.
class MinDistanceGrid {
 public:
  MinDistanceGrid(int width, int height, int min_distance_px)
      : cell_(std::max(1, min_distance_px)),
        cols_(width / cell_ + 1),
        rows_(height / cell_ + 1),
        min_distance_(min_distance_px),
        buckets_(static_cast<size_t>(cols_ * rows_), cv::Point(-1, -1)) {}

  bool Free(int x, int y) const {
    if (min_distance_ <= 0) return true;
    const int bx = x / cell_, by = y / cell_;
    for (int j = std::max(0, by - 1); j <= std::min(rows_ - 1, by + 1); ++j) {
      for (int i = std::max(0, bx - 1); i <= std::min(cols_ - 1, bx + 1); ++i) {
        const cv::Point& p = buckets_[static_cast<size_t>(j * cols_ + i)];
        if (p.x >= 0 && std::abs(p.x - x) < min_distance_ && std::abs(p.y - y) < min_distance_) return false;
      }
    }
    return true;
  }
  void Add(int x, int y) { buckets_[static_cast<size_t>((y / cell_) * cols_ + x / cell_)] = {x, y}; }

 private:
  int cell_, cols_, rows_, min_distance_;
  std::vector<cv::Point> buckets_;
};

}  // namespace

void HarrisOptions::Check() const {
  auto fail = [](const char* field, const std::string& expected) {
    throw InputError("options", std::string(kPath) + "." + field, "expected " + expected);
  };
  if (max_corners < 1) fail("max_corners", "at least 1");
  if (!(quality_level > 0 && quality_level < 1)) fail("quality_level", "a value in (0, 1)");
  if (min_distance_px < 0) fail("min_distance_px", "a distance >= 0");
  if (block_size_px < 2 || block_size_px > 31) fail("block_size_px", "a window side in [2, 31]");
  if (!(harris_k > 0 && harris_k < 0.25)) fail("harris_k", "a value in (0, 0.25)");
  if (grid_cols < 1 || grid_cols > 100) fail("grid_cols", "a count in [1, 100]");
  if (grid_rows < 1 || grid_rows > 100) fail("grid_rows", "a count in [1, 100]");
  if (border_px < 0) fail("border_px", "a distance >= 0");
}

HarrisOptions ReadHarrisOptions(const nlohmann::json& object, const std::string& source) {
  HarrisOptions options;
  if (object.is_null()) return options;
  io::JsonFields fields(object, kPath, source);
  fields.Read("max_corners", &options.max_corners);
  fields.Read("quality_level", &options.quality_level);
  fields.Read("min_distance_px", &options.min_distance_px);
  fields.Read("block_size_px", &options.block_size_px);
  fields.Read("harris_k", &options.harris_k);
  fields.Read("grid_cols", &options.grid_cols);
  fields.Read("grid_rows", &options.grid_rows);
  fields.Read("border_px", &options.border_px);
  fields.Finish();
  io::CheckOptionsFrom(options, source);
  return options;
}

nlohmann::json ToJson(const HarrisOptions& options) {
  return {{"max_corners", options.max_corners},         {"quality_level", options.quality_level},
          {"min_distance_px", options.min_distance_px}, {"block_size_px", options.block_size_px},
          {"harris_k", options.harris_k},               {"grid_cols", options.grid_cols},
          {"grid_rows", options.grid_rows},             {"border_px", options.border_px}};
}

cv::Mat HarrisResponse(const cv::Mat& grey_u8, const HarrisOptions& options) {
  cv::Mat response;
  ComputeHarrisResponse(ToGrey(grey_u8), options.block_size_px, options.harris_k, &response);
  return response;
}

std::vector<cv::Point2f> DetectHarrisCorners(const cv::Mat& grey_u8, const HarrisOptions& options) {
  // The response buffer is reused across calls on the same thread: a fresh 300 kB+ allocation
  // per frame costs page faults that took longer than the corner selection itself.
  thread_local cv::Mat response;
  float max_response = 0;
  ComputeHarrisResponse(ToGrey(grey_u8), options.block_size_px, options.harris_k, &response, &max_response);
  const int width = response.cols, height = response.rows;
  std::vector<cv::Point2f> corners;
  if (!(max_response > 0)) return corners;
  const float threshold = static_cast<float>(options.quality_level * max_response);

  // Local maxima of the response over the 3x3 neighbourhood, above the threshold.
  const int border = std::max(1, options.border_px);
  std::vector<Candidate> candidates;
  for (int y = border; y < height - border; ++y) {
    const float* above = response.ptr<float>(y - 1);
    const float* row = response.ptr<float>(y);
    const float* below = response.ptr<float>(y + 1);
    int x = border;
#if defined(__SSE2__)
    // Four pixels at a time, the same comparisons negated (!(r < t) is _mm_cmpnlt_ps, NaN
    // included), so the same candidates in the same order; the scalar scan was most of the time
    // the selection took.
    const __m128 limit = _mm_set1_ps(threshold);
    for (; x + 4 <= width - border; x += 4) {
      const __m128 r = _mm_loadu_ps(row + x);
      __m128 keep = _mm_cmpnlt_ps(r, limit);
      keep = _mm_and_ps(keep, _mm_cmpnlt_ps(r, _mm_loadu_ps(row + x - 1)));
      keep = _mm_and_ps(keep, _mm_cmpnle_ps(r, _mm_loadu_ps(row + x + 1)));
      keep = _mm_and_ps(keep, _mm_cmpnlt_ps(r, _mm_loadu_ps(above + x - 1)));
      keep = _mm_and_ps(keep, _mm_cmpnlt_ps(r, _mm_loadu_ps(above + x)));
      keep = _mm_and_ps(keep, _mm_cmpnlt_ps(r, _mm_loadu_ps(above + x + 1)));
      keep = _mm_and_ps(keep, _mm_cmpnle_ps(r, _mm_loadu_ps(below + x - 1)));
      keep = _mm_and_ps(keep, _mm_cmpnle_ps(r, _mm_loadu_ps(below + x)));
      keep = _mm_and_ps(keep, _mm_cmpnle_ps(r, _mm_loadu_ps(below + x + 1)));
      int mask = _mm_movemask_ps(keep);
      while (mask != 0) {
        const int lane = __builtin_ctz(static_cast<unsigned>(mask));
        candidates.push_back({row[x + lane], x + lane, y});
        mask &= mask - 1;
      }
    }
#endif
    for (; x < width - border; ++x) {
      const float r = row[x];
      if (r < threshold) continue;
      // Strict on one side and non-strict on the other, so a plateau keeps exactly one pixel.
      if (r < row[x - 1] || r <= row[x + 1] || r < above[x - 1] || r < above[x] || r < above[x + 1] ||
          r <= below[x - 1] || r <= below[x] || r <= below[x + 1]) {
        continue;
      }
      candidates.push_back({r, x, y});
    }
  }
  // Strongest first, ties by (y, x): as one 64-bit key (the response's bits, which order like the
  // positive floats they are, inverted; then y and x), since sorting thousands of candidates by a
  // three-field comparator took longer than computing the response.
  LB_CHECK(width < 65536 && height < 65536, "image too large for the corner sort key");
  std::vector<std::uint64_t> keys(candidates.size());
  for (size_t i = 0; i < candidates.size(); ++i) {
    std::uint32_t bits;
    std::memcpy(&bits, &candidates[i].response, sizeof bits);
    keys[i] = (static_cast<std::uint64_t>(~bits) << 32) | (static_cast<std::uint64_t>(candidates[i].y) << 16) |
              static_cast<std::uint64_t>(candidates[i].x);
  }
  std::sort(keys.begin(), keys.end());
  for (size_t i = 0; i < keys.size(); ++i) {
    const int x = static_cast<int>(keys[i] & 0xFFFF), y = static_cast<int>((keys[i] >> 16) & 0xFFFF);
    candidates[i] = {response.ptr<float>(y)[x], x, y};
  }

  const int cells = options.grid_cols * options.grid_rows;
  const int quota = std::max(1, options.max_corners / cells);
  std::vector<int> taken_in_cell(static_cast<size_t>(cells), 0);
  std::vector<char> used(candidates.size(), 0);
  MinDistanceGrid occupied(width, height, options.min_distance_px);
  auto cell_of = [&](const Candidate& c) {
    const int cx = std::min(options.grid_cols - 1, c.x * options.grid_cols / width);
    const int cy = std::min(options.grid_rows - 1, c.y * options.grid_rows / height);
    return cy * options.grid_cols + cx;
  };
  // Pass 1: each cell's share; pass 2: the rest of the budget to the best corners anywhere.
  for (int pass = 0; pass < 2; ++pass) {
    for (size_t i = 0; i < candidates.size(); ++i) {
      if (static_cast<int>(corners.size()) >= options.max_corners) break;
      if (used[i]) continue;
      const Candidate& c = candidates[i];
      const int cell = cell_of(c);
      if (pass == 0 && taken_in_cell[static_cast<size_t>(cell)] >= quota) continue;
      if (!occupied.Free(c.x, c.y)) continue;
      occupied.Add(c.x, c.y);
      used[i] = 1;
      ++taken_in_cell[static_cast<size_t>(cell)];
      corners.emplace_back(static_cast<float>(c.x), static_cast<float>(c.y));
    }
  }
  return corners;
}

}  // namespace loopbench::features
