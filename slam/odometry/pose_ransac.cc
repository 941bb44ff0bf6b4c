#include "slam/odometry/pose_ransac.h"

#include <algorithm>
#include <cmath>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <utility>

#include "slam/io/error.h"
#include "slam/io/json_file.h"
#include "slam/odometry/robust_pose_refinement.h"

namespace loopbench::odometry {
namespace {

constexpr const char* kPath = "odometry.pose";

std::uint64_t SplitMix(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

geometry::Rigid3d FromRvecTvec(const cv::Mat& rvec, const cv::Mat& tvec) {
  cv::Mat rotation;
  cv::Rodrigues(rvec, rotation);
  Eigen::Matrix3d r;
  Eigen::Vector3d t;
  cv::cv2eigen(rotation, r);
  for (int i = 0; i < 3; ++i) t[i] = tvec.at<double>(i);
  return {r, t};
}

void ToRvecTvec(const geometry::Rigid3d& pose, cv::Mat* rvec, cv::Mat* tvec) {
  cv::Mat rotation;
  cv::eigen2cv(Eigen::Matrix3d(pose.RotationMatrix()), rotation);
  cv::Rodrigues(rotation, *rvec);
  *tvec = (cv::Mat_<double>(3, 1) << pose.translation.x(), pose.translation.y(), pose.translation.z());
}

// Squared reprojection errors; +inf behind the camera.
int CountInliers(const geometry::Rigid3d& cam_from_world, const std::vector<cv::Point3d>& points,
                 const std::vector<cv::Point2d>& pixels, const geometry::PinholeCamera& camera, double max_px,
                 std::vector<unsigned char>* inliers, double* sum_sq) {
  const Eigen::Matrix3d r = cam_from_world.RotationMatrix();
  const double max_sq = max_px * max_px;
  int count = 0;
  double total = 0;
  if (inliers) inliers->assign(points.size(), 0);
  for (size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3d p = r * Eigen::Vector3d(points[i].x, points[i].y, points[i].z) + cam_from_world.translation;
    if (p.z() <= 1e-6) continue;
    const double u = camera.fx_px * p.x() / p.z() + camera.cx_px - pixels[i].x;
    const double v = camera.fy_px * p.y() / p.z() + camera.cy_px - pixels[i].y;
    const double e = u * u + v * v;
    if (e <= max_sq) {
      ++count;
      total += e;
      if (inliers) (*inliers)[i] = 1;
    }
  }
  if (sum_sq) *sum_sq = total;
  return count;
}

}  // namespace

std::uint64_t HashCounter(std::uint64_t seed, std::uint64_t stream, std::uint64_t counter) {
  return SplitMix(SplitMix(SplitMix(seed) ^ stream) ^ counter);
}

void PoseRansacOptions::Check() const {
  auto fail = [](const char* field, const std::string& expected) {
    throw InputError("options", std::string(kPath) + "." + field, "expected " + expected);
  };
  if (minimal_solver != "ap3p" && minimal_solver != "p3p") fail("minimal_solver", "\"ap3p\" or \"p3p\"");
  if (!(max_reprojection_px > 0)) fail("max_reprojection_px", "a distance > 0");
  if (!(robust_huber_fraction > 0)) fail("robust_huber_fraction", "a fraction of max_reprojection_px > 0");
  if (!(robust_max_fraction > 0)) fail("robust_max_fraction", "a fraction of max_reprojection_px > 0");
  if (!(confidence > 0 && confidence < 1)) fail("confidence", "a probability in (0, 1)");
  if (min_iterations < 1) fail("min_iterations", "at least 1");
  if (max_iterations < min_iterations) fail("max_iterations", "at least min_iterations");
  if (min_inliers < 4) fail("min_inliers", "at least 4");
}

PoseRansacOptions ReadPoseRansacOptions(const nlohmann::json& object, const std::string& source) {
  PoseRansacOptions options;
  if (object.is_null()) return options;
  io::JsonFields fields(object, kPath, source);
  fields.Read("minimal_solver", &options.minimal_solver);
  fields.Read("max_reprojection_px", &options.max_reprojection_px);
  fields.Read("confidence", &options.confidence);
  fields.Read("min_iterations", &options.min_iterations);
  fields.Read("max_iterations", &options.max_iterations);
  fields.Read("min_inliers", &options.min_inliers);
  fields.Read("refine", &options.refine);
  fields.Read("local_optimization", &options.local_optimization);
  fields.Read("robust_refine", &options.robust_refine);
  fields.Read("robust_huber_fraction", &options.robust_huber_fraction);
  fields.Read("robust_max_fraction", &options.robust_max_fraction);
  fields.Read("seed", &options.seed);
  fields.Finish();
  io::CheckOptionsFrom(options, source);
  return options;
}

nlohmann::json ToJson(const PoseRansacOptions& o) {
  return {{"minimal_solver", o.minimal_solver}, {"max_reprojection_px", o.max_reprojection_px},
          {"confidence", o.confidence},         {"min_iterations", o.min_iterations},
          {"max_iterations", o.max_iterations}, {"min_inliers", o.min_inliers},
          {"refine", o.refine},                 {"local_optimization", o.local_optimization},
          {"robust_refine", o.robust_refine},   {"robust_huber_fraction", o.robust_huber_fraction},
          {"robust_max_fraction", o.robust_max_fraction}, {"seed", o.seed}};
}

PoseRansacResult EstimatePoseRansac(const std::vector<cv::Point3d>& points, const std::vector<cv::Point2d>& pixels,
                                    const geometry::PinholeCamera& camera, const PoseRansacOptions& options,
                                    std::uint64_t stream) {
  LB_CHECK(points.size() == pixels.size(), "correspondence arrays differ in length");
  PoseRansacResult result;
  const size_t n = points.size();
  if (static_cast<int>(n) < std::max(4, options.min_inliers)) {
    result.message = "too few correspondences (" + std::to_string(n) + ")";
    return result;
  }
  cv::Mat K;
  cv::eigen2cv(camera.K(), K);
  const int flag = options.minimal_solver == "p3p" ? cv::SOLVEPNP_P3P : cv::SOLVEPNP_AP3P;
  int best_count = 0;
  double best_sum = 0;
  geometry::Rigid3d best;
  int needed = options.max_iterations;
  int iteration = 0;
  for (; iteration < std::min(needed, options.max_iterations) || iteration < options.min_iterations; ++iteration) {
    size_t index[3];
    std::uint64_t counter = static_cast<std::uint64_t>(iteration) * 16;
    for (int k = 0; k < 3; ++k) {
      bool distinct;
      do {
        index[k] = HashCounter(options.seed, stream, counter++) % n;
        distinct = true;
        for (int j = 0; j < k; ++j) distinct = distinct && index[j] != index[k];
      } while (!distinct);
    }
    std::vector<cv::Point3d> sample_points{points[index[0]], points[index[1]], points[index[2]]};
    std::vector<cv::Point2d> sample_pixels{pixels[index[0]], pixels[index[1]], pixels[index[2]]};
    std::vector<cv::Mat> rvecs, tvecs;
    int solutions = 0;
    try {
      solutions = cv::solveP3P(sample_points, sample_pixels, K, cv::noArray(), rvecs, tvecs, flag);
    } catch (const cv::Exception&) {
      solutions = 0;  // degenerate sample (collinear points)
    }
    for (int s = 0; s < solutions; ++s) {
      geometry::Rigid3d pose = FromRvecTvec(rvecs[static_cast<size_t>(s)], tvecs[static_cast<size_t>(s)]);
      if (!pose.translation.allFinite() || !pose.rotation.coeffs().allFinite()) continue;
      double sum = 0;
      int count = CountInliers(pose, points, pixels, camera, options.max_reprojection_px, nullptr, &sum);
      if (options.local_optimization && count >= 6 && 5 * count >= 4 * best_count) {
        // Scored as the pose it becomes when refined over the points near it (PoseRansacOptions).
        const geometry::Rigid3d refined = RefinePoseRobust(
            pose, points, pixels, camera, {options.max_reprojection_px, 3 * options.max_reprojection_px, 4});
        double refined_sum = 0;
        const int refined_count =
            CountInliers(refined, points, pixels, camera, options.max_reprojection_px, nullptr, &refined_sum);
        if (refined_count > count || (refined_count == count && refined_sum < sum)) {
          pose = refined;
          count = refined_count;
          sum = refined_sum;
        }
      }
      if (count > best_count || (count == best_count && count > 0 && sum < best_sum)) {
        best_count = count;
        best_sum = sum;
        best = pose;
        const double inlier_ratio = static_cast<double>(count) / static_cast<double>(n);
        const double p_good = std::pow(inlier_ratio, 3);
        if (p_good >= 1 - 1e-12) {
          needed = 0;
        } else if (p_good > 0) {
          needed = static_cast<int>(std::ceil(std::log(1 - options.confidence) / std::log(1 - p_good)));
        }
      }
    }
  }
  result.num_iterations = iteration;
  if (best_count < options.min_inliers) {
    result.message = "no consensus: " + std::to_string(best_count) + " inliers < " + std::to_string(options.min_inliers);
    result.num_inliers = best_count;
    return result;
  }
  result.cam_from_world = best;
  result.num_inliers = CountInliers(best, points, pixels, camera, options.max_reprojection_px, &result.inliers, &best_sum);
  if (options.refine) {
    for (int round = 0; round < 2; ++round) {
      std::vector<cv::Point3d> in_points;
      std::vector<cv::Point2d> in_pixels;
      for (size_t i = 0; i < n; ++i) {
        if (!result.inliers[i]) continue;
        in_points.push_back(points[i]);
        in_pixels.push_back(pixels[i]);
      }
      if (in_points.size() < 4) break;
      cv::Mat rvec, tvec;
      ToRvecTvec(result.cam_from_world, &rvec, &tvec);
      cv::solvePnPRefineLM(in_points, in_pixels, K, cv::noArray(), rvec, tvec,
                           cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 30, 1e-10));
      const geometry::Rigid3d refined = FromRvecTvec(rvec, tvec);
      double sum = 0;
      std::vector<unsigned char> inliers;
      const int count = CountInliers(refined, points, pixels, camera, options.max_reprojection_px, &inliers, &sum);
      if (count < result.num_inliers) break;  // refinement must not lose consensus
      result.cam_from_world = refined;
      result.inliers = inliers;
      result.num_inliers = count;
      best_sum = sum;
    }
  }
  if (options.robust_refine) {
    const geometry::Rigid3d refined =
        RefinePoseRobust(result.cam_from_world, points, pixels, camera,
                         {options.robust_huber_fraction * options.max_reprojection_px,
                          options.robust_max_fraction * options.max_reprojection_px, 8});
    std::vector<unsigned char> inliers;
    double sum = 0;
    const int count = CountInliers(refined, points, pixels, camera, options.max_reprojection_px, &inliers, &sum);
    result.cam_from_world = refined;
    result.inliers = std::move(inliers);
    result.num_inliers = count;
    best_sum = sum;
  }
  result.rms_reprojection_px = std::sqrt(best_sum / std::max(1, result.num_inliers));
  result.success = result.num_inliers >= options.min_inliers;
  if (!result.success) result.message = "too few inliers after refinement";
  return result;
}

}  // namespace loopbench::odometry
