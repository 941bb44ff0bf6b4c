#include "slam/odometry/stereo_odometry.h"

#include <chrono>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>

#include "slam/io/error.h"
#include "slam/io/json_file.h"

namespace loopbench::odometry {
namespace {

constexpr const char* kKeyframePath = "odometry.keyframe";
constexpr const char* kRefinePath = "odometry.refine";

double SecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

cv::Mat Grey(const cv::Mat& image) {
  if (image.type() == CV_8UC1) return image;
  LB_CHECK(image.type() == CV_8UC3, "expected an 8-bit grey or BGR image");
  cv::Mat grey;
  cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
  return grey;
}

// Inverse variance of a stereo depth for a fixed disparity error: sigma_z ~ z^2 / (f b).
double StereoWeight(double depth_m) { return 1.0 / (depth_m * depth_m * depth_m * depth_m); }

void AddStereoObservation(Landmark* landmark, const Eigen::Vector3d& point_in_world, double depth_m) {
  const double w = StereoWeight(depth_m);
  landmark->weighted_sum_in_world += w * point_in_world;
  landmark->sum_weight += w;
  ++landmark->num_stereo_observations;
  landmark->point_in_world = landmark->weighted_sum_in_world / landmark->sum_weight;
}

}  // namespace

void LandmarkRefineOptions::Check() const {
  auto fail = [](const char* field, const std::string& expected) {
    throw InputError("options", std::string(kRefinePath) + "." + field, "expected " + expected);
  };
  if (pyramid_levels < 1 || pyramid_levels > 8) fail("pyramid_levels", "a level count in [1, 8]");
  if (!(max_disparity_change_px > 0)) fail("max_disparity_change_px", "a disparity > 0");
}

LandmarkRefineOptions ReadLandmarkRefineOptions(const nlohmann::json& object, const std::string& source) {
  LandmarkRefineOptions options;
  if (object.is_null()) return options;
  io::JsonFields fields(object, kRefinePath, source);
  fields.Read("enabled", &options.enabled);
  fields.Read("pyramid_levels", &options.pyramid_levels);
  fields.Read("max_disparity_change_px", &options.max_disparity_change_px);
  fields.Finish();
  io::CheckOptionsFrom(options, source);
  return options;
}

nlohmann::json ToJson(const LandmarkRefineOptions& o) {
  return {{"enabled", o.enabled},
          {"pyramid_levels", o.pyramid_levels},
          {"max_disparity_change_px", o.max_disparity_change_px}};
}

void KeyframeOptions::Check() const {
  auto fail = [](const char* field, const std::string& expected) {
    throw InputError("options", std::string(kKeyframePath) + "." + field, "expected " + expected);
  };
  if (min_inliers < 4) fail("min_inliers", "at least 4");
  if (!(min_spread >= 0 && min_spread < 0.5)) fail("min_spread", "a spread in [0, 0.5)");
  if (min_landmarks < 4) fail("min_landmarks", "at least 4");
  if (!(min_depth_m > 0)) fail("min_depth_m", "a depth > 0");
  if (!(max_depth_m > min_depth_m)) fail("max_depth_m", "a depth > min_depth_m");
  if (!(max_keep_reprojection_px >= 0)) fail("max_keep_reprojection_px", "a distance >= 0");
}

KeyframeOptions ReadKeyframeOptions(const nlohmann::json& object, const std::string& source) {
  KeyframeOptions options;
  if (object.is_null()) return options;
  io::JsonFields fields(object, kKeyframePath, source);
  fields.Read("min_inliers", &options.min_inliers);
  fields.Read("min_spread", &options.min_spread);
  fields.Read("min_landmarks", &options.min_landmarks);
  fields.Read("min_depth_m", &options.min_depth_m);
  fields.Read("max_depth_m", &options.max_depth_m);
  fields.Read("keep_tracked_landmarks", &options.keep_tracked_landmarks);
  fields.Read("max_keep_reprojection_px", &options.max_keep_reprojection_px);
  fields.Finish();
  io::CheckOptionsFrom(options, source);
  return options;
}

nlohmann::json ToJson(const KeyframeOptions& o) {
  return {{"min_inliers", o.min_inliers},   {"min_spread", o.min_spread},   {"min_landmarks", o.min_landmarks},
          {"min_depth_m", o.min_depth_m},   {"max_depth_m", o.max_depth_m},
          {"keep_tracked_landmarks", o.keep_tracked_landmarks}, {"max_keep_reprojection_px", o.max_keep_reprojection_px}};
}

OdometryOptions ReadOdometryOptions(const nlohmann::json& features, const nlohmann::json& odometry,
                                    const std::string& source) {
  OdometryOptions options;
  if (!features.is_null()) {
    io::JsonFields fields(features, "features", source);
    options.harris = features::ReadHarrisOptions(fields.Child("harris"), source);
    options.stereo = features::ReadStereoMatchOptions(fields.Child("stereo"), source);
    fields.Finish();
  }
  if (!odometry.is_null()) {
    io::JsonFields fields(odometry, "odometry", source);
    options.tracking = features::ReadTrackingOptions(fields.Child("tracking"), source);
    options.pose = ReadPoseRansacOptions(fields.Child("pose"), source);
    options.keyframe = ReadKeyframeOptions(fields.Child("keyframe"), source);
    options.refine = ReadLandmarkRefineOptions(fields.Child("refine"), source);
    options.window = ReadWindowBundleOptions(fields.Child("window"), source);
    options.drift = ReadDriftInjectionOptions(fields.Child("drift"), source);
    fields.Finish();
  }
  return options;
}

nlohmann::json ToJson(const OdometryOptions& o) {
  return {{"features", {{"harris", features::ToJson(o.harris)}, {"stereo", features::ToJson(o.stereo)}}},
          {"odometry",
           {{"tracking", features::ToJson(o.tracking)}, {"pose", ToJson(o.pose)}, {"keyframe", ToJson(o.keyframe)},
            {"refine", ToJson(o.refine)}, {"window", ToJson(o.window)}, {"drift", ToJson(o.drift)}}}};
}

StereoOdometry::StereoOdometry(const geometry::StereoRig& rig, const OdometryOptions& options,
                               const geometry::Rigid3d& world_from_first_cam)
    : rig_(rig), options_(options), world_from_cam_(world_from_first_cam), window_(rig, options.window) {
  options_.harris.Check();
  options_.stereo.Check();
  options_.tracking.Check();
  options_.pose.Check();
  options_.keyframe.Check();
  options_.refine.Check();
  options_.window.Check();
  options_.drift.Check();
}

void StereoOdometry::RefineLandmarks(const cv::Mat& left, const cv::Mat& right, FrameResult* result,
                                     std::vector<double>* disparities_px) {
  disparities_px->assign(local_map_.landmarks.size(), std::numeric_limits<double>::quiet_NaN());
  const auto start = std::chrono::steady_clock::now();
  const int levels = options_.refine.pyramid_levels;
  features::BuildFloatPyramid(left, levels, &left_pyramid_);
  features::BuildFloatPyramid(right, levels, &right_pyramid_);
  const auto& left_pyramid = left_pyramid_;
  const auto& right_pyramid = right_pyramid_;
  const geometry::Rigid3d cam_from_world = world_from_cam_.Inverse();
  for (size_t i = 0; i < local_map_.landmarks.size(); ++i) {
    Landmark& landmark = local_map_.landmarks[i];
    const Eigen::Vector3d predicted_in_cam = cam_from_world * landmark.point_in_world;
    if (!(predicted_in_cam.z() > options_.keyframe.min_depth_m)) continue;
    const double predicted_px = rig_.DisparityPx(predicted_in_cam.z());
    const cv::Point2f& px = local_map_.last_px[i];
    const features::StereoMatch match =
        features::Klt1dMatchChecked(left_pyramid, right_pyramid, px, predicted_px, levels, options_.stereo);
    if (!match.valid || std::abs(match.disparity_px - predicted_px) > options_.refine.max_disparity_change_px) continue;
    const auto point_in_cam = geometry::TriangulateRectified(rig_, Eigen::Vector2d(px.x, px.y), match.disparity_px);
    if (!point_in_cam || point_in_cam->z() < options_.keyframe.min_depth_m ||
        point_in_cam->z() > options_.keyframe.max_depth_m) {
      continue;
    }
    (*disparities_px)[i] = match.disparity_px;
    ++result->num_refined;
    if (options_.window.enabled) continue;  // the window bundle adjustment uses the match
    AddStereoObservation(&landmark, world_from_cam_ * *point_in_cam, point_in_cam->z());
    global_map_.UpdatePoint(landmark.id, landmark.point_in_world);
  }
  result->times.stereo_s += SecondsSince(start);
}

void StereoOdometry::CreateKeyframe(int frame_index, std::int64_t timestamp_ns, const cv::Mat& left,
                                    const cv::Mat& right, FrameResult* result) {
  if (!options_.keyframe.keep_tracked_landmarks) local_map_.Clear();
  auto start = std::chrono::steady_clock::now();
  std::vector<cv::Point2f> corners = features::DetectHarrisCorners(left, options_.harris);
  // Corners next to a landmark that is still tracked would duplicate it.
  if (!local_map_.landmarks.empty()) {
    const float r = static_cast<float>(std::max(1, options_.harris.min_distance_px));
    cv::Mat taken(left.size(), CV_8UC1, cv::Scalar(0));
    for (const auto& p : local_map_.last_px) {
      cv::rectangle(taken, cv::Point(cvRound(p.x - r), cvRound(p.y - r)), cv::Point(cvRound(p.x + r), cvRound(p.y + r)),
                    cv::Scalar(255), cv::FILLED);
    }
    std::erase_if(corners, [&](const cv::Point2f& c) { return taken.at<std::uint8_t>(cvRound(c.y), cvRound(c.x)) != 0; });
  }
  result->times.harris_s += SecondsSince(start);
  start = std::chrono::steady_clock::now();
  const auto matches = features::MatchStereo(left, right, corners, options_.stereo);
  result->times.stereo_s += SecondsSince(start);

  Keyframe keyframe;
  keyframe.keyframe_index = static_cast<int>(global_map_.keyframes().size());
  keyframe.frame_index = frame_index;
  keyframe.timestamp_ns = timestamp_ns;
  keyframe.world_from_cam = world_from_cam_;
  keyframe.left = left.clone();
  for (size_t i = 0; i < local_map_.landmarks.size(); ++i) {
    keyframe.landmark_ids.push_back(local_map_.landmarks[i].id);
    keyframe.corners_px.push_back(local_map_.last_px[i]);
  }
  std::vector<Landmark> created;
  for (const auto& match : matches) {
    if (!match.valid) continue;
    const auto point_in_cam = geometry::TriangulateRectified(
        rig_, Eigen::Vector2d(match.left_px.x, match.left_px.y), match.disparity_px);
    if (!point_in_cam || point_in_cam->z() < options_.keyframe.min_depth_m ||
        point_in_cam->z() > options_.keyframe.max_depth_m) {
      continue;
    }
    Landmark landmark;
    landmark.id = next_landmark_id_++;
    AddStereoObservation(&landmark, world_from_cam_ * *point_in_cam, point_in_cam->z());
    landmark.keyframe_index = keyframe.keyframe_index;
    landmark.keyframe_px = match.left_px;
    landmark.disparity_px = match.disparity_px;
    created.push_back(landmark);
    local_map_.landmarks.push_back(landmark);
    local_map_.last_px.push_back(match.left_px);
    keyframe.landmark_ids.push_back(landmark.id);
    keyframe.corners_px.push_back(match.left_px);
  }
  // Landmarks enter the global map when they are created, tagged with their keyframe; the seed
  // moves them at the next keyframe, which gives the same map since their points never change.
  global_map_.AddLandmarks(created);
  global_map_.AddKeyframe(std::move(keyframe));
  result->is_keyframe = true;
}

void StereoOdometry::AdjustWindow(int frame_index, bool is_keyframe, const std::vector<WindowObservation>& tracked,
                                  std::int64_t first_new_landmark_id, FrameResult* result) {
  const auto start = std::chrono::steady_clock::now();
  WindowFrame frame;
  frame.frame_index = frame_index;
  frame.keyframe_index = is_keyframe ? global_map_.keyframes().back().keyframe_index : -1;
  frame.world_from_cam = world_from_cam_;
  frame.observations = tracked;
  // The landmarks this frame's keyframe created, with the stereo match that made them.
  for (size_t i = 0; i < local_map_.landmarks.size(); ++i) {
    const Landmark& landmark = local_map_.landmarks[i];
    if (landmark.id < first_new_landmark_id) continue;
    frame.observations.push_back({landmark.id, local_map_.last_px[i], landmark.disparity_px});
  }
  window_.AddFrame(std::move(frame), &local_map_);
  const WindowBundleResult adjusted = window_.Optimize(&local_map_, &global_map_);
  if (adjusted.optimized) world_from_cam_ = window_.newest_world_from_cam();
  result->window_optimized = adjusted.optimized;
  result->times.window_s += SecondsSince(start);
}

FrameResult StereoOdometry::ProcessFrame(int frame_index, std::int64_t timestamp_ns, const cv::Mat& left_image,
                                         const cv::Mat& right_image) {
  const auto frame_start = std::chrono::steady_clock::now();
  const cv::Mat left = Grey(left_image), right = Grey(right_image);
  LB_CHECK(left.size() == right.size(), "left and right images differ in size");
  FrameResult result;
  result.frame_index = frame_index;
  auto start = std::chrono::steady_clock::now();
  // The buffers of the frame before last are refilled (no allocation per frame).
  features::TrackingImage current = std::move(spare_);
  features::PrepareTrackingImage(left, options_.tracking, &current);
  result.times.tracking_s += SecondsSince(start);

  bool need_keyframe = !has_previous_;
  std::vector<WindowObservation> tracked;  // this frame's observations of tracked landmarks
  if (has_previous_) {
    if (static_cast<int>(local_map_.landmarks.size()) < options_.keyframe.min_landmarks) {
      result.tracking_lost = true;
      result.message = "local map has only " + std::to_string(local_map_.landmarks.size()) + " landmarks";
    } else {
      start = std::chrono::steady_clock::now();
      const features::TrackResult track = features::TrackPoints(previous_, current, local_map_.last_px, options_.tracking);
      local_map_.last_px = track.points;
      local_map_.Keep(track.valid);
      result.num_tracked = track.num_valid;
      result.times.tracking_s += SecondsSince(start);

      start = std::chrono::steady_clock::now();
      std::vector<cv::Point3d> points;
      std::vector<cv::Point2d> pixels;
      for (size_t i = 0; i < local_map_.landmarks.size(); ++i) {
        const Eigen::Vector3d& p = local_map_.landmarks[i].point_in_world;
        points.emplace_back(p.x(), p.y(), p.z());
        pixels.emplace_back(local_map_.last_px[i].x, local_map_.last_px[i].y);
      }
      PoseRansacResult pose = EstimatePoseRansac(points, pixels, rig_.camera, options_.pose,
                                                       static_cast<std::uint64_t>(frame_index));
      result.times.pose_s += SecondsSince(start);
      result.num_inliers = pose.num_inliers;
      if (!pose.success) {
        result.tracking_lost = true;
        result.message = pose.message;
      } else {
        const Eigen::Vector3d previous_centre = world_from_cam_.translation;
        world_from_cam_ = pose.cam_from_world.Inverse();
        if (options_.drift.active()) {
          // The pose and the local map turn together: the error is one the map agrees with.
          const geometry::Rigid3d after_from_before =
              DriftStep(options_.drift, world_from_cam_, (world_from_cam_.translation - previous_centre).norm());
          world_from_cam_ = after_from_before * world_from_cam_;
          pose.cam_from_world = world_from_cam_.Inverse();
          for (Landmark& landmark : local_map_.landmarks) {
            MoveLandmark(after_from_before, &landmark);
            global_map_.UpdatePoint(landmark.id, landmark.point_in_world);
          }
          window_.Clear();
        }
        std::vector<unsigned char> keep = pose.inliers;
        const double max_keep_sq = options_.keyframe.max_keep_reprojection_px * options_.keyframe.max_keep_reprojection_px;
        for (size_t i = 0; i < keep.size(); ++i) {
          if (keep[i]) continue;
          const Eigen::Vector3d point_in_cam = pose.cam_from_world * local_map_.landmarks[i].point_in_world;
          const auto px = rig_.camera.Project(point_in_cam);
          if (!px) continue;
          const double dx = px->x() - local_map_.last_px[i].x, dy = px->y() - local_map_.last_px[i].y;
          keep[i] = dx * dx + dy * dy < max_keep_sq;
        }
        local_map_.Keep(keep);
        result.spread = SpatialSpread(local_map_.last_px, left.size());
        need_keyframe = pose.num_inliers < options_.keyframe.min_inliers || result.spread < options_.keyframe.min_spread;
        std::vector<double> disparities_px;
        if (options_.refine.enabled || options_.window.enabled) {
          RefineLandmarks(left, right, &result, &disparities_px);
        }
        if (options_.window.enabled) {
          for (size_t i = 0; i < local_map_.landmarks.size(); ++i) {
            tracked.push_back({local_map_.landmarks[i].id, local_map_.last_px[i], disparities_px[i]});
          }
        }
      }
    }
    if (result.tracking_lost) {
      // Restart from a fresh local map at the last known pose; the run goes on.
      local_map_.Clear();
      window_.Clear();
      tracked.clear();
      need_keyframe = true;
    }
  }
  const std::int64_t first_new_landmark_id = next_landmark_id_;
  if (need_keyframe) CreateKeyframe(frame_index, timestamp_ns, left, right, &result);
  if (options_.window.enabled) AdjustWindow(frame_index, result.is_keyframe, tracked, first_new_landmark_id, &result);
  result.world_from_cam = world_from_cam_;
  result.num_landmarks = static_cast<int>(local_map_.landmarks.size());
  spare_ = std::move(previous_);
  previous_ = std::move(current);
  has_previous_ = true;
  result.times.total_s = SecondsSince(frame_start);
  return result;
}

}  // namespace loopbench::odometry
