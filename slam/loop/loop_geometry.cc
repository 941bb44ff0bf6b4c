#include "slam/loop/loop_geometry.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>

#include "slam/io/error.h"
#include "slam/io/json_file.h"
#include "slam/loop/guided_loop_matches.h"

namespace loopbench::loop {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

cv::Mat ToGrey(const cv::Mat& image) {
  if (image.channels() == 1) return image;
  cv::Mat grey;
  cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
  return grey;
}


Eigen::Vector3d Backproject(const geometry::PinholeCamera& camera, const cv::Point2f& px, double z) {
  return camera.Backproject(Eigen::Vector2d(px.x, px.y), z);
}

// Rigid (no scale) least-squares alignment dst ~ T src.
geometry::Rigid3d Align(const std::vector<Eigen::Vector3d>& src, const std::vector<Eigen::Vector3d>& dst) {
  Eigen::Matrix3Xd a(3, src.size()), b(3, dst.size());
  for (size_t k = 0; k < src.size(); ++k) a.col(k) = src[k], b.col(k) = dst[k];
  const Eigen::Matrix4d t = Eigen::umeyama(a, b, false);
  return geometry::Rigid3d(Eigen::Matrix3d(t.topLeftCorner<3, 3>()), Eigen::Vector3d(t.topRightCorner<3, 1>()));
}

bool IsAlignmentInlier(const Eigen::Vector3d& in_query, const Eigen::Vector3d& moved_match, const LoopGeometryOptions& o) {
  return (in_query - moved_match).norm() <= o.inlier_base_m + o.inlier_per_m * in_query.z();
}

int CountAlignmentInliers(const geometry::Rigid3d& query_from_match, const std::vector<Eigen::Vector3d>& in_match,
                          const std::vector<Eigen::Vector3d>& in_query, const LoopGeometryOptions& o) {
  int count = 0;
  for (size_t i = 0; i < in_match.size(); ++i) count += IsAlignmentInlier(in_query[i], query_from_match * in_match[i], o);
  return count;
}

struct AlignmentHypothesis {
  geometry::Rigid3d query_from_match;
  int inliers = 0;
};

// o.stereo_fallback_hypotheses rigid fits to 3 random point pairs, each with its 3-D inlier
// count (a fixed-seed generator, so the same inputs give the same hypotheses).
std::vector<AlignmentHypothesis> AlignmentHypotheses(const std::vector<Eigen::Vector3d>& in_match,
                                                     const std::vector<Eigen::Vector3d>& in_query, const LoopGeometryOptions& o) {
  std::vector<AlignmentHypothesis> hypotheses;
  const uint32_t n = static_cast<uint32_t>(in_match.size());
  if (n < 3) return hypotheses;
  uint64_t state = 0x9E3779B97F4A7C15ull;
  auto next = [&state](uint32_t bound) {  // splitmix64, reduced to [0, bound)
    uint64_t z = (state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return static_cast<uint32_t>((z ^ (z >> 31)) % bound);
  };
  for (int h = 0; h < o.stereo_fallback_hypotheses; ++h) {
    const uint32_t a = next(n), b = next(n), c = next(n);
    if (a == b || b == c || a == c) continue;
    // A degenerate triple (points nearly collinear) fixes no rotation: skip it.
    const Eigen::Vector3d ab = in_match[b] - in_match[a], ac = in_match[c] - in_match[a];
    if (ab.cross(ac).norm() < 1e-4 * ab.norm() * ac.norm() + 1e-12) continue;
    AlignmentHypothesis hypothesis;
    hypothesis.query_from_match = Align({in_match[a], in_match[b], in_match[c]}, {in_query[a], in_query[b], in_query[c]});
    hypothesis.inliers = CountAlignmentInliers(hypothesis.query_from_match, in_match, in_query, o);
    hypotheses.push_back(hypothesis);
  }
  return hypotheses;
}

// Re-fits the alignment from `estimate` on its inliers (up to o.alignment_iterations times) and
// stores the final pose, inlier count and RMS residual in `result`.
void RefineAlignment(geometry::Rigid3d estimate, const std::vector<Eigen::Vector3d>& in_match, const std::vector<Eigen::Vector3d>& in_query,
                     const LoopGeometryOptions& o, LoopGeometryResult* result) {
  std::vector<int> used;
  for (int iteration = 0; iteration < o.alignment_iterations; ++iteration) {
    std::vector<Eigen::Vector3d> src, dst;
    std::vector<int> now;
    for (size_t i = 0; i < in_match.size(); ++i) {
      if (IsAlignmentInlier(in_query[i], estimate * in_match[i], o)) {
        src.push_back(in_match[i]), dst.push_back(in_query[i]), now.push_back(static_cast<int>(i));
      }
    }
    if (static_cast<int>(src.size()) < 3) break;
    estimate = Align(src, dst);
    const bool converged = now == used;
    used = now;
    if (converged) break;
  }
  double sum2 = 0;
  int count = 0;
  for (size_t i = 0; i < in_match.size(); ++i) {
    if (!IsAlignmentInlier(in_query[i], estimate * in_match[i], o)) continue;
    sum2 += (in_query[i] - estimate * in_match[i]).squaredNorm(), ++count;
  }
  result->aligned_inliers = count;
  result->rms_m = count > 0 ? std::sqrt(sum2 / count) : 0.0;
  result->query_from_match = estimate;
}

}  // namespace

bool UsableDepth(double z_m, const LoopGeometryOptions& options) {
  return std::isfinite(z_m) && z_m >= options.min_depth_m && z_m <= options.max_depth_m;
}

void LoopGeometryOptions::Check() const {
  auto fail = [](const char* field, const char* expected) {
    throw InputError("options", std::string("loop.appearance.geometry.") + field, expected);
  };
  if (!(ratio > 0 && ratio <= 1)) fail("ratio", "expected a ratio in (0, 1]");
  if (!(ransac_threshold_px > 0)) fail("ransac_threshold_px", "expected a distance > 0");
  if (!(ransac_confidence > 0 && ransac_confidence < 1)) fail("ransac_confidence", "expected a value in (0, 1)");
  if (min_essential_inliers < 5) fail("min_essential_inliers", "expected an integer >= 5");
  if (!(min_depth_m > 0 && max_depth_m > min_depth_m)) fail("max_depth_m", "expected 0 < min_depth_m < max_depth_m");
  if (!(inlier_base_m >= 0 && inlier_per_m >= 0 && inlier_base_m + inlier_per_m > 0)) fail("inlier_base_m", "expected thresholds >= 0, not both 0");
  if (alignment_iterations < 1) fail("alignment_iterations", "expected an integer >= 1");
  if (stereo_fallback_hypotheses < 0) fail("stereo_fallback_hypotheses", "expected an integer >= 0");
  if (!(stereo_fallback_distinct_m > 0)) fail("stereo_fallback_distinct_m", "expected a distance > 0");
  if (!(stereo_fallback_max_rival_ratio >= 0)) fail("stereo_fallback_max_rival_ratio", "expected a ratio >= 0");
  if (min_aligned_inliers < 3) fail("min_aligned_inliers", "expected an integer >= 3");
  if (!(max_rms_m > 0)) fail("max_rms_m", "expected a distance > 0");
  if (!(max_rotation_disagreement_deg > 0)) fail("max_rotation_disagreement_deg", "expected an angle > 0");
  if (!(guided_radius_px >= 0)) fail("guided_radius_px", "expected a distance >= 0 (0 = off)");
  if (!(guided_ratio > 0 && guided_ratio <= 1)) fail("guided_ratio", "expected a ratio in (0, 1]");
  if (!(guided_max_distance > 0)) fail("guided_max_distance", "expected a descriptor distance > 0");
  if (guided_min_hypothesis_inliers < 5) fail("guided_min_hypothesis_inliers", "expected an integer >= 5");
  features.Check();
  stereo.Check();
}

LoopGeometryOptions ReadLoopGeometryOptions(const nlohmann::json& object, const std::string& path, const std::string& source) {
  LoopGeometryOptions o;
  if (object.is_null()) return o;
  io::JsonFields fields(object, path, source);
  fields.Read("ratio", &o.ratio);
  fields.Read("ransac_threshold_px", &o.ransac_threshold_px);
  fields.Read("ransac_confidence", &o.ransac_confidence);
  fields.Read("min_essential_inliers", &o.min_essential_inliers);
  fields.Read("min_depth_m", &o.min_depth_m);
  fields.Read("max_depth_m", &o.max_depth_m);
  fields.Read("inlier_base_m", &o.inlier_base_m);
  fields.Read("inlier_per_m", &o.inlier_per_m);
  fields.Read("alignment_iterations", &o.alignment_iterations);
  fields.Read("stereo_fallback_hypotheses", &o.stereo_fallback_hypotheses);
  fields.Read("stereo_fallback_distinct_m", &o.stereo_fallback_distinct_m);
  fields.Read("stereo_fallback_max_rival_ratio", &o.stereo_fallback_max_rival_ratio);
  fields.Read("min_aligned_inliers", &o.min_aligned_inliers);
  fields.Read("max_rms_m", &o.max_rms_m);
  fields.Read("max_rotation_disagreement_deg", &o.max_rotation_disagreement_deg);
  fields.Read("guided_radius_px", &o.guided_radius_px);
  fields.Read("guided_ratio", &o.guided_ratio);
  fields.Read("guided_max_distance", &o.guided_max_distance);
  fields.Read("guided_min_hypothesis_inliers", &o.guided_min_hypothesis_inliers);
  o.features = ReadBowFeatureOptions(fields.Child("features"), path + ".features", source, o.features);
  if (fields.Has("stereo")) o.stereo = features::ReadStereoMatchOptions(fields.Child("stereo"), source);
  fields.Finish();
  io::CheckOptionsFrom(o, source);
  return o;
}

nlohmann::json ToJson(const LoopGeometryOptions& o) {
  return {{"ratio", o.ratio},
          {"ransac_threshold_px", o.ransac_threshold_px},
          {"ransac_confidence", o.ransac_confidence},
          {"min_essential_inliers", o.min_essential_inliers},
          {"min_depth_m", o.min_depth_m},
          {"max_depth_m", o.max_depth_m},
          {"inlier_base_m", o.inlier_base_m},
          {"inlier_per_m", o.inlier_per_m},
          {"alignment_iterations", o.alignment_iterations},
          {"stereo_fallback_hypotheses", o.stereo_fallback_hypotheses},
          {"stereo_fallback_distinct_m", o.stereo_fallback_distinct_m},
          {"stereo_fallback_max_rival_ratio", o.stereo_fallback_max_rival_ratio},
          {"min_aligned_inliers", o.min_aligned_inliers},
          {"max_rms_m", o.max_rms_m},
          {"max_rotation_disagreement_deg", o.max_rotation_disagreement_deg},
          {"guided_radius_px", o.guided_radius_px},
          {"guided_ratio", o.guided_ratio},
          {"guided_max_distance", o.guided_max_distance},
          {"guided_min_hypothesis_inliers", o.guided_min_hypothesis_inliers},
          {"features", ToJson(o.features)},
          {"stereo", features::ToJson(o.stereo)}};
}

StereoFeatures ExtractStereoFeatures(const cv::Mat& left, const cv::Mat& right, const geometry::StereoRig& rig,
                                     const LoopGeometryOptions& options) {
  StereoFeatures out;
  out.sift = ExtractSift(left, options.features);
  out.depth_m.assign(out.sift.keypoints.size(), kNaN);
  std::vector<cv::Point2f> corners;
  for (const auto& k : out.sift.keypoints) corners.push_back(k.pt);
  if (corners.empty()) return out;
  const std::vector<features::StereoMatch> stereo = features::MatchStereo(ToGrey(left), ToGrey(right), corners, options.stereo);
  for (size_t k = 0; k < stereo.size(); ++k) {
    if (stereo[k].valid && stereo[k].disparity_px > 0) out.depth_m[k] = rig.DepthM(stereo[k].disparity_px);
  }
  return out;
}

namespace {

// The seed's geometry: 5-point essential matrix, its t scaled by the stereo depth, refined by
// the 3-D alignment of the essential inliers' stereo points.
LoopGeometryResult EstimateEssentialLoopGeometry(const geometry::PinholeCamera& camera, const std::vector<cv::Point2f>& match_px,
                                                 const std::vector<double>& match_depth_m, const std::vector<cv::Point2f>& query_px,
                                                 const std::vector<double>& query_depth_m, const LoopGeometryOptions& options) {
  LB_CHECK(match_px.size() == query_px.size() && match_px.size() == match_depth_m.size() && query_px.size() == query_depth_m.size(),
           "one depth per point and as many points in both images");
  LoopGeometryResult result;
  result.matches = static_cast<int>(match_px.size());
  if (result.matches < options.min_essential_inliers) {
    result.message = "too few matches (" + std::to_string(result.matches) + ")";
    return result;
  }
  cv::Mat k;
  cv::eigen2cv(camera.K(), k);
  cv::Mat mask;
  // points1 = match, points2 = query: recoverPose returns x_query = R x_match + t.
  const cv::Mat e = cv::findEssentialMat(match_px, query_px, k, cv::RANSAC, options.ransac_confidence, options.ransac_threshold_px, mask);
  if (e.rows != 3 || e.cols != 3) {
    result.message = "5-point RANSAC found no essential matrix";
    return result;
  }
  cv::Mat r_cv, t_cv;
  cv::recoverPose(e, match_px, query_px, k, r_cv, t_cv, mask);
  Eigen::Matrix3d r;
  Eigen::Vector3d t;
  cv::cv2eigen(r_cv, r);
  cv::cv2eigen(t_cv, t);
  std::vector<int> inliers;
  for (int i = 0; i < mask.rows; ++i) {
    if (mask.at<uchar>(i)) inliers.push_back(i);
  }
  result.essential_inliers = static_cast<int>(inliers.size());
  if (result.essential_inliers < options.min_essential_inliers) {
    result.message = "too few essential-matrix inliers (" + std::to_string(result.essential_inliers) + ")";
    return result;
  }
  // Stereo points of the inliers in both cameras.
  std::vector<Eigen::Vector3d> in_match, in_query;
  for (int i : inliers) {
    if (!UsableDepth(match_depth_m[i], options) || !UsableDepth(query_depth_m[i], options)) continue;
    in_match.push_back(Backproject(camera, match_px[i], match_depth_m[i]));
    in_query.push_back(Backproject(camera, query_px[i], query_depth_m[i]));
  }
  if (static_cast<int>(in_match.size()) < options.min_aligned_inliers) {
    result.message = "too few inliers with stereo depth (" + std::to_string(in_match.size()) + ")";
    return result;
  }
  // Metric scale: p_query = R p_match + s t for every point, so s = t . (p_query - R p_match); median.
  std::vector<double> scales;
  for (size_t i = 0; i < in_match.size(); ++i) scales.push_back(t.dot(in_query[i] - r * in_match[i]));
  std::nth_element(scales.begin(), scales.begin() + scales.size() / 2, scales.end());
  result.scale_m = std::max(0.0, scales[scales.size() / 2]);
  geometry::Rigid3d estimate(r, result.scale_m * t);
  RefineAlignment(estimate, in_match, in_query, options, &result);
  result.rotation_disagreement_deg =
      geometry::RotationAngleRad(Eigen::Quaterniond(r).conjugate() * result.query_from_match.rotation) * 180.0 / M_PI;
  if (result.aligned_inliers < options.min_aligned_inliers) {
    result.message = "3-D alignment: too few inliers (" + std::to_string(result.aligned_inliers) + ")";
  } else if (result.rms_m > options.max_rms_m) {
    result.message = "3-D alignment: RMS residual too large";
  } else if (result.rotation_disagreement_deg > options.max_rotation_disagreement_deg) {
    result.message = "3-D alignment disagrees with the essential matrix's rotation";
  } else {
    result.success = true;
    result.message = "ok";
  }
  return result;
}

}  // namespace

LoopGeometryResult EstimateStereoLoopGeometry(const geometry::PinholeCamera& camera, const std::vector<cv::Point2f>& match_px,
                                              const std::vector<double>& match_depth_m, const std::vector<cv::Point2f>& query_px,
                                              const std::vector<double>& query_depth_m, const LoopGeometryOptions& options) {
  LB_CHECK(match_px.size() == query_px.size() && match_px.size() == match_depth_m.size() && query_px.size() == query_depth_m.size(),
           "one depth per point and as many points in both images");
  LoopGeometryResult result;
  result.matches = static_cast<int>(match_px.size());
  std::vector<Eigen::Vector3d> in_match, in_query;
  for (size_t i = 0; i < match_px.size(); ++i) {
    if (!UsableDepth(match_depth_m[i], options) || !UsableDepth(query_depth_m[i], options)) continue;
    in_match.push_back(Backproject(camera, match_px[i], match_depth_m[i]));
    in_query.push_back(Backproject(camera, query_px[i], query_depth_m[i]));
  }
  if (static_cast<int>(in_match.size()) < std::max(3, options.min_aligned_inliers)) {
    result.message = "too few matches with stereo depth (" + std::to_string(in_match.size()) + ")";
    return result;
  }
  const std::vector<AlignmentHypothesis> hypotheses = AlignmentHypotheses(in_match, in_query, options);
  if (hypotheses.empty()) {
    result.message = "stereo alignment: no non-degenerate point triple";
    return result;
  }
  const auto best = std::max_element(hypotheses.begin(), hypotheses.end(),
                                     [](const AlignmentHypothesis& a, const AlignmentHypothesis& b) { return a.inliers < b.inliers; });
  RefineAlignment(best->query_from_match, in_match, in_query, options, &result);
  // The most-supported hypothesis whose camera sits elsewhere: a repeated pattern (the lobby's
  // walls) aligns at more than one pose.
  // Its support counts only the points that the refined pose does not explain too: a pose a
  // metre off still aligns the far points (the tolerance grows with depth), a second place does
  // not share them.
  std::vector<bool> explained(in_match.size());
  for (size_t i = 0; i < in_match.size(); ++i) explained[i] = IsAlignmentInlier(in_query[i], result.query_from_match * in_match[i], options);
  int rival_inliers = 0;
  for (const AlignmentHypothesis& h : hypotheses) {
    const double apart_m = (h.query_from_match.Inverse().translation - result.query_from_match.Inverse().translation).norm();
    if (apart_m <= options.stereo_fallback_distinct_m || h.inliers <= rival_inliers) continue;
    int exclusive = 0;
    for (size_t i = 0; i < in_match.size(); ++i) exclusive += !explained[i] && IsAlignmentInlier(in_query[i], h.query_from_match * in_match[i], options);
    rival_inliers = std::max(rival_inliers, exclusive);
  }
  result.scale_m = result.query_from_match.translation.norm();
  // The pose's own epipolar support over every match, in place of the 5-point inliers.
  const Eigen::Matrix3d k = camera.K();
  const Eigen::Matrix3d k_inv = k.inverse();
  const Eigen::Vector3d& tr = result.query_from_match.translation;
  Eigen::Matrix3d tx;
  tx << 0, -tr.z(), tr.y(), tr.z(), 0, -tr.x(), -tr.y(), tr.x(), 0;
  const Eigen::Matrix3d f = k_inv.transpose() * tx * result.query_from_match.rotation.toRotationMatrix() * k_inv;
  for (size_t i = 0; i < match_px.size(); ++i) {
    const Eigen::Vector3d line = f * Eigen::Vector3d(match_px[i].x, match_px[i].y, 1.0);
    const double norm = std::hypot(line.x(), line.y());
    if (norm <= 0) continue;
    const double distance_px = std::abs(line.dot(Eigen::Vector3d(query_px[i].x, query_px[i].y, 1.0))) / norm;
    result.essential_inliers += distance_px <= options.ransac_threshold_px;
  }
  if (result.aligned_inliers < options.min_aligned_inliers) {
    result.message = "stereo alignment: too few inliers (" + std::to_string(result.aligned_inliers) + ")";
  } else if (result.rms_m > options.max_rms_m) {
    result.message = "stereo alignment: RMS residual too large";
  } else if (result.essential_inliers < options.min_essential_inliers) {
    result.message = "stereo alignment: too few matches on its epipolar lines (" + std::to_string(result.essential_inliers) + ")";
  } else if (rival_inliers > options.stereo_fallback_max_rival_ratio * result.aligned_inliers) {
    result.message = "stereo alignment: ambiguous (" + std::to_string(rival_inliers) +  " inliers of its own at a pose more than stereo_fallback_distinct_m away)";
  } else {
    result.success = true;
    result.stereo_only = true;
    result.message = "ok (stereo alignment)";
  }
  return result;
}

LoopGeometryResult EstimateLoopGeometry(const geometry::PinholeCamera& camera, const std::vector<cv::Point2f>& match_px,
                                        const std::vector<double>& match_depth_m, const std::vector<cv::Point2f>& query_px,
                                        const std::vector<double>& query_depth_m, const LoopGeometryOptions& options) {
  const LoopGeometryResult essential = EstimateEssentialLoopGeometry(camera, match_px, match_depth_m, query_px, query_depth_m, options);
  if (essential.success || options.stereo_fallback_hypotheses == 0) return essential;
  LoopGeometryResult stereo = EstimateStereoLoopGeometry(camera, match_px, match_depth_m, query_px, query_depth_m, options);
  if (stereo.success) return stereo;
  LoopGeometryResult failed = essential;
  failed.message += "; " + stereo.message;
  return failed;
}

namespace {

// Lowe's ratio test over all features: (query, match) feature pairs.
std::vector<FeaturePair> RatioTestPairs(const StereoFeatures& match, const StereoFeatures& query, double ratio) {
  std::vector<FeaturePair> pairs;
  if (match.sift.descriptors.empty() || query.sift.descriptors.empty() || match.sift.descriptors.rows < 2) return pairs;
  cv::BFMatcher matcher(cv::NORM_L2);
  std::vector<std::vector<cv::DMatch>> knn;
  matcher.knnMatch(query.sift.descriptors, match.sift.descriptors, knn, 2);
  for (const auto& pair : knn) {
    if (pair.size() < 2 || pair[0].distance >= ratio * pair[1].distance) continue;
    pairs.push_back({pair[0].queryIdx, pair[0].trainIdx});
  }
  return pairs;
}

// The core on feature pairs.
LoopGeometryResult EstimateFromPairs(const geometry::PinholeCamera& camera, const StereoFeatures& match, const StereoFeatures& query,
                                     const std::vector<FeaturePair>& pairs, const LoopGeometryOptions& options) {
  std::vector<cv::Point2f> match_px, query_px;
  std::vector<double> match_depth, query_depth;
  for (const FeaturePair& p : pairs) {
    query_px.push_back(query.sift.keypoints[static_cast<size_t>(p.query)].pt);
    query_depth.push_back(query.depth_m[static_cast<size_t>(p.query)]);
    match_px.push_back(match.sift.keypoints[static_cast<size_t>(p.match)].pt);
    match_depth.push_back(match.depth_m[static_cast<size_t>(p.match)]);
  }
  return EstimateLoopGeometry(camera, match_px, match_depth, query_px, query_depth, options);
}

}  // namespace

LoopGeometryResult EstimateLoopGeometry(const geometry::PinholeCamera& camera, const StereoFeatures& match,
                                        const StereoFeatures& query, const LoopGeometryOptions& options) {
  const std::vector<FeaturePair> pairs = RatioTestPairs(match, query, options.ratio);
  LoopGeometryResult result = EstimateFromPairs(camera, match, query, pairs, options);
  if (result.success || options.guided_radius_px <= 0) return result;
  // The hypothesis: the same geometry with relaxed counts and no quality test.
  LoopGeometryOptions relaxed = options;
  relaxed.min_essential_inliers = options.guided_min_hypothesis_inliers;
  relaxed.min_aligned_inliers = 3;
  relaxed.max_rms_m = std::numeric_limits<double>::infinity();
  relaxed.max_rotation_disagreement_deg = 180;
  const LoopGeometryResult hypothesis = EstimateFromPairs(camera, match, query, pairs, relaxed);
  if (!hypothesis.success) return result;
  LoopGeometryResult guided = EstimateGuidedLoopGeometry(camera, match, query, hypothesis.query_from_match, options);
  if (!guided.success) {
    result.message += "; guided: " + guided.message;
    return result;
  }
  guided.message += " (guided)";
  return guided;
}

LoopGeometryResult EstimateGuidedLoopGeometry(const geometry::PinholeCamera& camera, const StereoFeatures& match,
                                              const StereoFeatures& query, const geometry::Rigid3d& hypothesis_query_from_match,
                                              const LoopGeometryOptions& options) {
  LoopGeometryResult guided =
      EstimateFromPairs(camera, match, query, GuidedMatches(camera, match, query, hypothesis_query_from_match, options), options);
  guided.guided = true;
  return guided;
}

}  // namespace loopbench::loop
