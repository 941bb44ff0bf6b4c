#include "slam/loop/loop_verifier.h"

#include <opencv2/video/tracking.hpp>

#include <algorithm>
#include <cmath>

#include "slam/io/error.h"
#include "slam/io/json_file.h"

namespace loopbench::loop {
namespace {

constexpr const char* kPath = "loop.verify";

}  // namespace

void VerifyOptions::Check() const {
  auto fail = [](const char* field, const std::string& expected) {
    throw InputError("options", std::string(kPath) + "." + field, "expected " + expected);
  };
  if (!(max_corner_distance_px > 0)) fail("max_corner_distance_px", "a distance > 0");
  if (!(max_reprojection_px > 0)) fail("max_reprojection_px", "a distance > 0");
  if (minimal_solver != "ap3p" && minimal_solver != "p3p") fail("minimal_solver", "\"ap3p\" or \"p3p\"");
  if (max_iterations < 20) fail("max_iterations", "at least 20");
  if (min_inliers < 4) fail("min_inliers", "at least 4");
  if (!(min_inlier_ratio >= 0 && min_inlier_ratio <= 1)) fail("min_inlier_ratio", "a fraction in [0, 1]");
  if (!(max_rms_px > 0)) fail("max_rms_px", "a distance > 0");
  if (!(max_position_jump_m >= 0)) fail("max_position_jump_m", "0 (no bound) or a distance > 0");
  if (!(max_rotation_jump_deg >= 0)) fail("max_rotation_jump_deg", "0 (no bound) or an angle > 0");
  if (guided_window_px < 5 || guided_window_px % 2 == 0) fail("guided_window_px", "an odd size >= 5");
  if (guided_pyramid_levels < 1 || guided_pyramid_levels > 6) fail("guided_pyramid_levels", "a level count in [1, 6]");
  if (!(guided_max_offset_px > 0)) fail("guided_max_offset_px", "a distance > 0");
  if (!(guided_max_forward_backward_px > 0)) fail("guided_max_forward_backward_px", "a distance > 0");
  guided_ncc_options.Check();
  if (guided_ncc_min_inliers < 4) fail("guided_ncc_min_inliers", "at least 4");
}

odometry::PoseRansacOptions VerifyOptions::PoseOptions() const {
  odometry::PoseRansacOptions pose;
  pose.minimal_solver = minimal_solver;
  pose.max_reprojection_px = max_reprojection_px;
  pose.max_iterations = max_iterations;
  pose.min_inliers = min_inliers;
  pose.seed = seed;
  return pose;
}

VerifyOptions ReadVerifyOptions(const nlohmann::json& object, const std::string& source, const VerifyOptions& defaults) {
  VerifyOptions options = defaults;
  if (object.is_null()) return options;
  io::JsonFields fields(object, kPath, source);
  fields.Read("match_landmark_pixels", &options.match_landmark_pixels);
  fields.Read("max_corner_distance_px", &options.max_corner_distance_px);
  fields.Read("max_reprojection_px", &options.max_reprojection_px);
  fields.Read("minimal_solver", &options.minimal_solver);
  fields.Read("max_iterations", &options.max_iterations);
  fields.Read("seed", &options.seed);
  fields.Read("min_inliers", &options.min_inliers);
  fields.Read("min_inlier_ratio", &options.min_inlier_ratio);
  fields.Read("max_rms_px", &options.max_rms_px);
  fields.Read("max_position_jump_m", &options.max_position_jump_m);
  fields.Read("max_rotation_jump_deg", &options.max_rotation_jump_deg);
  fields.Read("guided_klt", &options.guided_klt);
  fields.Read("guided_window_px", &options.guided_window_px);
  fields.Read("guided_pyramid_levels", &options.guided_pyramid_levels);
  fields.Read("guided_max_offset_px", &options.guided_max_offset_px);
  fields.Read("guided_max_forward_backward_px", &options.guided_max_forward_backward_px);
  fields.Read("guided_ncc", &options.guided_ncc);
  fields.Read("guided_ncc_window_px", &options.guided_ncc_options.window_px);
  fields.Read("guided_ncc_search_px", &options.guided_ncc_options.search_radius_px);
  fields.Read("guided_ncc_min_score", &options.guided_ncc_options.min_score);
  fields.Read("guided_ncc_max_scale", &options.guided_ncc_options.max_scale);
  fields.Read("guided_ncc_min_inliers", &options.guided_ncc_min_inliers);
  fields.Finish();
  io::CheckOptionsFrom(options, source);
  return options;
}

nlohmann::json ToJson(const VerifyOptions& o) {
  return {{"match_landmark_pixels", o.match_landmark_pixels},
          {"max_corner_distance_px", o.max_corner_distance_px},
          {"max_reprojection_px", o.max_reprojection_px},
          {"minimal_solver", o.minimal_solver},
          {"max_iterations", o.max_iterations},
          {"seed", o.seed},
          {"min_inliers", o.min_inliers},
          {"min_inlier_ratio", o.min_inlier_ratio},
          {"max_rms_px", o.max_rms_px},
          {"max_position_jump_m", o.max_position_jump_m},
          {"max_rotation_jump_deg", o.max_rotation_jump_deg},
          {"guided_klt", o.guided_klt},
          {"guided_window_px", o.guided_window_px},
          {"guided_pyramid_levels", o.guided_pyramid_levels},
          {"guided_max_offset_px", o.guided_max_offset_px},
          {"guided_max_forward_backward_px", o.guided_max_forward_backward_px},
          {"guided_ncc", o.guided_ncc},
          {"guided_ncc_window_px", o.guided_ncc_options.window_px},
          {"guided_ncc_search_px", o.guided_ncc_options.search_radius_px},
          {"guided_ncc_min_score", o.guided_ncc_options.min_score},
          {"guided_ncc_max_scale", o.guided_ncc_options.max_scale},
          {"guided_ncc_min_inliers", o.guided_ncc_min_inliers}};
}

const odometry::Landmark* FindLandmark(const odometry::GlobalMap& map, std::int64_t id) {
  const auto& landmarks = map.landmarks();
  if (id < 0) return nullptr;
  if (static_cast<size_t>(id) < landmarks.size() && landmarks[static_cast<size_t>(id)].id == id) {
    return &landmarks[static_cast<size_t>(id)];
  }
  const auto by_id = [](const odometry::Landmark& l, std::int64_t value) { return l.id < value; };
  const bool sorted = std::is_sorted(landmarks.begin(), landmarks.end(),
                                     [](const auto& l, const auto& r) { return l.id < r.id; });
  if (sorted) {
    const auto it = std::lower_bound(landmarks.begin(), landmarks.end(), id, by_id);
    return it != landmarks.end() && it->id == id ? &*it : nullptr;
  }
  for (const auto& l : landmarks) {
    if (l.id == id) return &l;
  }
  return nullptr;
}

LoopVerifier::LoopVerifier(VerifyOptions options, CornerMatcherOptions matcher_options,
                           const geometry::PinholeCamera& camera)
    : options_(std::move(options)), matcher_(std::move(matcher_options)), camera_(camera) {
  options_.Check();
}

VerifyResult LoopVerifier::Verify(const cv::Mat& current_left, const odometry::Keyframe& keyframe,
                                  const odometry::GlobalMap& map,
                                  const std::optional<geometry::Rigid3d>& world_from_cam_prior,
                                  std::uint64_t stream) const {
  const CornerMatchResult matched = options_.match_landmark_pixels
                                        ? matcher_.Match(keyframe.left, keyframe.corners_px, current_left)
                                        : matcher_.Match(keyframe.left, current_left);
  VerifyResult result;
  if (matched.success) {
    result = VerifyMatches(matched.matches, keyframe, map, world_from_cam_prior, stream);
  } else {
    result.keyframe_index = keyframe.keyframe_index;
    result.message = "corner matcher: " + matched.message;
  }
  if (!options_.guided_klt) return result;
  // Predict from the matcher's pose when RANSAC found one, else from the odometry.
  const bool has_loop_pose = result.num_inliers > 0 && !result.inlier_landmark_ids.empty();
  if (!has_loop_pose && !world_from_cam_prior) return result;
  const geometry::Rigid3d& predict_from = has_loop_pose ? result.world_from_cam : *world_from_cam_prior;
  VerifyResult guided =
      VerifyMatches(GuidedMatches(current_left, keyframe, map, predict_from), keyframe, map, world_from_cam_prior, stream);
  guided.guided = true;
  guided.num_matches += result.num_matches;
  // The better of the two: accepted beats rejected, then more inliers.
  const bool better = guided.success != result.success ? guided.success : guided.num_inliers > result.num_inliers;
  VerifyResult chosen = better ? guided : result;
  if (chosen.success || !options_.guided_ncc) return chosen;
  // Only where both failed, so that every loop they verify stays as it was.
  VerifyResult searched =
      VerifyMatches(GuidedNccMatches(current_left, keyframe, map, camera_, predict_from, options_.guided_ncc_options),
                    keyframe, map, world_from_cam_prior, stream);
  if (!searched.success) return chosen;
  if (searched.num_inliers < std::max(options_.min_inliers, options_.guided_ncc_min_inliers)) {
    chosen.message = "guided NCC search: " + std::to_string(searched.num_inliers) + " inliers < guided_ncc_min_inliers";
    return chosen;
  }
  searched.guided = true;
  searched.searched = true;
  searched.num_matches += chosen.num_matches;
  return searched;
}

std::vector<PointMatch> LoopVerifier::GuidedMatches(const cv::Mat& current_left, const odometry::Keyframe& keyframe,
                                                    const odometry::GlobalMap& map,
                                                    const geometry::Rigid3d& world_from_cam) const {
  const geometry::Rigid3d cam_from_world = world_from_cam.Inverse();
  std::vector<cv::Point2f> from, predicted;
  for (size_t c = 0; c < keyframe.landmark_ids.size(); ++c) {
    const odometry::Landmark* landmark = FindLandmark(map, keyframe.landmark_ids[c]);
    if (!landmark) continue;
    const auto px = camera_.Project(cam_from_world * landmark->point_in_world);
    if (!px || px->x() < 0 || px->y() < 0 || px->x() > camera_.width_px - 1 || px->y() > camera_.height_px - 1) continue;
    from.push_back(keyframe.corners_px[c]);
    predicted.emplace_back(static_cast<float>(px->x()), static_cast<float>(px->y()));
  }
  std::vector<PointMatch> matches;
  if (from.empty()) return matches;
  const cv::Size window(options_.guided_window_px, options_.guided_window_px);
  const cv::TermCriteria criteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 30, 0.01);
  std::vector<cv::Point2f> tracked = predicted, back = from;
  std::vector<unsigned char> ok_forward, ok_backward;
  std::vector<float> error;
  cv::calcOpticalFlowPyrLK(keyframe.left, current_left, from, tracked, ok_forward, error, window,
                           options_.guided_pyramid_levels - 1, criteria, cv::OPTFLOW_USE_INITIAL_FLOW);
  cv::calcOpticalFlowPyrLK(current_left, keyframe.left, tracked, back, ok_backward, error, window,
                           options_.guided_pyramid_levels - 1, criteria, cv::OPTFLOW_USE_INITIAL_FLOW);
  const double max_offset_sq = options_.guided_max_offset_px * options_.guided_max_offset_px;
  const double max_fb_sq = options_.guided_max_forward_backward_px * options_.guided_max_forward_backward_px;
  for (size_t i = 0; i < from.size(); ++i) {
    if (!ok_forward[i] || !ok_backward[i]) continue;
    const cv::Point2f offset = tracked[i] - predicted[i], fb = back[i] - from[i];
    if (offset.dot(offset) > max_offset_sq || fb.dot(fb) > max_fb_sq) continue;
    matches.push_back({from[i], tracked[i], MatchOrigin::kKlt});
  }
  return matches;
}

