#include "slam/loop/ncc_matrix.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "slam/io/error.h"

namespace loopbench::loop {

NormalisedPatches ExtractNormalisedPatches(const cv::Mat& grey_u8, const std::vector<cv::Point2f>& points,
                                           int half_window_px) {
  LB_CHECK(grey_u8.empty() || grey_u8.type() == CV_8UC1, "expected CV_8UC1");
  LB_CHECK(half_window_px >= 0, "negative window");
  const int side = 2 * half_window_px + 1;
  NormalisedPatches patches;
  patches.rows = cv::Mat::zeros(static_cast<int>(points.size()), side * side, CV_32FC1);
  patches.valid.assign(points.size(), 0);
  for (size_t i = 0; i < points.size(); ++i) {
    const int cx = static_cast<int>(std::lround(points[i].x));
    const int cy = static_cast<int>(std::lround(points[i].y));
    if (cx - half_window_px < 0 || cy - half_window_px < 0 || cx + half_window_px >= grey_u8.cols ||
        cy + half_window_px >= grey_u8.rows) {
      continue;
    }
    float* row = patches.rows.ptr<float>(static_cast<int>(i));
    double sum = 0;
    int k = 0;
    for (int y = cy - half_window_px; y <= cy + half_window_px; ++y) {
      const uchar* pixels = grey_u8.ptr<uchar>(y);
      for (int x = cx - half_window_px; x <= cx + half_window_px; ++x) {
        row[k++] = pixels[x];
        sum += pixels[x];
      }
    }
    const double mean = sum / (side * side);
    double norm_sq = 0;
    for (int j = 0; j < side * side; ++j) {
      row[j] = static_cast<float>(row[j] - mean);
      norm_sq += static_cast<double>(row[j]) * row[j];
    }
    // A flat patch has no correlation with anything; leave its row zero.
    if (norm_sq < 1e-6) {
      for (int j = 0; j < side * side; ++j) row[j] = 0;
      continue;
    }
    const float inv_norm = static_cast<float>(1.0 / std::sqrt(norm_sq));
    for (int j = 0; j < side * side; ++j) row[j] *= inv_norm;
    patches.valid[i] = 1;
  }
  return patches;
}

cv::Mat NccMatrix(const NormalisedPatches& a, const NormalisedPatches& b) {
  if (a.rows.rows == 0 || b.rows.rows == 0) return cv::Mat::zeros(a.rows.rows, b.rows.rows, CV_32FC1);
  LB_CHECK(a.rows.cols == b.rows.cols, "patches of different sizes");
  cv::Mat scores;
  cv::gemm(a.rows, b.rows, 1.0, cv::noArray(), 0.0, scores, cv::GEMM_2_T);
  return scores;
}

std::vector<IndexMatch> MutualBestMatches(const cv::Mat& scores, float min_score) {
  std::vector<IndexMatch> matches;
  if (scores.empty()) return matches;
  LB_CHECK(scores.type() == CV_32FC1, "expected CV_32FC1");
  std::vector<int> best_of_row(static_cast<size_t>(scores.rows), -1);
  std::vector<int> best_of_col(static_cast<size_t>(scores.cols), -1);
  for (int i = 0; i < scores.rows; ++i) {
    const float* row = scores.ptr<float>(i);
    for (int j = 0; j < scores.cols; ++j) {
      int& br = best_of_row[static_cast<size_t>(i)];
      if (br < 0 || row[j] > row[br]) br = j;
      int& bc = best_of_col[static_cast<size_t>(j)];
      if (bc < 0 || row[j] > scores.at<float>(bc, j)) bc = i;
    }
  }
  for (int i = 0; i < scores.rows; ++i) {
    const int j = best_of_row[static_cast<size_t>(i)];
    if (j < 0 || best_of_col[static_cast<size_t>(j)] != i) continue;
    const float score = scores.at<float>(i, j);
    if (score >= min_score) matches.push_back({i, j, score});
  }
  return matches;
}

namespace {

// Keeps the k largest values seen so far in descending order in top[0..k); top starts at -inf.
// k is small (a few candidates), so insertion beats any heap.
inline void InsertTopK(float value, float* top, int k) {
  if (!(value > top[k - 1])) return;
  int slot = k - 1;
  while (slot > 0 && top[slot - 1] < value) {
    top[slot] = top[slot - 1];
    --slot;
  }
  top[slot] = value;
}

// Appends the j with values[j] >= threshold, ascending. Four values are compared at once and
// a group none of which reaches the threshold (nearly all of them) costs one predictable branch.
void AppendColumnsAtLeast(const float* values, int n, float threshold, std::vector<int>* out) {
  int j = 0;
#if defined(__SSE2__)
  const __m128 limit = _mm_set1_ps(threshold);
  for (; j + 4 <= n; j += 4) {
    int mask = _mm_movemask_ps(_mm_cmpge_ps(_mm_loadu_ps(values + j), limit));
    while (mask != 0) {
      const int lane = __builtin_ctz(static_cast<unsigned>(mask));
      out->push_back(j + lane);
      mask &= mask - 1;
    }
  }
#endif
  for (; j < n; ++j) {
    if (values[j] >= threshold) out->push_back(j);
  }
}

}  // namespace

std::vector<IndexMatch> MutualTopKMatches(const cv::Mat& scores, int k, float min_score) {
  LB_CHECK(k >= 1, "k must be >= 1");
  if (k == 1) return MutualBestMatches(scores, min_score);
  std::vector<IndexMatch> matches;
  if (scores.empty()) return matches;
  LB_CHECK(scores.type() == CV_32FC1, "expected CV_32FC1");
  // The k-th largest score of every row and every column, in one row-major pass (the matrix is
  // megabytes; a column-wise pass or a copy per row cost more than the GEMM that made it). Fewer
  // than k values leave -inf, which admits them all.
  const float lowest = -std::numeric_limits<float>::infinity();
  std::vector<float> row_top(static_cast<size_t>(k)), col_top(static_cast<size_t>(scores.cols) * k, lowest);
  std::vector<float> row_kth(static_cast<size_t>(scores.rows)), col_kth(static_cast<size_t>(scores.cols));
  // Only scores of at least min_score enter: a match needs s >= min_score as well as s >= the
  // k-th value, and when fewer than k scores of a row reach min_score its k-th value is below any
  // such s either way (-inf here), so the outcome is the same. Most scores are far below it, so
  // the few that reach it are listed once per row (ascending column) and both passes read only
  // those.
  std::vector<int> row_begin(static_cast<size_t>(scores.rows) + 1, 0), columns;
  for (int i = 0; i < scores.rows; ++i) {
    const float* row = scores.ptr<float>(i);
    const size_t first = columns.size();
    AppendColumnsAtLeast(row, scores.cols, min_score, &columns);
    row_begin[static_cast<size_t>(i) + 1] = static_cast<int>(columns.size());
    std::fill(row_top.begin(), row_top.end(), lowest);
    for (size_t e = first; e < columns.size(); ++e) {
      const int j = columns[e];
      InsertTopK(row[j], row_top.data(), k);
      InsertTopK(row[j], &col_top[static_cast<size_t>(j) * k], k);
    }
    row_kth[static_cast<size_t>(i)] = row_top[static_cast<size_t>(k - 1)];
  }
  for (int j = 0; j < scores.cols; ++j) col_kth[static_cast<size_t>(j)] = col_top[static_cast<size_t>(j) * k + k - 1];
  std::vector<IndexMatch> row_matches;
  for (int i = 0; i < scores.rows; ++i) {
    const float* row = scores.ptr<float>(i);
    row_matches.clear();
    for (int e = row_begin[static_cast<size_t>(i)]; e < row_begin[static_cast<size_t>(i) + 1]; ++e) {
      const int j = columns[static_cast<size_t>(e)];
      const float s = row[j];
      if (s >= row_kth[static_cast<size_t>(i)] && s >= col_kth[static_cast<size_t>(j)]) row_matches.push_back({i, j, s});
    }
    // Ties at the k-th value may admit more than k; keep the k best (stable: lower j first).
    std::stable_sort(row_matches.begin(), row_matches.end(),
                     [](const IndexMatch& x, const IndexMatch& y) { return x.score > y.score; });
    if (row_matches.size() > static_cast<size_t>(k)) row_matches.resize(static_cast<size_t>(k));
    matches.insert(matches.end(), row_matches.begin(), row_matches.end());
  }
  return matches;
}

}  // namespace loopbench::loop
