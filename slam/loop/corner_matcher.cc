#include "slam/loop/corner_matcher.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>
#include <opencv2/imgproc.hpp>

#include "slam/io/error.h"
#include "slam/loop/circle_corroboration.h"
#include "slam/loop/circle_descriptor.h"
#include "slam/loop/corner_tracking.h"
#include "slam/loop/fast_atan2.h"
#include "slam/loop/local_image_map.h"
#include "slam/loop/triple_prefilter.h"

namespace loopbench::loop {
namespace {

constexpr int kDescriptorPyramidLevels = 6;

// Counter-based randomness: the draw of (seed, trial, k) never depends on earlier draws' order.
std::uint64_t SplitMix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}
std::uint64_t Draw(std::uint64_t seed, std::uint64_t trial, std::uint64_t k) {
  return SplitMix64(SplitMix64(SplitMix64(seed) ^ trial) ^ (k + 1));
}

cv::Mat ToGrey(const cv::Mat& image) {
  if (image.empty() || image.type() == CV_8UC1) return image;
  cv::Mat grey;
  if (image.type() == CV_8UC3) {
    cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
  } else if (image.type() == CV_8UC4) {
    cv::cvtColor(image, grey, cv::COLOR_BGRA2GRAY);
  } else {
    LB_CHECK(false, "expected an 8-bit grey, BGR or BGRA image");
  }
  return grey;
}

cv::Point2d ToD(const cv::Point2f& p) { return {p.x, p.y}; }

// Margin of the angle pre-test through FastAtan2, whose error stays under 2e-6 rad.
constexpr double kApproxAngleMarginRad = 1e-5;

// The rotation of the triple about the circle centres: mean of the three direction changes.
double MeanRotationRad(const Circle& a, const Circle& b, const cv::Point2d (&pa)[3], const cv::Point2d (&pb)[3]) {
  double sum_cos = 0, sum_sin = 0;
  for (int k = 0; k < 3; ++k) {
    const cv::Point2d u = pa[k] - a.centre_px, v = pb[k] - b.centre_px;
    const double angle = std::atan2(u.x * v.y - u.y * v.x, u.x * v.x + u.y * v.y);
    sum_cos += std::cos(angle);
    sum_sin += std::sin(angle);
  }
  return std::atan2(sum_sin, sum_cos);
}


// The candidates' corners of image 1 binned into square cells of the triple neighbourhood's
// size, so that a trial looks at 3 x 3 cells instead of every candidate (trials run in the
// thousands, candidates in the hundreds).
class CandidateGrid {
 public:
  // cell_px = 0: one cell (the whole image).
  void Build(const std::vector<int>& candidates, const std::vector<IndexMatch>& initial,
             const std::vector<cv::Point2f>& corners_a, double cell_px) {
    cell_px_ = cell_px > 0 ? cell_px : 0;
    float max_x = 0, max_y = 0;
    for (const int i : candidates) {
      const cv::Point2f& p = corners_a[static_cast<size_t>(initial[static_cast<size_t>(i)].a)];
      max_x = std::max(max_x, p.x);
      max_y = std::max(max_y, p.y);
    }
    cols_ = cell_px_ > 0 ? static_cast<int>(max_x / cell_px_) + 1 : 1;
    rows_ = cell_px_ > 0 ? static_cast<int>(max_y / cell_px_) + 1 : 1;
    cells_.assign(static_cast<size_t>(cols_ * rows_), {});
    for (const int i : candidates) {
      const cv::Point2f& p = corners_a[static_cast<size_t>(initial[static_cast<size_t>(i)].a)];
      cells_[static_cast<size_t>(CellY(p.y) * cols_ + CellX(p.x))].push_back(i);
    }
  }
  // The candidates whose cell neighbours the point's cell and that pass `keep`, in ascending index
  // order (the order the draws index into, so results do not depend on the binning). Filtering
  // before sorting: the filter drops about two thirds of the 3 x 3 cells' candidates.
  template <typename Keep>
  void Near(const cv::Point2f& p, Keep keep, std::vector<int>* out) const {
    out->clear();
    const int cx = CellX(p.x), cy = CellY(p.y);
    for (int y = std::max(0, cy - 1); y <= std::min(rows_ - 1, cy + 1); ++y) {
      for (int x = std::max(0, cx - 1); x <= std::min(cols_ - 1, cx + 1); ++x) {
        for (const int i : cells_[static_cast<size_t>(y * cols_ + x)]) {
          if (keep(i)) out->push_back(i);
        }
      }
    }
    std::sort(out->begin(), out->end());
  }