VerifyResult LoopVerifier::VerifyMatches(const std::vector<PointMatch>& matches, const odometry::Keyframe& keyframe,
                                         const odometry::GlobalMap& map,
                                         const std::optional<geometry::Rigid3d>& world_from_cam_prior,
                                         std::uint64_t stream) const {
  LB_CHECK(keyframe.landmark_ids.size() == keyframe.corners_px.size(), "keyframe arrays out of step");
  VerifyResult result;
  result.keyframe_index = keyframe.keyframe_index;
  result.num_matches = static_cast<int>(matches.size());
  // Each keyframe landmark once: the match whose keyframe corner lies nearest to it.
  const double max_sq = options_.max_corner_distance_px * options_.max_corner_distance_px;
  std::vector<int> best_match(keyframe.corners_px.size(), -1);
  std::vector<double> best_sq(keyframe.corners_px.size(), max_sq);
  for (size_t m = 0; m < matches.size(); ++m) {
    int nearest = -1;
    double nearest_sq = max_sq;
    for (size_t c = 0; c < keyframe.corners_px.size(); ++c) {
      const double dx = matches[m].a.x - keyframe.corners_px[c].x, dy = matches[m].a.y - keyframe.corners_px[c].y;
      const double sq = dx * dx + dy * dy;
      if (sq <= nearest_sq) {
        if (sq == nearest_sq && nearest >= 0) continue;
        nearest = static_cast<int>(c);
        nearest_sq = sq;
      }
    }
    if (nearest < 0) continue;
    if (best_match[static_cast<size_t>(nearest)] < 0 || nearest_sq < best_sq[static_cast<size_t>(nearest)]) {
      best_match[static_cast<size_t>(nearest)] = static_cast<int>(m);
      best_sq[static_cast<size_t>(nearest)] = nearest_sq;
    }
  }
  std::vector<cv::Point3d> points;
  std::vector<cv::Point2d> pixels;
  std::vector<std::int64_t> ids;
  for (size_t c = 0; c < best_match.size(); ++c) {
    if (best_match[c] < 0) continue;
    const odometry::Landmark* landmark = FindLandmark(map, keyframe.landmark_ids[c]);
    if (!landmark) continue;
    const auto& p = landmark->point_in_world;
    points.emplace_back(p.x(), p.y(), p.z());
    const auto& b = matches[static_cast<size_t>(best_match[c])].b;
    pixels.emplace_back(b.x, b.y);
    ids.push_back(landmark->id);
  }
  result.num_correspondences = static_cast<int>(points.size());
  const odometry::PoseRansacResult pose = odometry::EstimatePoseRansac(points, pixels, camera_, options_.PoseOptions(), stream);
  result.num_inliers = pose.num_inliers;
  if (!pose.success) {
    result.message = "pose: " + pose.message;
    return result;
  }
  result.world_from_cam = pose.cam_from_world.Inverse();
  result.rms_px = pose.rms_reprojection_px;
  result.inlier_ratio = static_cast<double>(pose.num_inliers) / static_cast<double>(points.size());
  for (size_t i = 0; i < points.size(); ++i) {
    if (!pose.inliers[i]) continue;
    result.inlier_landmark_ids.push_back(ids[i]);
    result.inlier_pixels_px.emplace_back(static_cast<float>(pixels[i].x), static_cast<float>(pixels[i].y));
  }
  if (world_from_cam_prior) {
    result.position_jump_m = (result.world_from_cam.translation - world_from_cam_prior->translation).norm();
    result.rotation_jump_deg =
        geometry::RotationAngleRad(world_from_cam_prior->rotation.inverse() * result.world_from_cam.rotation) * 180 / M_PI;
  }
  if (result.inlier_ratio < options_.min_inlier_ratio) {
    result.message = "inlier ratio " + std::to_string(result.inlier_ratio) + " < min_inlier_ratio";
  } else if (result.rms_px > options_.max_rms_px) {
    result.message = "rms reprojection " + std::to_string(result.rms_px) + " px > max_rms_px";
  } else if (world_from_cam_prior && options_.max_position_jump_m > 0 &&
             result.position_jump_m > options_.max_position_jump_m) {
    result.message = "position jump " + std::to_string(result.position_jump_m) + " m > max_position_jump_m";
  } else if (world_from_cam_prior && options_.max_rotation_jump_deg > 0 &&
             result.rotation_jump_deg > options_.max_rotation_jump_deg) {
    result.message = "rotation jump " + std::to_string(result.rotation_jump_deg) + " deg > max_rotation_jump_deg";
  } else {
    result.success = true;
  }
  return result;
}

}  // namespace loopbench::loop
