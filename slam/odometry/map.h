// The maps of seed 000 §II-C: the local map (landmarks triangulated at the last keyframe and
// tracked since), the global map (every landmark, tagged with its keyframe, for the voting of
// eq. 8-9) and the keyframe database (left images for loop detection).
#pragma once

#include <cstdint>
#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <vector>

#include "slam/geometry/rigid3.h"

namespace loopbench::odometry {

struct Landmark {
  std::int64_t id = -1;
  Eigen::Vector3d point_in_world = Eigen::Vector3d::Zero();
  int keyframe_index = -1;   // the keyframe that triangulated it
  cv::Point2f keyframe_px;   // where it was detected in that keyframe's left image
  double disparity_px = 0;   // its stereo disparity there
  // Multi-frame refinement (OdometryOptions::refine): point_in_world is the weighted mean of
  // the stereo triangulations of every frame that observed it, weight 1 / depth^4 (the inverse
  // variance of a stereo depth for a fixed disparity error).
  double sum_weight = 0;
  Eigen::Vector3d weighted_sum_in_world = Eigen::Vector3d::Zero();
  int num_stereo_observations = 0;
  // Sliding-window bundle adjustment (OdometryOptions::window): the Gaussian prior from the
  // observations that have left the window, as information H (1/m^2 for 1 px image noise) and
  // information vector b = H * mean, so that rank-deficient priors (left-image observations
  // only) add up exactly. Zero = no prior.
  Eigen::Matrix3d prior_information = Eigen::Matrix3d::Zero();
  Eigen::Vector3d prior_information_vector = Eigen::Vector3d::Zero();
};

struct Keyframe {
  int keyframe_index = -1;
  int frame_index = -1;
  std::int64_t timestamp_ns = 0;
  geometry::Rigid3d world_from_cam;
  cv::Mat left;                          // the left image (8-bit grey), for loop detection
  // Every landmark it observed: those tracked into it and those it created (which it owns, see
  // Landmark::keyframe_index), parallel to corners_px.
  std::vector<std::int64_t> landmark_ids;
  std::vector<cv::Point2f> corners_px;
};

class GlobalMap {
 public:
  void AddLandmarks(const std::vector<Landmark>& landmarks);
  // Replaces the point of landmark `id` (ids are dense and in insertion order).
  void UpdatePoint(std::int64_t id, const Eigen::Vector3d& point_in_world);
  void AddKeyframe(Keyframe keyframe) { keyframes_.push_back(std::move(keyframe)); }
  const std::vector<Landmark>& landmarks() const { return landmarks_; }
  // For loop closing and relocalization, which move landmarks with their keyframes.
  std::vector<Landmark>& mutable_landmarks() { return landmarks_; }
  const std::vector<Keyframe>& keyframes() const { return keyframes_; }
  std::vector<Keyframe>& mutable_keyframes() { return keyframes_; }

 private:
  std::vector<Landmark> landmarks_;
  std::vector<Keyframe> keyframes_;
};

// Landmarks being tracked, with their pixel in the most recent frame.
struct LocalMap {
  std::vector<Landmark> landmarks;
  std::vector<cv::Point2f> last_px;
  void Clear() {
    landmarks.clear();
    last_px.clear();
  }
  // Keeps the entries whose flag is set.
  void Keep(const std::vector<unsigned char>& keep);
};

// Moves a landmark by a rigid motion of the world: its point, the refinement sums and the window
// prior, so that later observations keep averaging in the moved frame (loop closing,
// relocalization, drift injection).
void MoveLandmark(const geometry::Rigid3d& after_from_before, Landmark* landmark);

// RMS distance of the points from their centroid divided by the image diagonal: 0 for one
// clump, about 0.29 for points spread uniformly over the image (seed 000's "variance of tracked
// features ... to ensure the large field of view").
double SpatialSpread(const std::vector<cv::Point2f>& points, cv::Size image_size);

}  // namespace loopbench::odometry