 private:
  int CellX(float x) const { return cell_px_ > 0 ? std::clamp(static_cast<int>(x / cell_px_), 0, cols_ - 1) : 0; }
  int CellY(float y) const { return cell_px_ > 0 ? std::clamp(static_cast<int>(y / cell_px_), 0, rows_ - 1) : 0; }
  double cell_px_ = 0;
  int cols_ = 1, rows_ = 1;
  std::vector<std::vector<int>> cells_;
};

// Drops the circle pairs that no other agrees with (CorroboratedCircles), and their matches;
// their corners of image 1 are free again for growth. match_circle / match_corner: for each
// match, the circle pair that made it and its corner.
void DropUncorroboratedCircles(const CornerMatcherOptions& options, const std::vector<int>& match_circle,
                               const std::vector<int>& match_corner, std::vector<char>* matched_a,
                               CornerMatchResult* result) {
  if (result->circles.size() < 2) return;
  const std::vector<int> kept =
      CorroboratedCircles(result->circles, {options.circle_agreement_px, options.circle_agreement_fraction});
  std::vector<int> new_index(result->circles.size(), -1);
  std::vector<CirclePair> kept_circles;
  for (const int c : kept) {
    new_index[static_cast<size_t>(c)] = static_cast<int>(kept_circles.size());
    kept_circles.push_back(result->circles[static_cast<size_t>(c)]);
  }
  std::vector<PointMatch> kept_matches;
  for (size_t m = 0; m < result->matches.size(); ++m) {
    if (new_index[static_cast<size_t>(match_circle[m])] >= 0) {
      kept_matches.push_back(result->matches[m]);
    } else {
      (*matched_a)[static_cast<size_t>(match_corner[m])] = 0;
    }
  }
  result->uncorroborated_circles = static_cast<int>(result->circles.size() - kept_circles.size());
  result->circles = std::move(kept_circles);
  result->matches = std::move(kept_matches);
}

// Seconds since `start`, and restarts it: consecutive calls time consecutive stages.
double Lap(std::chrono::steady_clock::time_point* start) {
  const auto now = std::chrono::steady_clock::now();
  const double seconds = std::chrono::duration<double>(now - *start).count();
  *start = now;
  return seconds;
}

// The descriptor pyramids of both images, built by the first search that computes a descriptor
// and shared by the rest.
struct DescriptorPyramids {
  ImagePyramid a, b;
};

// One search: steps 2-6 with the draws of `seed`, corroboration, growth and the fundamental-matrix
// filter. `result_ptr` holds the corners and the initial matches and receives the rest; `clock`
// times its stages (see Lap).
void SearchHypothesis(const cv::Mat& grey_a, const cv::Mat& grey_b, const CornerMatcherOptions& options,
                      std::uint64_t seed, DescriptorPyramids* pyramids, CornerMatchResult* result_ptr,
                      std::chrono::steady_clock::time_point* clock) {
  CornerMatchResult& result = *result_ptr;
  const std::vector<IndexMatch>& initial = result.initial_matches;
  const CircleDescriptorOptions descriptor_options{options.descriptor_radius_px, options.descriptor_support_scale};
  const double theta_rad = options.theta_deg * M_PI / 180;
  const TripleBounds triple_bounds{options.min_radius_px, options.max_radius_px, options.max_scale_ratio, theta_rad};
  const double neighbourhood_sq = options.triple_neighbourhood_px * options.triple_neighbourhood_px;
  std::vector<char> alive(initial.size(), 1);
  std::vector<char> matched_a(result.corners_a.size(), 0);
  std::vector<char> used_b(result.corners_b.size(), 0);
  std::vector<int> candidates;
  CandidateGrid grid;
  // Each candidate's partners for a triple, found when it is first drawn and kept until the
  // candidates change (after an accepted circle): most trials redraw a known first match.
  std::vector<std::vector<int>> neighbours_of(initial.size());
  std::vector<char> neighbours_known(initial.size(), 0);
  // The neighbours' corners in both images as separate coordinate arrays, for the prefilter's
  // batch (kept with the lists, cleared with them).
  struct NeighbourCoordinates {
    std::vector<double> a_x, a_y, b_x, b_y;
  };
  std::vector<NeighbourCoordinates> coordinates_of(initial.size());
  std::vector<std::int64_t> may_pass;
  auto rebuild_candidates = [&] {
    candidates.clear();
    for (size_t i = 0; i < initial.size(); ++i) {
      if (alive[i] && !matched_a[static_cast<size_t>(initial[i].a)] && !used_b[static_cast<size_t>(initial[i].b)]) {
        candidates.push_back(static_cast<int>(i));
      }
    }
    grid.Build(candidates, initial, result.corners_a, options.triple_neighbourhood_px);
    for (std::vector<int>& list : neighbours_of) list.clear();
    for (NeighbourCoordinates& xy : coordinates_of) xy = {};
    std::fill(neighbours_known.begin(), neighbours_known.end(), 0);
  };
  rebuild_candidates();
  auto radius_ok = [&](const Circle& circle) {
    return circle.radius_px >= options.min_radius_px && circle.radius_px <= options.max_radius_px;
  };
  // For each match so far, the circle pair that made it and its corner of image 1.
  std::vector<int> match_circle, match_corner;

  // Steps 2-6: random triples until the trial budget is spent or no triple is left.
  // A lone accepted circle pair gets more descriptor pairs to find a second one (see
  // CornerMatcherOptions::single_circle_extra_descriptor_pairs).
  auto descriptor_budget = [&] {
    return options.max_descriptor_pairs + (result.circles.size() == 1 ? options.single_circle_extra_descriptor_pairs : 0);
  };
  for (int trial = 0; trial < options.max_trials && result.descriptor_pairs < descriptor_budget() &&
                      static_cast<int>(result.circles.size()) < options.max_circles;
       ++trial) {
    if (candidates.size() < 3) break;
    ++result.trials;
    const auto t = static_cast<std::uint64_t>(trial);
    const int first = candidates[Draw(seed, t, 0) % candidates.size()];
    const IndexMatch& first_match = initial[static_cast<size_t>(first)];
    const cv::Point2f& anchor = result.corners_a[static_cast<size_t>(first_match.a)];
    std::vector<int>& neighbours = neighbours_of[static_cast<size_t>(first)];
    if (!neighbours_known[static_cast<size_t>(first)]) {
      neighbours_known[static_cast<size_t>(first)] = 1;
      grid.Near(
          anchor,
          [&](int i) {
            // Top-k candidates: one corner may appear in several; a triple needs three distinct
            // corners on each side.
            const IndexMatch& match = initial[static_cast<size_t>(i)];
            if (match.a == first_match.a || match.b == first_match.b) return false;
            const cv::Point2f d = result.corners_a[static_cast<size_t>(match.a)] - anchor;
            return neighbourhood_sq == 0 || d.x * d.x + d.y * d.y <= neighbourhood_sq;
          },
          &neighbours);
      NeighbourCoordinates& xy = coordinates_of[static_cast<size_t>(first)];
      xy.a_x.reserve(neighbours.size());
      xy.a_y.reserve(neighbours.size());
      xy.b_x.reserve(neighbours.size());
      xy.b_y.reserve(neighbours.size());
      for (const int i : neighbours) {
        const IndexMatch& match = initial[static_cast<size_t>(i)];
        xy.a_x.push_back(result.corners_a[static_cast<size_t>(match.a)].x);
        xy.a_y.push_back(result.corners_a[static_cast<size_t>(match.a)].y);
        xy.b_x.push_back(result.corners_b[static_cast<size_t>(match.b)].x);
        xy.b_y.push_back(result.corners_b[static_cast<size_t>(match.b)].y);
      }
    }
    if (neighbours.size() < 2) continue;
    // The second match is drawn; the third is the first neighbour, from a drawn start, that
    // passes every geometric test with the other two. Drawing it too would need all three
    // matches right by chance; searching it needs only two, which under a large view change
    // (a tenth of the initial matches right, say) makes a consistent triple ten times likelier
    // per trial, for the price of a few cheap angle tests.
    const size_t j = Draw(seed, t, 1) % neighbours.size();
    const size_t start = Draw(seed, t, 2) % (neighbours.size() - 1);
    int triple[3] = {first, neighbours[j], -1};
    cv::Point2d pa[3], pb[3];
    std::optional<Circle> circle_a, circle_b;
    for (int m = 0; m < 2; ++m) {
      const IndexMatch& match = initial[static_cast<size_t>(triple[m])];
      pa[m] = ToD(result.corners_a[static_cast<size_t>(match.a)]);
      pb[m] = ToD(result.corners_b[static_cast<size_t>(match.b)]);
    }
    // Most thirds fail; the polynomial form of the tests below rejects them for a fraction of the
    // cost and never rejects one the tests accept (triple_prefilter.h).
    const TriplePrefilter prefilter(triple_bounds, pa[0], pa[1], pb[0], pb[1]);
    const NeighbourCoordinates& xy = coordinates_of[static_cast<size_t>(first)];
    may_pass.resize(neighbours.size());
    prefilter.MayPassBatch(xy.a_x.data(), xy.a_y.data(), xy.b_x.data(), xy.b_y.data(), neighbours.size(),
                           may_pass.data());
    for (size_t step = 0; step + 1 < neighbours.size(); ++step) {
      size_t k = (start + step) % (neighbours.size() - 1);
      if (k >= j) ++k;
      if (!may_pass[k]) continue;
      const IndexMatch& third = initial[static_cast<size_t>(neighbours[k])];
      if (initial[static_cast<size_t>(triple[1])].a == third.a || initial[static_cast<size_t>(triple[1])].b == third.b) {
        continue;
      }
      pa[2] = ToD(result.corners_a[static_cast<size_t>(third.a)]);
      pb[2] = ToD(result.corners_b[static_cast<size_t>(third.b)]);
      // Eq. (4)-(5).
      circle_a = CircleThrough(pa[0], pa[1], pa[2]);
      circle_b = CircleThrough(pb[0], pb[1], pb[2]);
      if (!circle_a || !circle_b) continue;
      if (!radius_ok(*circle_a) || !radius_ok(*circle_b)) continue;
      const double scale = circle_b->radius_px / circle_a->radius_px;
      if (scale > options.max_scale_ratio || scale < 1 / options.max_scale_ratio) continue;
      // Eq. (6), first with the polynomial arctangent (within 2e-6 rad, hence the margin): the
      // search runs it on most neighbours, and libm's atan2 was a third of the search's time.
      if (!AnglesAgree(SubtendedAnglesRad(circle_a->centre_px, pa[0], pa[1], pa[2], FastAtan2),
                       SubtendedAnglesRad(circle_b->centre_px, pb[0], pb[1], pb[2], FastAtan2),
                       theta_rad + kApproxAngleMarginRad) ||
          !AnglesAgree(SubtendedAnglesRad(circle_a->centre_px, pa[0], pa[1], pa[2]),
                       SubtendedAnglesRad(circle_b->centre_px, pb[0], pb[1], pb[2]), theta_rad)) {
        continue;
      }
      triple[2] = neighbours[k];
      break;
    }
    if (triple[2] < 0) continue;
    ++result.angle_tests_passed;

    // Step 4: the circles' SIFT descriptors.
    if (pyramids->a.levels.empty()) {
      pyramids->a = BuildPyramid(grey_a, kDescriptorPyramidLevels);
      pyramids->b = BuildPyramid(grey_b, kDescriptorPyramidLevels);
    }
    double orientation_a, orientation_b;
    if (options.orientation == "x1") {
      const cv::Point2d da = pa[0] - circle_a->centre_px, db = pb[0] - circle_b->centre_px;
      orientation_a = std::atan2(da.y, da.x);
      orientation_b = std::atan2(db.y, db.x);
    } else {
      orientation_a = DominantOrientationRad(pyramids->a, *circle_a, descriptor_options);
      orientation_b = DominantOrientationRad(pyramids->b, *circle_b, descriptor_options);
    }
    const cv::Mat descriptor_a = CircleSiftDescriptor(pyramids->a, *circle_a, orientation_a, descriptor_options);
    const cv::Mat descriptor_b = CircleSiftDescriptor(pyramids->b, *circle_b, orientation_b, descriptor_options);
    ++result.descriptor_pairs;
    if (cv::countNonZero(descriptor_a) == 0 || cv::countNonZero(descriptor_b) == 0) continue;
    const double distance = cv::norm(descriptor_a, descriptor_b, cv::NORM_L2);
    if (!(distance < options.descriptor_max_distance)) continue;

    CirclePair pair{*circle_a, *circle_b, {triple[0], triple[1], triple[2]}, distance,
                    MeanRotationRad(*circle_a, *circle_b, pa, pb)};
    const double rotation = options.klt_predict_rotation ? pair.rotation_rad : 0.0;

    // Step 5: KLT of the unmatched corners of image 1 inside the accepted circle.
    const double region_sq = std::pow(options.klt_region_scale * circle_a->radius_px, 2);
    std::vector<int> inside;
    for (size_t corner = 0; corner < result.corners_a.size(); ++corner) {
      if (matched_a[corner]) continue;
      const cv::Point2d d = ToD(result.corners_a[corner]) - circle_a->centre_px;
      // The triple's corners sit on the boundary; the tolerance keeps them in whatever the rounding.
      if (d.x * d.x + d.y * d.y <= region_sq * (1 + 1e-9) + 1e-6) inside.push_back(static_cast<int>(corner));
    }
    // The triple's own affine map where asked for and plausible, else eq. (7)'s similarity.
    std::optional<LocalImageMap> map;
    if (options.klt_warp == "affine") {
      map = TripleAffineMap(pa, pb, circle_a->centre_px, options.max_scale_ratio, options.max_affine_anisotropy);
    }
    if (!map) map = SimilarityMap(*circle_a, *circle_b, rotation);
    for (const CornerTrack& track : TrackInsideCircle(grey_a, grey_b, *map, options.klt_region_scale * circle_a->radius_px,
                                                inside, result.corners_a, options)) {
      matched_a[static_cast<size_t>(track.corner)] = 1;
      bool in_triple = false;
      for (const int m : triple) in_triple |= initial[static_cast<size_t>(m)].a == track.corner;
      result.matches.push_back(
          {result.corners_a[static_cast<size_t>(track.corner)], track.b, in_triple ? MatchOrigin::kCircle : MatchOrigin::kKlt});
      match_circle.push_back(static_cast<int>(result.circles.size()));
      match_corner.push_back(track.corner);
      ++pair.num_matches;
    }
    // The triple leaves the candidates even where KLT dropped a corner of it.
    for (const int m : triple) {
      alive[static_cast<size_t>(m)] = 0;
      used_b[static_cast<size_t>(initial[static_cast<size_t>(m)].b)] = 1;
    }
    result.circles.push_back(pair);
    rebuild_candidates();
  }
  if (options.corroborate_circles) DropUncorroboratedCircles(options, match_circle, match_corner, &matched_a, &result);
  result.success = !result.circles.empty();
  result.timings.circles_s = Lap(clock);
  if (!result.success) {
    result.message = "no circle pair accepted";
    return;
  }
  GrowMatches(grey_a, grey_b, options, &matched_a, &result);
  result.timings.grow_s = Lap(clock);
  FilterByFundamental(options, &result);
  result.timings.filter_s = Lap(clock);
  if (static_cast<int>(result.matches.size()) < options.min_matches) {
    result.message = "only " + std::to_string(result.matches.size()) + " correspondences, fewer than min_matches (" +
                     std::to_string(options.min_matches) + "): unverified";
    result.matches.clear();
    result.success = false;
  }
}

}  // namespace

