#include "slam/loop/corner_tracking.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include "slam/loop/affine_warp.h"

namespace loopbench::loop {
namespace {

cv::Point2d ToD(const cv::Point2f& p) { return {p.x, p.y}; }

double WindowNcc(const cv::Mat& a, const cv::Mat& b) {
  const cv::Scalar mean_a = cv::mean(a), mean_b = cv::mean(b);
  double ab = 0, aa = 0, bb = 0;
  for (int y = 0; y < a.rows; ++y) {
    for (int x = 0; x < a.cols; ++x) {
      const double da = a.at<float>(y, x) - mean_a[0], db = b.at<float>(y, x) - mean_b[0];
      ab += da * db;
      aa += da * da;
      bb += db * db;
    }
  }
  return aa > 1e-9 && bb > 1e-9 ? ab / std::sqrt(aa * bb) : -1.0;
}

}  // namespace

std::vector<CornerTrack> TrackInsideCircle(const cv::Mat& grey_a, const cv::Mat& grey_b, const LocalImageMap& map,
                                           double region_radius_px, const std::vector<int>& corners,
                                           const std::vector<cv::Point2f>& corners_a,
                                           const CornerMatcherOptions& options) {
  std::vector<CornerTrack> tracks;
  if (corners.empty()) return tracks;
  const int margin = options.klt_window_px / 2 + 2;
  const int half = static_cast<int>(std::ceil(region_radius_px)) + margin;
  const cv::Rect roi = cv::Rect(static_cast<int>(std::lround(map.centre_a.x)) - half,
                                static_cast<int>(std::lround(map.centre_a.y)) - half, 2 * half + 1,
                                2 * half + 1) &
                       cv::Rect(0, 0, grey_a.cols, grey_a.rows);
  if (roi.width < options.klt_window_px || roi.height < options.klt_window_px) return tracks;
  const cv::Mat patch_a = grey_a(roi).clone();
  const cv::Point2d offset(roi.x, roi.y);

  // Patch pixel p -> image 2: A (p + offset - centre_a) + centre_b.
  const cv::Point2d t = map.centre_b + map.Linear(offset - map.centre_a);
  const cv::Matx23d patch_to_b(map.a00, map.a01, t.x, map.a10, map.a11, t.y);
  // cv::warpAffine's bytes (INTER_LINEAR, zero border) without its setup cost (affine_warp.h).
  cv::Mat patch_b;
  WarpAffineLinearZero(grey_b, patch_to_b, roi.size(), &patch_b);

  std::vector<cv::Point2f> start, forward;
  for (const int corner : corners) start.push_back(corners_a[static_cast<size_t>(corner)] - cv::Point2f(offset));
  forward = start;
  const cv::Size window(options.klt_window_px, options.klt_window_px);
  const cv::TermCriteria criteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, options.klt_max_iterations,
                                  options.klt_epsilon_px);
  std::vector<uchar> status_forward, status_backward;
  std::vector<float> error;
  // Both patches' pyramids once, for the forward and the backward pass (each pass would otherwise
  // build both again: on patches this small the pyramids cost more than the tracking). Patch b's
  // without the Scharr derivatives: only the backward pass tracks from it, and when it runs it
  // computes the same derivatives itself (calcOpticalFlowPyrLK does for a pyramid without them),
  // so a circle whose tracks all fail forward never pays for them.
  std::vector<cv::Mat> pyramid_a, pyramid_b;
  const int levels = std::min(
      cv::buildOpticalFlowPyramid(patch_a, pyramid_a, window, options.klt_pyramid_levels),
      cv::buildOpticalFlowPyramid(patch_b, pyramid_b, window, options.klt_pyramid_levels, /*withDerivatives=*/false));
  cv::calcOpticalFlowPyrLK(pyramid_a, pyramid_b, start, forward, status_forward, error, window, levels, criteria,
                           cv::OPTFLOW_USE_INITIAL_FLOW);

