// Stereo visual odometry of seed 000 §II (fig. 3): Harris corners of a keyframe's left image are
// matched into the right image (1-D KLT) and triangulated into the local map; each incoming left
// image tracks the local map's landmarks (KLT, forward-backward), the pose comes from P3P inside
// RANSAC plus refinement, and while the inlier count and the spatial spread of the tracked points
// stay above thresholds tracking continues; otherwise the frame becomes a keyframe: the local
// map goes into the global map and a new local map is triangulated.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <string>

#include "slam/features/harris.h"
#include "slam/features/klt_tracker.h"
#include "slam/features/stereo_matcher.h"
#include "slam/geometry/stereo_rig.h"
#include "slam/odometry/drift_injection.h"
#include "slam/odometry/map.h"
#include "slam/odometry/pose_ransac.h"
#include "slam/odometry/window_bundle.h"

namespace loopbench::odometry {

struct KeyframeOptions {
  // Seed 000's first criterion: keep tracking while the RANSAC inliers number at least this.
  int min_inliers = 80;
  // Seed 000's second criterion: keep tracking while the spread of the tracked inliers
  // (SpatialSpread: RMS distance from their centroid / image diagonal) is at least this. 0.20
  // rather than 0.15: a new keyframe as soon as the inliers bunch up (office 5 laps, with the
  // keep threshold below: KITTI drift 1.31 % median over RANSAC seeds 1-4, against 1.79 %).
  double min_spread = 0.20;
  // A new local map with fewer landmarks than this cannot be tracked reliably; tracking is
  // reported lost at the next frame rather than guessed.
  int min_landmarks = 20;
  // Points nearer than this are not triangulated (m): a tiny depth means a wrong match.
  double min_depth_m = 0.1;
  // Points farther than this are not triangulated (m): their depth is too uncertain.
  double max_depth_m = 30.0;
  // At a new keyframe, landmarks still tracked as inliers stay in the new local map (with their
  // world points), and new corners only fill the image elsewhere. false = seed 000's literal
  // rule (a fresh local map from the keyframe's stereo only).
  bool keep_tracked_landmarks = true;
  // A tracked landmark stays in the local map while its reprojection error under the frame's
  // pose is below this (px), even when it is not one of the pose's inliers (the pose uses the
  // tighter odometry.pose.max_reprojection_px): a landmark is not lost for one noisy track, and
  // long-lived landmarks are what the multi-frame refinement averages. 0 = keep inliers only.
  // 5 px rather than 2: landmarks live longer across keyframes, so a new local map inherits less
  // of the keyframe's pose error (office 5 laps, 1 m KITTI segments 2.9 % -> 2.3 %).
  double max_keep_reprojection_px = 5.0;

  void Check() const;
};

// Path "odometry.keyframe"; unknown keys are errors; checked.
KeyframeOptions ReadKeyframeOptions(const nlohmann::json& object, const std::string& source);
nlohmann::json ToJson(const KeyframeOptions& options);

// Multi-frame landmark refinement (Badino, Yamamoto & Kanade, "Visual odometry by multi-frame
// feature integration", ICCV-W 2013): a landmark triangulated at one keyframe carries that
// frame's stereo error into every pose that uses it. Each tracked frame therefore matches the
// inlier landmarks into its own right image too (1-D KLT started at the disparity the landmark
// predicts) and averages the triangulations in the world frame, so the error of a landmark seen
// in N frames shrinks roughly as 1/sqrt(N).
struct LandmarkRefineOptions {
  // false = seed 000's literal rule: a landmark keeps its keyframe triangulation.
  bool enabled = true;
  // Coarse-to-fine levels of the prediction-started 1-D KLT; the prediction is within a pixel
  // or two, so the finest two levels suffice.
  int pyramid_levels = 2;
  // An observation whose disparity differs from the landmark's predicted one by more than this
  // (px) is not averaged in: a wrong match or an occlusion.
  double max_disparity_change_px = 1.0;