std::uint64_t HypothesisSeed(std::uint64_t seed, int hypothesis) {
  return hypothesis == 0 ? seed : SplitMix64(seed ^ (0xD1B54A32D192ED03ull * static_cast<std::uint64_t>(hypothesis)));
}

CornerMatcher::CornerMatcher(CornerMatcherOptions options) : options_(std::move(options)) { options_.Check(); }

CornerMatchResult CornerMatcher::Match(const cv::Mat& image_a, const cv::Mat& image_b) const {
  return MatchWith(image_a, nullptr, image_b);
}

CornerMatchResult CornerMatcher::Match(const cv::Mat& image_a, const std::vector<cv::Point2f>& corners_a,
                                       const cv::Mat& image_b) const {
  return MatchWith(image_a, &corners_a, image_b);
}

CornerMatchResult CornerMatcher::MatchWith(const cv::Mat& image_a, const std::vector<cv::Point2f>* given_corners_a,
                                           const cv::Mat& image_b) const {
  CornerMatchResult result;
  auto clock = std::chrono::steady_clock::now();
  const cv::Mat grey_a = ToGrey(image_a), grey_b = ToGrey(image_b);
  // Harris needs its border and a 3x3 neighbourhood; smaller images have no corners.
  const int min_side = 2 * std::max(1, options_.harris.border_px) + 3;
  auto detect = [&](const cv::Mat& grey) {
    if (grey.empty() || grey.cols < min_side || grey.rows < min_side) return std::vector<cv::Point2f>{};
    return features::DetectHarrisCorners(grey, options_.harris);
  };
  if (given_corners_a != nullptr) {
    // The patches and descriptors need the same margin as detected corners have.
    const float border = static_cast<float>(std::max(options_.harris.border_px, options_.ncc_window_px / 2 + 1));
    for (const cv::Point2f& p : *given_corners_a) {
      if (p.x >= border && p.y >= border && p.x < grey_a.cols - 1 - border && p.y < grey_a.rows - 1 - border) {
        result.corners_a.push_back(p);
      }
    }
  } else {
    result.corners_a = detect(grey_a);
  }
  result.corners_b = detect(grey_b);
  result.timings.corners_s = Lap(&clock);
  if (result.corners_a.size() < 3 || result.corners_b.size() < 3) {
    result.message = "fewer than 3 corners in an image";
    return result;
  }

  // Step 1: NCC of every corner pair as one matrix product, then winner-take-all.
  const int half_window = options_.ncc_window_px / 2;
  const NormalisedPatches patches_a = ExtractNormalisedPatches(grey_a, result.corners_a, half_window);
  const NormalisedPatches patches_b = ExtractNormalisedPatches(grey_b, result.corners_b, half_window);
  const cv::Mat scores = NccMatrix(patches_a, patches_b);
  result.initial_matches =
      MutualTopKMatches(scores, options_.ncc_candidates, static_cast<float>(options_.ncc_min_score));
  const std::vector<IndexMatch>& initial = result.initial_matches;
  result.timings.ncc_s = Lap(&clock);
  if (initial.size() < 3) {
    result.message = "fewer than 3 initial NCC matches";
    return result;
  }

  // Independent searches (CornerMatcherOptions::hypotheses, HypothesisSeed): one search is the
  // paper's matcher with the seed itself. The one with the most final correspondences is kept,
  // the first of equals; its timings are the sum over all searches.
  DescriptorPyramids pyramids;
  CornerMatchResult best;
  const CornerMatchTimings shared_timings = result.timings;
  CornerMatchTimings search_timings;
  for (int h = 0; h < options_.hypotheses; ++h) {
    // The corners and initial matches for the search; the last (with one search, the only) takes
    // them over instead of copying them.
    CornerMatchResult attempt = h + 1 == options_.hypotheses ? std::move(result) : result;
    attempt.timings = {};
    SearchHypothesis(grey_a, grey_b, options_, HypothesisSeed(options_.seed, h), &pyramids, &attempt, &clock);
    search_timings += attempt.timings;
    attempt.hypothesis = h;
    const bool better = h == 0 || (attempt.success && (!best.success || attempt.matches.size() > best.matches.size()));
    if (better) best = std::move(attempt);
  }
  best.timings = shared_timings;
  best.timings += search_timings;
  return best;
}

}  // namespace loopbench::loop