  // The tests on the forward track alone come first: only its survivors (about half) are tracked
  // back. KLT tracks every point on its own, so leaving points out changes no other's track.
  const int ncc_half = options.ncc_window_px / 2;
  const double border_b = ncc_half * std::max(1.0, map.max_stretch) + 1;
  std::vector<size_t> survivors;
  std::vector<cv::Point2f> survivor_forward;
  std::vector<cv::Point2d> survivor_in_b;  // the forward track in image b's pixels
  for (size_t k = 0; k < start.size(); ++k) {
    if (!status_forward[k]) continue;
    const cv::Point2f p = forward[k];
    // The shift in image 2's pixels.
    const double shift_px =
        map.similarity ? map.scale * cv::norm(p - start[k]) : cv::norm(map.Linear(ToD(p - start[k])));
    if (shift_px > options.klt_max_shift_px) continue;
    if (p.x < margin || p.y < margin || p.x > roi.width - 1 - margin || p.y > roi.height - 1 - margin) continue;
    const cv::Point2d in_b = t + map.Linear(ToD(p));
    if (in_b.x < border_b || in_b.y < border_b || in_b.x > grey_b.cols - 1 - border_b ||
        in_b.y > grey_b.rows - 1 - border_b) {
      continue;
    }
    survivors.push_back(k);
    survivor_forward.push_back(p);
    survivor_in_b.push_back(in_b);
  }
  if (survivors.empty()) return tracks;
  std::vector<cv::Point2f> backward = survivor_forward;
  cv::calcOpticalFlowPyrLK(pyramid_b, pyramid_a, survivor_forward, backward, status_backward, error, window, levels,
                           criteria, cv::OPTFLOW_USE_INITIAL_FLOW);

  const cv::Size ncc_size(options.ncc_window_px, options.ncc_window_px);
  for (size_t i = 0; i < survivors.size(); ++i) {
    const size_t k = survivors[i];
    if (!status_backward[i]) continue;
    if (cv::norm(backward[i] - start[k]) > options.klt_max_forward_backward_px) continue;
    const cv::Point2f p = survivor_forward[i];
    const cv::Point2d& in_b = survivor_in_b[i];
    cv::Mat window_a, window_b;
    cv::getRectSubPix(patch_a, ncc_size, start[k], window_a, CV_32F);
    cv::getRectSubPix(patch_b, ncc_size, p, window_b, CV_32F);
    if (WindowNcc(window_a, window_b) < options.klt_min_ncc) continue;
    tracks.push_back({corners[k], cv::Point2f(static_cast<float>(in_b.x), static_cast<float>(in_b.y))});
  }
  return tracks;
}

