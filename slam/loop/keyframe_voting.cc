#include "slam/loop/keyframe_voting.h"

#include <algorithm>
#include <cmath>

#include "slam/io/error.h"
#include "slam/io/json_file.h"

namespace loopbench::loop {
namespace {

constexpr const char* kPath = "loop.vote";

}  // namespace

void VoteOptions::Check() const {
  auto fail = [](const char* field, const std::string& expected) {
    throw InputError("options", std::string(kPath) + "." + field, "expected " + expected);
  };
  if (exclude_recent_keyframes < 0) fail("exclude_recent_keyframes", "a count >= 0");
  if (!(min_age_s >= 0)) fail("min_age_s", "a time >= 0");
  if (!(min_path_m >= 0)) fail("min_path_m", "a distance >= 0");
  if (!(max_view_angle_deg >= 0 && max_view_angle_deg < 180)) fail("max_view_angle_deg", "0 (no test) or an angle in (0, 180)");
  if (min_votes < 1) fail("min_votes", "a count >= 1");
  if (!(min_vote_fraction >= 0 && min_vote_fraction <= 1)) fail("min_vote_fraction", "a fraction in [0, 1]");
  if (!(border_px >= 0)) fail("border_px", "a distance >= 0");
  if (!(min_depth_m >= 0)) fail("min_depth_m", "a depth >= 0");
  if (!(max_depth_m >= 0) || (max_depth_m > 0 && max_depth_m <= min_depth_m)) {
    fail("max_depth_m", "0 (no limit) or a depth > min_depth_m");
  }
}

VoteOptions ReadVoteOptions(const nlohmann::json& object, const std::string& source) {
  VoteOptions options;
  if (object.is_null()) return options;
  io::JsonFields fields(object, kPath, source);
  fields.Read("exclude_recent_keyframes", &options.exclude_recent_keyframes);
  fields.Read("min_age_s", &options.min_age_s);
  fields.Read("min_path_m", &options.min_path_m);
  fields.Read("max_view_angle_deg", &options.max_view_angle_deg);
  fields.Read("min_votes", &options.min_votes);
  fields.Read("min_vote_fraction", &options.min_vote_fraction);
  fields.Read("border_px", &options.border_px);
  fields.Read("min_depth_m", &options.min_depth_m);
  fields.Read("max_depth_m", &options.max_depth_m);
  fields.Finish();
  io::CheckOptionsFrom(options, source);
  return options;
}

nlohmann::json ToJson(const VoteOptions& o) {
  return {{"exclude_recent_keyframes", o.exclude_recent_keyframes},
          {"min_age_s", o.min_age_s},
          {"min_path_m", o.min_path_m},
          {"max_view_angle_deg", o.max_view_angle_deg},
          {"min_votes", o.min_votes},
          {"min_vote_fraction", o.min_vote_fraction},
          {"border_px", o.border_px},
          {"min_depth_m", o.min_depth_m},
          {"max_depth_m", o.max_depth_m}};
}

KeyframeVoter::KeyframeVoter(VoteOptions options, const geometry::PinholeCamera& camera)
    : options_(std::move(options)), camera_(camera) {
  options_.Check();
  LB_CHECK(camera_.width_px > 0 && camera_.height_px > 0 && camera_.fx_px > 0 && camera_.fy_px > 0, "bad camera");
}

void KeyframeVoter::Reset() {
  bounds_.clear();
  indexed_landmarks_ = 0;
}

void KeyframeVoter::Update(const odometry::GlobalMap& map) {
  const auto& landmarks = map.landmarks();
  if (landmarks.size() < indexed_landmarks_) Reset();  // a different (smaller) map
  if (bounds_.size() < map.keyframes().size()) bounds_.resize(map.keyframes().size());
  for (size_t i = indexed_landmarks_; i < landmarks.size(); ++i) {
    const int k = landmarks[i].keyframe_index;
    LB_CHECK(k >= 0, "landmark without a keyframe");
    if (static_cast<size_t>(k) >= bounds_.size()) bounds_.resize(static_cast<size_t>(k) + 1);
    auto& b = bounds_[static_cast<size_t>(k)];
    b.landmarks.push_back(static_cast<int>(i));
    b.sum += landmarks[i].point_in_world;
    b.dirty = true;
  }
  indexed_landmarks_ = landmarks.size();
  for (auto& b : bounds_) {
    if (!b.dirty) continue;
    b.centre = b.sum / static_cast<double>(b.landmarks.size());
    double r2 = 0;
    for (int i : b.landmarks) r2 = std::max(r2, (landmarks[static_cast<size_t>(i)].point_in_world - b.centre).squaredNorm());
    b.radius_m = std::sqrt(r2);
    b.dirty = false;
  }
}

VoteResult KeyframeVoter::Vote(const odometry::GlobalMap& map, const geometry::Rigid3d& world_from_cam,
                               std::int64_t now_ns) {
  Update(map);
  VoteResult result;
  result.votes_per_keyframe.assign(std::max(bounds_.size(), map.keyframes().size()), 0);
  const geometry::Rigid3d cam_from_world = world_from_cam.Inverse();
  const Eigen::Matrix3d r = cam_from_world.RotationMatrix();
  const Eigen::Vector3d& t = cam_from_world.translation;
  const double u_min = options_.border_px, u_max = camera_.width_px - 1 - options_.border_px;
  const double v_min = options_.border_px, v_max = camera_.height_px - 1 - options_.border_px;
  // Side planes of the frustum through the camera centre: x >= a z, x <= b z, y >= c z, y <= d z.
  const double a = (u_min - camera_.cx_px) / camera_.fx_px, b = (u_max - camera_.cx_px) / camera_.fx_px;
  const double c = (v_min - camera_.cy_px) / camera_.fy_px, d = (v_max - camera_.cy_px) / camera_.fy_px;
  const Eigen::Vector3d planes[4] = {Eigen::Vector3d(1, 0, -a).normalized(), Eigen::Vector3d(-1, 0, b).normalized(),
                                     Eigen::Vector3d(0, 1, -c).normalized(), Eigen::Vector3d(0, -1, d).normalized()};
  const auto& landmarks = map.landmarks();
  const bool check_view_angle = options_.max_view_angle_deg > 0;
  const double cos_max_view_angle = std::cos(options_.max_view_angle_deg * M_PI / 180);
  const Eigen::Vector3d camera_centre = world_from_cam.translation;
  for (size_t k = 0; k < bounds_.size(); ++k) {
    const auto& bound = bounds_[k];
    if (bound.landmarks.empty()) continue;
    const Eigen::Vector3d centre = r * bound.centre + t;
    bool outside = centre.z() + bound.radius_m < options_.min_depth_m;
    if (options_.max_depth_m > 0) outside = outside || centre.z() - bound.radius_m > options_.max_depth_m;
    for (const auto& n : planes) outside = outside || n.dot(centre) < -bound.radius_m;
    if (outside) continue;
    int votes = 0;
    const Eigen::Vector3d keyframe_centre = map.keyframes()[k].world_from_cam.translation;
    for (int i : bound.landmarks) {
      const Eigen::Vector3d& point_in_world = landmarks[static_cast<size_t>(i)].point_in_world;
      const Eigen::Vector3d p = r * point_in_world + t;
      if (p.z() < options_.min_depth_m || p.z() <= 0) continue;
      if (options_.max_depth_m > 0 && p.z() > options_.max_depth_m) continue;
      const double u = camera_.fx_px * p.x() / p.z() + camera_.cx_px;
      const double v = camera_.fy_px * p.y() / p.z() + camera_.cy_px;
      if (!(u >= u_min && u <= u_max && v >= v_min && v <= v_max)) continue;
      if (check_view_angle) {
        const Eigen::Vector3d from_keyframe = point_in_world - keyframe_centre, from_camera = point_in_world - camera_centre;
        if (from_keyframe.dot(from_camera) < cos_max_view_angle * from_keyframe.norm() * from_camera.norm()) continue;
      }
      ++votes;
    }
    result.num_projected += static_cast<int>(bound.landmarks.size());
    result.votes_per_keyframe[k] = votes;
  }
  const int newest = static_cast<int>(map.keyframes().size()) - 1;
  int last_candidate = newest - options_.exclude_recent_keyframes;
  if (now_ns >= 0) {
    const auto min_age_ns = static_cast<std::int64_t>(options_.min_age_s * 1e9);
    // Exactly min_age_s old is still too young: eval's ground-truth loops need |t_i - t_j| > 5 s
    // strictly, and at 10 fps a frame 50 frames back is exactly 5 s old (twin_corridors: three
    // accepted loops at 5.0 s that the ground truth calls false).
    while (last_candidate >= 0 && map.keyframes()[static_cast<size_t>(last_candidate)].timestamp_ns >= now_ns - min_age_ns) {
      --last_candidate;
    }
  }
  if (options_.min_path_m > 0 && last_candidate >= 0) {
    // Back along the keyframes from the current pose until min_path_m of path lies between.
    const auto& keyframes = map.keyframes();
    const auto centre = [&](int k) -> const Eigen::Vector3d& {
      return keyframes[static_cast<size_t>(k)].world_from_cam.translation;
    };
    double path_m = (world_from_cam.translation - centre(newest)).norm();
    int k = newest;
    while (k > 0 && path_m < options_.min_path_m) {
      path_m += (centre(k) - centre(k - 1)).norm();
      --k;
    }
    last_candidate = std::min(last_candidate, path_m >= options_.min_path_m ? k : -1);
  }
  result.newest_candidate = last_candidate;
  int best = -1;
  for (int k = 0; k <= last_candidate && k < static_cast<int>(result.votes_per_keyframe.size()); ++k) {
    // Ties go to the older keyframe (strict >), which keeps the result independent of ordering.
    if (best < 0 || result.votes_per_keyframe[static_cast<size_t>(k)] > result.votes_per_keyframe[static_cast<size_t>(best)]) {
      best = k;
    }
  }
  if (best < 0) {
    result.message = "no keyframe older than the newest " + std::to_string(options_.exclude_recent_keyframes) +
                     ", min_age_s and min_path_m";
    return result;
  }
  result.keyframe_index = best;
  result.votes = result.votes_per_keyframe[static_cast<size_t>(best)];
  const size_t owned = bounds_[static_cast<size_t>(best)].landmarks.size();
  result.score = owned > 0 ? static_cast<double>(result.votes) / static_cast<double>(owned) : 0;
  if (result.votes < options_.min_votes) {
    result.message = "best old keyframe has " + std::to_string(result.votes) + " votes < min_votes " +
                     std::to_string(options_.min_votes);
    return result;
  }
  if (result.score < options_.min_vote_fraction) {
    result.message = "best old keyframe has only a fraction " + std::to_string(result.score) + " of its landmarks in view";
    return result;
  }
  result.success = true;
  return result;
}

}  // namespace loopbench::loop