  void Check() const;
};

// Path "odometry.refine"; unknown keys are errors; checked.
LandmarkRefineOptions ReadLandmarkRefineOptions(const nlohmann::json& object, const std::string& source);
nlohmann::json ToJson(const LandmarkRefineOptions& options);

struct OdometryOptions {
  features::HarrisOptions harris;
  features::StereoMatchOptions stereo;
  features::TrackingOptions tracking;
  PoseRansacOptions pose;
  KeyframeOptions keyframe;
  LandmarkRefineOptions refine;
  // When enabled it replaces refine's averaging: refine's stereo matches become the window's
  // right-image observations.
  WindowBundleOptions window;
  // Experiments only: drift added on purpose (off by default).
  DriftInjectionOptions drift;
};
// From a config with "features": {"harris", "stereo"} and "odometry": {"tracking", "pose",
// "keyframe", "refine", "window", "drift"} (the objects, not the whole config).
OdometryOptions ReadOdometryOptions(const nlohmann::json& features, const nlohmann::json& odometry,
                                    const std::string& source);
// {"features": {...}, "odometry": {...}}.
nlohmann::json ToJson(const OdometryOptions& options);

struct StageTimes {
  double harris_s = 0;
  double stereo_s = 0;
  double tracking_s = 0;
  double pose_s = 0;
  double window_s = 0;  // sliding-window bundle adjustment
  double total_s = 0;
};

struct FrameResult {
  int frame_index = 0;
  geometry::Rigid3d world_from_cam;
  bool is_keyframe = false;
  bool tracking_lost = false;  // no pose from tracking: the previous pose is repeated
  std::string message;         // why tracking was lost
  int num_tracked = 0;         // landmarks tracked into this frame
  int num_inliers = 0;         // RANSAC inliers among them
  double spread = 0;           // SpatialSpread of the inliers
  int num_landmarks = 0;       // local map size after this frame
  int num_refined = 0;         // landmarks this frame's stereo matched in the right image
  bool window_optimized = false;  // the sliding-window bundle adjustment ran and was used
  StageTimes times;
};

class StereoOdometry {
 public:
  // `world_from_first_cam`: the pose of the first frame (identity, or the first ground-truth pose).
  StereoOdometry(const geometry::StereoRig& rig, const OdometryOptions& options,
                 const geometry::Rigid3d& world_from_first_cam = {});

  // Frames in order; images 8-bit grey or BGR, the rig's size.
  FrameResult ProcessFrame(int frame_index, std::int64_t timestamp_ns, const cv::Mat& left, const cv::Mat& right);

  const GlobalMap& global_map() const { return global_map_; }
  GlobalMap& mutable_global_map() { return global_map_; }
  const LocalMap& local_map() const { return local_map_; }
  // Loop closing and relocalization move the current pose and the local map's landmarks (with
  // their keyframes); tracking continues from there at the next frame.
  LocalMap& mutable_local_map() { return local_map_; }
  // The window of the bundle adjustment is forgotten: its poses no longer fit the moved map.
  void SetPose(const geometry::Rigid3d& world_from_cam) {
    world_from_cam_ = world_from_cam;
    window_.Clear();
  }
  const geometry::Rigid3d& pose() const { return world_from_cam_; }

 private:
  // Triangulates a new local map at this frame (seed 000 fig. 3, step 1) and stores the keyframe.
  void CreateKeyframe(int frame_index, std::int64_t timestamp_ns, const cv::Mat& left, const cv::Mat& right,
                      FrameResult* result);

  // Matches every local-map landmark into this frame's right image (started at the disparity its
  // point predicts) and, without the window bundle adjustment, averages the triangulation into
  // its point (LandmarkRefineOptions). `disparities_px`: per local-map landmark, NaN if unmatched.
  void RefineLandmarks(const cv::Mat& left, const cv::Mat& right, FrameResult* result,
                       std::vector<double>* disparities_px);

  // Adds this frame to the bundle adjustment's window and refines the window.
  void AdjustWindow(int frame_index, bool is_keyframe, const std::vector<WindowObservation>& tracked,
                    std::int64_t first_new_landmark_id, FrameResult* result);

  geometry::StereoRig rig_;
  OdometryOptions options_;
  geometry::Rigid3d world_from_cam_;
  features::TrackingImage previous_;
  features::TrackingImage spare_;                         // buffers reused for the next frame
  std::vector<cv::Mat> left_pyramid_, right_pyramid_;     // refinement's float pyramids, reused
  bool has_previous_ = false;
  LocalMap local_map_;
  GlobalMap global_map_;
  WindowBundle window_;
  std::int64_t next_landmark_id_ = 0;
};

}  // namespace loopbench::odometry
