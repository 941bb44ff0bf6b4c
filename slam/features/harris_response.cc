#include "slam/features/harris_response.h"

#include <bit>
#include <cstdint>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "slam/io/error.h"

namespace loopbench::features {
namespace {

// BORDER_REFLECT_101 of index i into [0, n) (n >= 2; |overshoot| < n).
int Reflect101(int i, int n) {
  if (i < 0) return -i;
  if (i >= n) return 2 * n - 2 - i;
  return i;
}

// window = running + entering; running = window - leaving (one product plane of one row).
void SlideWindow(const std::int32_t* __restrict entering, const std::int32_t* __restrict leaving, int width,
                 std::int32_t* __restrict running, std::int32_t* __restrict window) {
  for (int x = 0; x < width; ++x) {
    window[x] = running[x] + entering[x];
    running[x] = window[x] - leaving[x];
  }
}

// The response of one row from its window sums; exact products in double (they stay below 2^53).
// Compiled for AVX2 too where the machine has it (chosen at run time; no FMA, so the same bits).
__attribute__((target_clones("avx2", "default"))) void ResponseRow(const std::int32_t* a, const std::int32_t* b,
                                                                  const std::int32_t* c, int width, double harris_k,
                                                                  double scale4, float* out) {
  for (int x = 0; x < width; ++x) {
    const double sa = a[x], sb = b[x], sc = c[x], trace = sa + sc;
    out[x] = static_cast<float>((sa * sc - sb * sb - harris_k * trace * trace) * scale4);
  }
}

// max(start, values[0..n)) for start >= 0. Compared as the floats' bit patterns: positive floats
// order like them and negative ones are negative integers, below start. An integer maximum
// vectorises; a float one does not (the compiler must keep its NaN semantics).
__attribute__((target_clones("avx2", "default"))) float RowMaximum(const float* values, int n, float start) {
  std::int32_t best = std::bit_cast<std::int32_t>(start);
  for (int i = 0; i < n; ++i) {
    const std::int32_t bits = std::bit_cast<std::int32_t>(values[i]);
    best = bits > best ? bits : best;
  }
  return std::bit_cast<float>(best);
}

// Row r's gradient products summed over 3 columns (the default block), from grey rows
// reflect(r - 1), r, reflect(r + 1): the 3x3 Sobel of cv::Sobel(..., BORDER_REFLECT_101) as sums of
// integers, so the same values as the planes below in one cache-resident pass. `vertical_sum`,
// `vertical_difference`: scratch of width + 2.
__attribute__((target_clones("avx2", "default"))) void Block3RowSums(const std::uint8_t* above, const std::uint8_t* row,
                                                                    const std::uint8_t* below, int width,
                                                                    std::int32_t* __restrict vertical_sum,
                                                                    std::int32_t* __restrict vertical_difference,
                                                                    std::int32_t* __restrict products,
                                                                    std::int32_t* __restrict xx, std::int32_t* __restrict xy,
                                                                    std::int32_t* __restrict yy) {
  // Columns -1 and width reflected (BORDER_REFLECT_101) into slots 0 and width + 1.
  for (int x = 0; x < width; ++x) {
    vertical_sum[x + 1] = above[x] + 2 * row[x] + below[x];
    vertical_difference[x + 1] = below[x] - above[x];
  }
  vertical_sum[0] = vertical_sum[2];
  vertical_difference[0] = vertical_difference[2];
  vertical_sum[width + 1] = vertical_sum[width - 1];
  vertical_difference[width + 1] = vertical_difference[width - 1];
  std::int32_t* p_xx = products;
  std::int32_t* p_xy = products + width;
  std::int32_t* p_yy = products + 2 * static_cast<size_t>(width);
  for (int x = 0; x < width; ++x) {
    const std::int32_t u = vertical_sum[x + 2] - vertical_sum[x];
    const std::int32_t v = vertical_difference[x] + 2 * vertical_difference[x + 1] + vertical_difference[x + 2];
    p_xx[x] = u * u;
    p_xy[x] = u * v;
    p_yy[x] = v * v;
  }
  const std::int32_t* planes[3] = {p_xx, p_xy, p_yy};
  std::int32_t* outs[3] = {xx, xy, yy};
  for (int p = 0; p < 3; ++p) {
    const std::int32_t* source = planes[p];
    std::int32_t* out = outs[p];
    out[0] = source[1] + source[0] + source[1];
    for (int x = 1; x + 1 < width; ++x) out[x] = source[x - 1] + source[x] + source[x + 1];
    out[width - 1] = source[width - 2] + source[width - 1] + source[width - 2];
  }
}

// out = a + b + c (one product plane of three rows: the vertical window of the default block).
__attribute__((target_clones("avx2", "default"))) void AddRows(const std::int32_t* a, const std::int32_t* b,
                                                              const std::int32_t* c, int width,
                                                              std::int32_t* __restrict out) {
  for (int x = 0; x < width; ++x) out[x] = a[x] + b[x] + c[x];
}

// The default 3x3 block in one pass over the rows, with the row sums of three rows in a ring
// instead of whole-image Sobel images and product planes: the same integers (sums of exact
// integer terms do not depend on their order), so the same response, at a third of the memory
// traffic that made the general path below the larger part of the corner stage.
void ComputeHarrisResponseBlock3(const cv::Mat& grey_u8, double harris_k, double scale4, cv::Mat* response,
                                 float* max_response) {
  const int width = grey_u8.cols, height = grey_u8.rows;
  thread_local std::vector<std::int32_t> scratch;
  const size_t w = static_cast<size_t>(width);
  scratch.resize(2 * (w + 2) + 3 * w + 9 * w + 3 * w);
  std::int32_t* const vertical_sum = scratch.data();
  std::int32_t* const vertical_difference = vertical_sum + w + 2;
  std::int32_t* const products = vertical_difference + w + 2;
  std::int32_t* const ring = products + 3 * w;  // 3 rows x 3 planes
  std::int32_t* const window = ring + 9 * w;     // 3 planes
  auto ring_row = [&](int r, int plane) { return ring + (static_cast<size_t>(r % 3) * 3 + plane) * w; };
  auto grey_row = [&](int r) { return grey_u8.ptr<std::uint8_t>(Reflect101(r, height)); };
  auto fill = [&](int r) {
    Block3RowSums(grey_row(r - 1), grey_row(r), grey_row(r + 1), width, vertical_sum, vertical_difference, products,
                  ring_row(r, 0), ring_row(r, 1), ring_row(r, 2));
  };
  response->create(height, width, CV_32FC1);
  fill(0);
  fill(1);
  float max_value = 0;
  for (int y = 0; y < height; ++y) {
    if (y >= 1 && y + 1 < height) fill(y + 1);
    const int up = Reflect101(y - 1, height), down = Reflect101(y + 1, height);
    for (int p = 0; p < 3; ++p) AddRows(ring_row(up, p), ring_row(y, p), ring_row(down, p), width, window + p * w);
    float* out = response->ptr<float>(y);
    ResponseRow(window, window + w, window + 2 * w, width, harris_k, scale4, out);
    max_value = RowMaximum(out, width, max_value);
  }
  if (max_response != nullptr) *max_response = max_value;
}

}  // namespace

void ComputeHarrisResponse(const cv::Mat& grey_u8, int block_size_px, double harris_k, cv::Mat* response,
                           float* max_response) {
  LB_CHECK(grey_u8.type() == CV_8UC1 && grey_u8.cols >= 2 && grey_u8.rows >= 2, "expected a CV_8UC1 image of 2x2 or more");
  LB_CHECK(block_size_px >= 2 && block_size_px <= 31, "block size out of [2, 31]");
  const int width = grey_u8.cols, height = grey_u8.rows, block = block_size_px, anchor = block_size_px / 2;
  LB_CHECK(anchor < width && anchor < height, "image smaller than the Harris block");
  // cv::cornerHarris scales the Sobel output by 1 / (4 block 255); its response is that scale to
  // the fourth times the integer one.
  const double scale = 1.0 / (4.0 * block * 255.0);
  const double scale4 = scale * scale * scale * scale;
  if (block == 3) {
    ComputeHarrisResponseBlock3(grey_u8, harris_k, scale4, response, max_response);
    return;
  }
  // Buffers kept per thread: fresh megabyte allocations page-fault on every frame.
  thread_local cv::Mat dx, dy;
  thread_local std::vector<std::int32_t> row_sums;  // 3 planes: horizontal window sums of xx, xy, yy
  thread_local std::vector<std::int32_t> products, extended;
  cv::Sobel(grey_u8, dx, CV_16S, 1, 0, 3, 1, 0, cv::BORDER_REFLECT_101);
  cv::Sobel(grey_u8, dy, CV_16S, 0, 1, 3, 1, 0, cv::BORDER_REFLECT_101);
  const size_t plane = static_cast<size_t>(width) * height;
  row_sums.resize(3 * plane);
  products.resize(3 * static_cast<size_t>(width));
  extended.resize(static_cast<size_t>(width + block));
  // Gradient products (|Sobel| <= 1020, so a product is <= 1.05e6 and a 31x31 window sum stays
  // below 2^31) and their horizontal window sums, exact in integers.
  for (int y = 0; y < height; ++y) {
    const std::int16_t* gx = dx.ptr<std::int16_t>(y);
    const std::int16_t* gy = dy.ptr<std::int16_t>(y);
    std::int32_t* xx = products.data();
    std::int32_t* xy = xx + width;
    std::int32_t* yy = xy + width;
    for (int x = 0; x < width; ++x) {
      const std::int32_t u = gx[x], v = gy[x];
      xx[x] = u * u;
      xy[x] = u * v;
      yy[x] = v * v;
    }
    for (int p = 0; p < 3; ++p) {
      const std::int32_t* source = products.data() + static_cast<size_t>(p) * width;
      std::int32_t* out = row_sums.data() + p * plane + static_cast<size_t>(y) * width;
      // extended[j] = source[reflect(j - anchor)] for j in [0, width + block - 1).
      for (int j = 0; j < width + block - 1; ++j) extended[static_cast<size_t>(j)] = source[Reflect101(j - anchor, width)];
      std::int32_t sum = 0;
      for (int j = 0; j < block; ++j) sum += extended[static_cast<size_t>(j)];
      out[0] = sum;
      for (int x = 1; x < width; ++x) {
        sum += extended[static_cast<size_t>(x + block - 1)] - extended[static_cast<size_t>(x - 1)];
        out[x] = sum;
      }
    }
  }
  // Vertical window sums as running column sums over reflected row indices, then the response.
  response->create(height, width, CV_32FC1);
  std::vector<std::int32_t> column(3 * static_cast<size_t>(width), 0);
  std::int32_t* col_a = column.data();
  std::int32_t* col_b = col_a + width;
  std::int32_t* col_c = col_b + width;
  auto row_of = [&](int p, int row) { return row_sums.data() + p * plane + static_cast<size_t>(row) * width; };
  // The window of row 0 less its last row: each row adds its last row and then drops its first.
  for (int j = 0; j + 1 < block; ++j) {
    const int row = Reflect101(j - anchor, height);
    for (int p = 0; p < 3; ++p) {
      const std::int32_t* source = row_of(p, row);
      std::int32_t* sums = column.data() + static_cast<size_t>(p) * width;
      for (int x = 0; x < width; ++x) sums[x] += source[x];
    }
  }
  float max_value = 0;
  thread_local std::vector<std::int32_t> window_a, window_b, window_c;
  window_a.resize(static_cast<size_t>(width));
  window_b.resize(static_cast<size_t>(width));
  window_c.resize(static_cast<size_t>(width));
  // Plain pointers: a thread_local's address is looked up on every use inside a loop.
  std::int32_t* const sum_a = window_a.data();
  std::int32_t* const sum_b = window_b.data();
  std::int32_t* const sum_c = window_c.data();
  for (int y = 0; y < height; ++y) {
    // Row y's window: rows y - anchor .. y - anchor + block - 1 (reflected); the running sums
    // hold all but the last, and after this row all but the first.
    const int enter = Reflect101(y - anchor + block - 1, height), leave = Reflect101(y - anchor, height);
    const std::int32_t *in_a = row_of(0, enter), *in_b = row_of(1, enter), *in_c = row_of(2, enter);
    const std::int32_t *out_a = row_of(0, leave), *out_b = row_of(1, leave), *out_c = row_of(2, leave);
    float* out = response->ptr<float>(y);
    // Small loops of one type each, so that each vectorises.
    SlideWindow(in_a, out_a, width, col_a, sum_a);
    SlideWindow(in_b, out_b, width, col_b, sum_b);
    SlideWindow(in_c, out_c, width, col_c, sum_c);
    ResponseRow(sum_a, sum_b, sum_c, width, harris_k, scale4, out);
    max_value = RowMaximum(out, width, max_value);
  }
  if (max_response != nullptr) *max_response = max_value;
}

}  // namespace loopbench::features
