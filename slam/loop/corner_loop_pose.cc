#include "slam/loop/corner_loop_pose.h"

#include "slam/io/error.h"
#include "slam/io/json_file.h"
#include "slam/loop/corner_matcher.h"
#include "slam/odometry/pose_ransac.h"

namespace loopbench::loop {

CornerMatcherOptions CornerPoseMatcherDefaults() {
  CornerMatcherOptions options;
  options.klt_pyramid_levels = 0;
  options.single_circle_extra_descriptor_pairs = 0;  // as measured (P3P checks the matches)
  return options;
}

void CornerLoopPoseOptions::Check() const {
  auto fail = [](const char* field, const char* expected) {
    throw InputError("options", std::string("loop.appearance.corner_pose.") + field, expected);
  };
  if (!(min_depth_m > 0 && max_depth_m > min_depth_m)) fail("max_depth_m", "expected 0 < min_depth_m < max_depth_m");
  if (!(max_reprojection_px > 0)) fail("max_reprojection_px", "expected a distance > 0");
  if (min_inliers < 4) fail("min_inliers", "expected an integer >= 4");
  if (!(min_inlier_ratio >= 0 && min_inlier_ratio <= 1)) fail("min_inlier_ratio", "expected a fraction in [0, 1]");
  if (!(max_rms_px > 0)) fail("max_rms_px", "expected a distance > 0");
  if (matcher.klt_pyramid_levels < 0 || matcher.klt_pyramid_levels > 6) {
    fail("klt_pyramid_levels", "expected a count in [0, 6]");
  }
  stereo.Check();
  matcher.Check();
}

CornerLoopPoseOptions ReadCornerLoopPoseOptions(const nlohmann::json& object, const std::string& path,
                                                const std::string& source) {
  CornerLoopPoseOptions o;
  if (object.is_null()) return o;
  io::JsonFields fields(object, path, source);
  fields.Read("enabled", &o.enabled);
  fields.Read("min_depth_m", &o.min_depth_m);
  fields.Read("max_depth_m", &o.max_depth_m);
  fields.Read("max_reprojection_px", &o.max_reprojection_px);
  fields.Read("seed", &o.seed);
  fields.Read("min_inliers", &o.min_inliers);
  fields.Read("min_inlier_ratio", &o.min_inlier_ratio);
  fields.Read("max_rms_px", &o.max_rms_px);
  fields.Read("klt_pyramid_levels", &o.matcher.klt_pyramid_levels);
  fields.Finish();
  io::CheckOptionsFrom(o, source);
  return o;
}

nlohmann::json ToJson(const CornerLoopPoseOptions& o) {
  return {{"enabled", o.enabled},
          {"min_depth_m", o.min_depth_m},
          {"max_depth_m", o.max_depth_m},
          {"max_reprojection_px", o.max_reprojection_px},
          {"seed", o.seed},
          {"min_inliers", o.min_inliers},
          {"min_inlier_ratio", o.min_inlier_ratio},
          {"max_rms_px", o.max_rms_px},
          {"klt_pyramid_levels", o.matcher.klt_pyramid_levels}};
}

CornerLoopPose EstimateCornerLoopPose(const cv::Mat& match_left, const cv::Mat& match_right, const cv::Mat& query_left,
                                      const geometry::StereoRig& rig, const CornerLoopPoseOptions& options,
                                      std::uint64_t stream) {
  CornerLoopPose result;
  const CornerMatchResult matched = CornerMatcher(options.matcher).Match(match_left, query_left);
  result.matches = static_cast<int>(matched.matches.size());
  if (!matched.success) {
    result.message = "corner pose: " + matched.message;
    return result;
  }
  // Depth of the matched corners of the match frame only (the 1-D KLT into its right image).
  std::vector<cv::Point2f> corners_a;
  for (const PointMatch& m : matched.matches) corners_a.push_back(m.a);
  const std::vector<features::StereoMatch> stereo = features::MatchStereo(match_left, match_right, corners_a, options.stereo);
  std::vector<cv::Point3d> points;
  std::vector<cv::Point2d> pixels;
  for (size_t k = 0; k < stereo.size(); ++k) {
    const features::StereoMatch& s = stereo[k];
    if (!s.valid || !(s.disparity_px > 0)) continue;
    const double depth_m = rig.DepthM(s.disparity_px);
    if (depth_m < options.min_depth_m || depth_m > options.max_depth_m) continue;
    const Eigen::Vector3d point = rig.camera.Backproject(Eigen::Vector2d(s.left_px.x, s.left_px.y), depth_m);
    points.emplace_back(point.x(), point.y(), point.z());
    pixels.emplace_back(matched.matches[k].b.x, matched.matches[k].b.y);
  }
  odometry::PoseRansacOptions pose_options;
  pose_options.max_reprojection_px = options.max_reprojection_px;
  pose_options.min_inliers = options.min_inliers;
  pose_options.seed = options.seed;
  const odometry::PoseRansacResult pose = odometry::EstimatePoseRansac(points, pixels, rig.camera, pose_options, stream);
  result.inliers = pose.num_inliers;
  if (!pose.success) {
    result.message = "corner pose: " + pose.message;
    return result;
  }
  result.inlier_ratio = static_cast<double>(pose.num_inliers) / static_cast<double>(points.size());
  result.rms_px = pose.rms_reprojection_px;
  if (result.inlier_ratio < options.min_inlier_ratio) {
    result.message = "corner pose: inlier ratio below min_inlier_ratio";
    return result;
  }
  if (result.rms_px > options.max_rms_px) {
    result.message = "corner pose: RMS reprojection error above max_rms_px";
    return result;
  }
  // The points are in the match camera, so the pose maps match camera -> query camera.
  result.query_from_match = pose.cam_from_world;
  result.success = true;
  result.message = "ok (corner pose)";
  return result;
}

}  // namespace loopbench::loop
