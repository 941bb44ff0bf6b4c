// Sliding-window bundle adjustment of the stereo odometry: the poses of the last few frames and
// the points of the local map's landmarks are refined together against every stereo observation
// in the window (left pixel and right-image column), so a frame's pose no longer carries alone
// the noise of its own RANSAC inlier set and of one frame's tracks.
//
// What leaves the window is not forgotten: when the oldest frame drops out, its observations
// become a Gaussian prior on each landmark (the information J^T J of the stereo projection at
// that frame's final pose, accumulated with the landmark's earlier priors), so a landmark tracked
// for 50 frames keeps the weight of 50 observations while only the last few poses stay free.
// The oldest frame of the window is held fixed: it fixes the gauge (the window's place in the
// world) without a prior on poses.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "slam/geometry/rigid3.h"
#include "slam/geometry/stereo_rig.h"
#include "slam/odometry/map.h"

namespace loopbench::odometry {

struct WindowBundleOptions {
  // false (the default) = seed 000's odometry: each frame's pose from its own P3P + RANSAC +
  // refinement, landmarks averaged by odometry.refine. Off by default because, measured on the
  // office 5-lap run at 320x240 over RANSAC seeds 1-4, the window lowers the frame-to-frame
  // error by 40 % (RPE 0.013 -> 0.008 m) but not the drift (KITTI 1.65-2.08 % off, 1.85-2.08 %
  // on) nor the loop recall; it is here to be swept.
  bool enabled = false;
  // Frames in the window, the fixed oldest one included (>= 2). Five frames span 0.2 m at the
  // office run's 0.4 m/s and 10 Hz: enough baseline to average tracking noise, small enough to
  // keep the problem a few milliseconds.
  int num_frames = 5;
  // Levenberg-Marquardt iterations per frame; the window starts from the previous solution plus
  // one RANSAC pose, so a few suffice.
  int max_iterations = 5;
  // Observations are weighed by a Huber loss with this scale (px): a bad track still pulls, but
  // linearly, not quadratically.
  double huber_px = 1.0;
  // An observation leaving the window joins its landmark's prior only when its reprojection
  // error under the final poses is below this (px): an outlier must not become certainty.
  double max_prior_error_px = 2.0;

  void Check() const;
};

// Path "odometry.window"; unknown keys are errors; checked.
WindowBundleOptions ReadWindowBundleOptions(const nlohmann::json& object, const std::string& source);
nlohmann::json ToJson(const WindowBundleOptions& options);

// One landmark seen in one frame: its left-image pixel and, when the right image matched it,
// its disparity (NaN when not).
struct WindowObservation {
  std::int64_t landmark_id = -1;
  cv::Point2f left_px;
  double disparity_px = 0;
};

struct WindowFrame {
  int frame_index = -1;
  int keyframe_index = -1;  // the keyframe this frame became, or -1
  geometry::Rigid3d world_from_cam;
  std::vector<WindowObservation> observations;
};

struct WindowBundleResult {
  bool optimized = false;  // false: fewer than 2 frames, or the solver failed (nothing changed)
  int num_frames = 0;
  int num_landmarks = 0;      // free landmark points
  int num_observations = 0;
  double initial_cost = 0;    // Ceres cost (0.5 sum of squared robustified residuals)
  double final_cost = 0;
};

class WindowBundle {
 public:
  WindowBundle(const geometry::StereoRig& rig, const WindowBundleOptions& options);

  // Appends the newest frame. When the window is full, the oldest frame's observations of
  // landmarks still in `local` become their priors, then it is dropped.
  void AddFrame(WindowFrame frame, LocalMap* local);

  // Refines the window's poses (all but the oldest) and the points of the local map's landmarks
  // seen in it; writes the points to `local` and `global`, the poses into the window and into
  // the keyframes of `global` that window frames became. Landmarks no longer in the local map
  // enter as fixed points.
  WindowBundleResult Optimize(LocalMap* local, GlobalMap* global);

  // The newest frame's pose (after Optimize).
  const geometry::Rigid3d& newest_world_from_cam() const { return frames_.back().world_from_cam; }
  bool empty() const { return frames_.empty(); }
  // Forgets every frame (after tracking loss, or when loop closing or relocalization moves the
  // map under the window).
  void Clear() { frames_.clear(); }

 private:
  geometry::StereoRig rig_;
  WindowBundleOptions options_;
  std::vector<WindowFrame> frames_;  // oldest first
};

// Adds one stereo observation of `landmark` from a camera at `cam_from_world` to its prior
// (information J^T J of the left (u, v) and right u projection at the current point, 1 px noise).
void AddObservationToPrior(const geometry::StereoRig& rig, const geometry::Rigid3d& cam_from_world,
                           const WindowObservation& observation, Landmark* landmark);

}  // namespace loopbench::odometry
