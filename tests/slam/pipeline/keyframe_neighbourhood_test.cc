#include "slam/pipeline/keyframe_neighbourhood.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>

namespace loopbench::pipeline {
namespace {

const geometry::PinholeCamera kCamera = geometry::PinholeCamera::FromHorizontalFov(320, 240, 60);

// Five keyframes 0.1 m apart along x, all looking along +z at a wall 3 m away. Keyframe k owns
// landmarks 10k..10k+2 on the wall in front of it and observes them only; landmark 10k+3 of each
// is behind the cameras (observed, in no real map, to test the depth test); keyframe 2 also
// observes landmark 10 (keyframe 1's), so it must not be added twice.
odometry::GlobalMap Map() {
  odometry::GlobalMap map;
  std::vector<odometry::Landmark> landmarks;
  for (int k = 0; k < 5; ++k) {
    for (int i = 0; i < 4; ++i) {
      odometry::Landmark l;
      l.id = 10 * k + i;
      l.keyframe_index = k;
      l.point_in_world = i < 3 ? Eigen::Vector3d(0.1 * k + 0.2 * (i - 1), 0.1 * i, 3.0) : Eigen::Vector3d(0.1 * k, 0, -1.0);
      landmarks.push_back(l);
    }
  }
  // Ids must be dense for the map (FindLandmark): fill the gaps with far-off points nobody observes.
  std::vector<odometry::Landmark> dense;
  for (int id = 0; id < 50; ++id) {
    auto it = std::find_if(landmarks.begin(), landmarks.end(), [&](const odometry::Landmark& l) { return l.id == id; });
    odometry::Landmark l;
    if (it != landmarks.end()) {
      l = *it;
    } else {
      l.id = id;
      l.point_in_world = Eigen::Vector3d(100, 100, 100);
    }
    dense.push_back(l);
  }
  map.AddLandmarks(dense);
  for (int k = 0; k < 5; ++k) {
    odometry::Keyframe keyframe;
    keyframe.keyframe_index = k;
    keyframe.frame_index = 10 * k;
    keyframe.world_from_cam = geometry::Rigid3d(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0.1 * k, 0, 0));
    for (int i = 0; i < 4; ++i) {
      keyframe.landmark_ids.push_back(10 * k + i);
      keyframe.corners_px.emplace_back(static_cast<float>(k), static_cast<float>(i));  // not looked at
    }
    if (k == 2) {
      keyframe.landmark_ids.push_back(10);
      keyframe.corners_px.emplace_back(0.f, 0.f);
    }
    map.AddKeyframe(keyframe);
  }
  return map;
}

TEST(WithNeighbourLandmarks, NoNeighboursGivesTheKeyframeItself) {
  const odometry::GlobalMap map = Map();
  const odometry::Keyframe k = WithNeighbourLandmarks(map, 2, kCamera, NeighbourhoodOptions{});
  EXPECT_EQ(k.landmark_ids, map.keyframes()[2].landmark_ids);
  EXPECT_EQ(k.corners_px, map.keyframes()[2].corners_px);
}

TEST(WithNeighbourLandmarks, AddsTheNeighboursLandmarksAtTheirProjection) {
  const odometry::GlobalMap map = Map();
  NeighbourhoodOptions options;
  options.neighbours = 1;
  const odometry::Keyframe k = WithNeighbourLandmarks(map, 2, kCamera, options);
  // Its own 5 first, unchanged; then keyframe 1's 11, 12 (10 is there already; 13 is behind),
  // then keyframe 3's 30, 31, 32.
  ASSERT_EQ(k.landmark_ids.size(), 10u);
  EXPECT_TRUE(std::equal(map.keyframes()[2].landmark_ids.begin(), map.keyframes()[2].landmark_ids.end(), k.landmark_ids.begin()));
  EXPECT_EQ(std::vector<std::int64_t>(k.landmark_ids.begin() + 5, k.landmark_ids.end()),
            (std::vector<std::int64_t>{11, 12, 30, 31, 32}));
  const geometry::Rigid3d cam_from_world = map.keyframes()[2].world_from_cam.Inverse();
  for (size_t c = 5; c < k.landmark_ids.size(); ++c) {
    const Eigen::Vector2d expected = *kCamera.Project(cam_from_world * map.landmarks()[k.landmark_ids[c]].point_in_world);
    EXPECT_NEAR(k.corners_px[c].x, expected.x(), 1e-4);
    EXPECT_NEAR(k.corners_px[c].y, expected.y(), 1e-4);
  }
}

TEST(WithNeighbourLandmarks, NoNeighbourNewerThanTheNewestCandidate) {
  const odometry::GlobalMap map = Map();
  NeighbourhoodOptions options;
  options.neighbours = 2;
  options.newest_keyframe = 2;
  const odometry::Keyframe k = WithNeighbourLandmarks(map, 2, kCamera, options);
  for (std::int64_t id : k.landmark_ids) EXPECT_LT(id, 30) << "landmark of keyframe 3 or 4 added";
  EXPECT_EQ(k.landmark_ids.size(), 5u + 2u + 3u);  // keyframe 1: 11, 12; keyframe 0: 0, 1, 2
}

TEST(WithNeighbourLandmarks, ProjectionsOutsideTheImageAreLeftOut) {
  odometry::GlobalMap map = Map();
  // Turn keyframe 3 by 90 deg: what it observes is outside keyframe 2's image.
  odometry::GlobalMap turned;
  turned.AddLandmarks(map.landmarks());
  for (int k = 0; k < 5; ++k) {
    odometry::Keyframe keyframe = map.keyframes()[static_cast<size_t>(k)];
    if (k == 3) {
      keyframe.world_from_cam = geometry::Rigid3d(Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY())),
                                                  keyframe.world_from_cam.translation);
    }
    turned.AddKeyframe(keyframe);
  }
  // Seen from the turned keyframe 3, the wall is at the image's edge or beyond.
  NeighbourhoodOptions options;
  options.neighbours = 1;
  const odometry::Keyframe k = WithNeighbourLandmarks(turned, 3, kCamera, options);
  EXPECT_EQ(k.landmark_ids.size(), 4u);
}

}  // namespace
}  // namespace loopbench::pipeline