void GrowMatches(const cv::Mat& grey_a, const cv::Mat& grey_b, const CornerMatcherOptions& options,
                 std::vector<char>* matched_a, CornerMatchResult* result) {
  constexpr size_t kNearest = 8;
  // An affine fit needs a fourth match for its residual to check anything.
  constexpr size_t kMinAffineMatches = 4;
  const int cell = options.grow_cell_px;
  const int cols = (grey_a.cols + cell - 1) / cell, rows = (grey_a.rows + cell - 1) / cell;
  const double radius_sq = options.grow_radius_px * options.grow_radius_px;
  size_t first_new = 0;  // matches from here on were added by the previous round
  for (int round = 0; round < options.grow_rounds; ++round) {
    std::vector<std::vector<int>> bins(static_cast<size_t>(cols * rows));
    for (size_t corner = 0; corner < result->corners_a.size(); ++corner) {
      if ((*matched_a)[corner]) continue;
      const cv::Point2f& p = result->corners_a[corner];
      const int cx = std::clamp(static_cast<int>(p.x) / cell, 0, cols - 1);
      const int cy = std::clamp(static_cast<int>(p.y) / cell, 0, rows - 1);
      bins[static_cast<size_t>(cy * cols + cx)].push_back(static_cast<int>(corner));
    }
    const std::vector<PointMatch> snapshot = result->matches;
    std::vector<std::pair<double, size_t>> near;
    std::vector<cv::Point2d> from, to;
    int added = 0;
    for (int cy = 0; cy < rows; ++cy) {
      for (int cx = 0; cx < cols; ++cx) {
        const std::vector<int>& bin = bins[static_cast<size_t>(cy * cols + cx)];
        if (bin.empty()) continue;
        const cv::Point2d centre((cx + 0.5) * cell, (cy + 0.5) * cell);
        // After the first round a cell whose neighbourhood gained no match would fit the same
        // similarity and track the same corners to the same failure: skip it (exact, and most of
        // the cells of later rounds).
        if (round > 0) {
          bool changed = false;
          for (size_t m = first_new; m < snapshot.size() && !changed; ++m) {
            const cv::Point2d d = ToD(snapshot[m].a) - centre;
            changed = d.dot(d) <= radius_sq;
          }
          if (!changed) continue;
        }
        near.clear();
        for (size_t m = 0; m < snapshot.size(); ++m) {
          const cv::Point2d d = ToD(snapshot[m].a) - centre;
          const double d2 = d.dot(d);
          if (d2 <= radius_sq) near.emplace_back(d2, m);
        }
        if (near.size() < 3) continue;
        const size_t n = std::min(near.size(), kNearest);
        std::partial_sort(near.begin(), near.begin() + static_cast<std::ptrdiff_t>(n), near.end());
        from.clear();
        to.clear();
        for (size_t k = 0; k < n; ++k) {
          from.push_back(ToD(snapshot[near[k].second].a));
          to.push_back(ToD(snapshot[near[k].second].b));
        }
        // An affine map from enough matches where asked for (it follows foreshortening, which
        // leaves a similarity's residual above the bound), else the similarity.
        std::optional<LocalImageMap> map;
        double rms_px = 0;
        if (options.klt_warp == "affine" && n >= kMinAffineMatches) {
          map = FitAffine(from, to, centre, options.max_scale_ratio, options.max_affine_anisotropy, &rms_px);
          if (map && rms_px > options.grow_max_residual_px) map.reset();
        }
        if (!map) {
          PointSimilarity similarity;
          if (!FitSimilarity(from, to, &similarity, &rms_px) || rms_px > options.grow_max_residual_px) continue;
          if (similarity.scale > options.max_scale_ratio || similarity.scale < 1 / options.max_scale_ratio) continue;
          const Circle circle_a{centre, 0.5 * cell};
          const Circle circle_b{similarity.Apply(centre), 0.5 * cell * similarity.scale};
          map = SimilarityMap(circle_a, circle_b, similarity.rotation_rad);
        }
        for (const CornerTrack& track : TrackInsideCircle(grey_a, grey_b, *map, 0.75 * cell, bin, result->corners_a, options)) {
          (*matched_a)[static_cast<size_t>(track.corner)] = 1;
          result->matches.push_back({result->corners_a[static_cast<size_t>(track.corner)], track.b, MatchOrigin::kGrow});
          ++added;
        }
      }
    }
    result->grown += added;
    first_new = snapshot.size();
    if (added == 0) break;
  }
}

void FilterByFundamental(const CornerMatcherOptions& options, CornerMatchResult* result) {
  constexpr size_t kMinMatches = 12;
  if (options.fundamental_max_error_px <= 0 || result->matches.size() < kMinMatches) return;
  std::vector<cv::Point2f> a, b;
  for (const PointMatch& m : result->matches) {
    a.push_back(m.a);
    b.push_back(m.b);
  }
  cv::Mat inliers;
  const cv::Mat fundamental =
      cv::findFundamentalMat(a, b, cv::FM_RANSAC, options.fundamental_max_error_px, 0.999,
                             options.fundamental_max_iterations, inliers);
  if (fundamental.empty() || inliers.empty()) return;
  std::vector<PointMatch> kept;
  for (size_t k = 0; k < result->matches.size(); ++k) {
    if (inliers.at<uchar>(static_cast<int>(k))) kept.push_back(result->matches[k]);
  }
  result->fundamental_rejected = static_cast<int>(result->matches.size() - kept.size());
  result->matches = std::move(kept);
}

}  // namespace loopbench::loop
