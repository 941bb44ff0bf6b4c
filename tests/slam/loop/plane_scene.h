// A textured plane seen by two cameras, for the loop verifier and localizer tests: the keyframe
// looks at the plane z = depth (its own frame); the second view is the plane-induced homography
// warp of the keyframe image, so every keyframe corner's landmark and its true pixel in the second
// view are known exactly.
#pragma once

#include <Eigen/Geometry>
#include <opencv2/core/eigen.hpp>

#include "slam/features/harris.h"
#include "slam/geometry/pinhole_camera.h"
#include "slam/odometry/map.h"
#include "synthetic_images.h"

namespace loopbench::loop::testing {

inline geometry::PinholeCamera PlaneCamera() { return geometry::PinholeCamera::FromHorizontalFov(320, 240, 60); }

// Keyframe `index` at `world_from_keyframe`, image TexturedImage(seed), landmarks on its plane at
// `depth_m` behind its Harris corners (ids from *next_id on), appended to `map`.
inline void AddPlaneKeyframe(odometry::GlobalMap* map, int index, const geometry::Rigid3d& world_from_keyframe,
                             std::uint64_t seed, double depth_m, std::int64_t* next_id) {
  odometry::Keyframe keyframe;
  keyframe.keyframe_index = index;
  keyframe.frame_index = 100 * index;
  keyframe.world_from_cam = world_from_keyframe;
  keyframe.left = TexturedImage(320, 240, seed);
  std::vector<odometry::Landmark> landmarks;
  for (const auto& corner : features::DetectHarrisCorners(keyframe.left, features::HarrisOptions{})) {
    odometry::Landmark landmark;
    landmark.id = (*next_id)++;
    landmark.keyframe_index = index;
    landmark.keyframe_px = corner;
    landmark.point_in_world = world_from_keyframe * PlaneCamera().Backproject(Eigen::Vector2d(corner.x, corner.y), depth_m);
    landmarks.push_back(landmark);
    keyframe.landmark_ids.push_back(landmark.id);
    keyframe.corners_px.push_back(corner);
  }
  map->AddLandmarks(landmarks);
  map->AddKeyframe(std::move(keyframe));
}

// H with current_px ~ H keyframe_px for the plane z = depth_m of the keyframe frame.
inline cv::Matx33d PlaneHomography(const geometry::Rigid3d& current_from_keyframe, double depth_m) {
  const Eigen::Matrix3d k = PlaneCamera().K();
  const Eigen::Matrix3d h = k *
                            (current_from_keyframe.RotationMatrix() +
                             current_from_keyframe.translation * Eigen::RowVector3d(0, 0, 1) / depth_m) *
                            k.inverse();
  cv::Matx33d out;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) out(r, c) = h(r, c);
  }
  return out;
}

// A small view change: yaw, then a sideways and forward step (keyframe frame).
inline geometry::Rigid3d SmallViewChange(double yaw_deg, double side_m, double forward_m) {
  const Eigen::Quaterniond r(Eigen::AngleAxisd(yaw_deg * M_PI / 180, Eigen::Vector3d::UnitY()));
  return geometry::Rigid3d(r, Eigen::Vector3d(side_m, 0, forward_m));  // keyframe_from_current
}

// One keyframe on the plane z = depth_m (its frame) and a revisit image of that plane from
// keyframe_from_current, with the true poses.
struct PlaneRevisit {
  odometry::GlobalMap map;
  geometry::Rigid3d world_from_current;
  geometry::Rigid3d keyframe_from_current;
  cv::Mat current;
};
inline PlaneRevisit MakePlaneRevisit(const geometry::Rigid3d& world_from_keyframe, std::uint64_t seed, double depth_m,
                                     const geometry::Rigid3d& keyframe_from_current) {
  PlaneRevisit scene;
  std::int64_t next_id = 0;
  AddPlaneKeyframe(&scene.map, 0, world_from_keyframe, seed, depth_m, &next_id);
  scene.keyframe_from_current = keyframe_from_current;
  scene.world_from_current = world_from_keyframe * keyframe_from_current;
  scene.current = Warp(scene.map.keyframes()[0].left, PlaneHomography(keyframe_from_current.Inverse(), depth_m));
  return scene;
}

}  // namespace loopbench::loop::testing
