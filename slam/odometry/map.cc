#include "slam/odometry/map.h"

#include <cmath>

#include "slam/io/error.h"

namespace loopbench::odometry {

void GlobalMap::AddLandmarks(const std::vector<Landmark>& landmarks) {
  landmarks_.insert(landmarks_.end(), landmarks.begin(), landmarks.end());
}

void GlobalMap::UpdatePoint(std::int64_t id, const Eigen::Vector3d& point_in_world) {
  LB_CHECK(id >= 0 && id < static_cast<std::int64_t>(landmarks_.size()) && landmarks_[static_cast<size_t>(id)].id == id,
           "landmark ids must be dense and in insertion order");
  landmarks_[static_cast<size_t>(id)].point_in_world = point_in_world;
}

void LocalMap::Keep(const std::vector<unsigned char>& keep) {
  LB_CHECK(keep.size() == landmarks.size() && last_px.size() == landmarks.size(), "local map arrays out of step");
  size_t out = 0;
  for (size_t i = 0; i < keep.size(); ++i) {
    if (!keep[i]) continue;
    landmarks[out] = landmarks[i];
    last_px[out] = last_px[i];
    ++out;
  }
  landmarks.resize(out);
  last_px.resize(out);
}

void MoveLandmark(const geometry::Rigid3d& after_from_before, Landmark* landmark) {
  landmark->point_in_world = after_from_before * landmark->point_in_world;
  // The sum of w_i p_i moves as R sum + (sum of w_i) t.
  landmark->weighted_sum_in_world = after_from_before.rotation * landmark->weighted_sum_in_world +
                                    landmark->sum_weight * after_from_before.translation;
  // The window prior (H, b = H mean) moves as H' = R H R^T, b' = R b + H' t.
  const Eigen::Matrix3d rotation = after_from_before.RotationMatrix();
  landmark->prior_information = rotation * landmark->prior_information * rotation.transpose();
  landmark->prior_information_vector =
      rotation * landmark->prior_information_vector + landmark->prior_information * after_from_before.translation;
}

double SpatialSpread(const std::vector<cv::Point2f>& points, cv::Size image_size) {
  if (points.size() < 2) return 0;
  double mx = 0, my = 0;
  for (const auto& p : points) {
    mx += p.x;
    my += p.y;
  }
  mx /= static_cast<double>(points.size());
  my /= static_cast<double>(points.size());
  double sum = 0;
  for (const auto& p : points) sum += (p.x - mx) * (p.x - mx) + (p.y - my) * (p.y - my);
  const double diagonal = std::hypot(image_size.width, image_size.height);
  return std::sqrt(sum / static_cast<double>(points.size())) / diagonal;
}

}  // namespace loopbench::odometry
