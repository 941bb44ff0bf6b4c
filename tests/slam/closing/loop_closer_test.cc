#include "slam/closing/loop_closer.h"

#include <gtest/gtest.h>

#include "ring.h"
#include "slam/closing/closed_trajectory.h"
#include "slam/io/error.h"
#include "slam/io/trajectory_io.h"
#include "tests/testing/paths.h"

namespace loopbench::closing {
namespace {

// Keyframes 0..n-1 at the drifted ring's poses, each owning two landmarks in front of it; the
// current frame is the ring's node n.
odometry::GlobalMap RingMap(const std::vector<geometry::Rigid3d>& ring) {
  odometry::GlobalMap map;
  std::int64_t id = 0;
  for (size_t k = 0; k + 1 < ring.size(); ++k) {
    odometry::Keyframe keyframe;
    keyframe.keyframe_index = static_cast<int>(k);
    keyframe.frame_index = static_cast<int>(5 * k);
    keyframe.timestamp_ns = static_cast<std::int64_t>(5 * k) * 100'000'000;
    keyframe.world_from_cam = ring[k];
    std::vector<odometry::Landmark> landmarks;
    for (const Eigen::Vector3d& p : {Eigen::Vector3d(0.5, 0.1, 3), Eigen::Vector3d(-1, -0.2, 6)}) {
      odometry::Landmark l;
      l.id = id++;
      l.keyframe_index = static_cast<int>(k);
      l.point_in_world = ring[k] * p;
      landmarks.push_back(l);
      keyframe.landmark_ids.push_back(l.id);
      keyframe.corners_px.emplace_back(0.f, 0.f);
    }
    map.AddLandmarks(landmarks);
    map.AddKeyframe(std::move(keyframe));
  }
  return map;
}

class LoopCloserTest : public ::testing::TestWithParam<std::string> {};

TEST_P(LoopCloserTest, MovesTheRingAndReanchorsItsLandmarks) {
  constexpr int n = 12;
  const auto truth = testing::TrueRing(n);
  const auto vo = testing::DriftedRing(truth, 0.005, Eigen::Vector3d(0.01, 0, 0.02));
  // Keyframe 0 and 1 before the loop; the revisited keyframe is 2 (at the truth for it).
  odometry::GlobalMap map = RingMap(vo);
  const odometry::GlobalMap before = map;
  ClosingOptions options;
  options.method = GetParam();
  const geometry::Rigid3d loop = vo[2] * (truth[2].Inverse() * truth[n]);  // current frame against keyframe 2
  const ClosingResult result = CloseLoop(&map, 2, vo[n], loop, options);
  ASSERT_TRUE(result.success) << result.message;
  EXPECT_EQ(result.ring_keyframes.front(), 2);
  EXPECT_EQ(result.ring_keyframes.back(), n - 1);
  EXPECT_EQ(result.landmarks_moved, 2 * (n - 2));
  EXPECT_GT(result.translation_error_m, 0.1);
  // The cycle method lands on the loop pose exactly; the optimisers weigh the loop edge (sigma 2 cm)
  // against a chain of ten 5 mm odometry edges, which keeps a few percent of the error.
  EXPECT_LT((result.world_from_current.translation - loop.translation).norm(),
            GetParam() == "cycle" ? 1e-12 : 0.05 * result.translation_error_m);
  for (int k = 0; k < n; ++k) {
    const auto& kf = map.keyframes()[static_cast<size_t>(k)];
    if (k <= 2) {
      EXPECT_LT((kf.world_from_cam.translation - vo[k].translation).norm(), 1e-12) << k;  // untouched
    } else {
      EXPECT_GT((kf.world_from_cam.translation - vo[k].translation).norm(), 1e-4) << k;
    }
    // Every landmark keeps its coordinates in its keyframe's frame.
    for (int j = 0; j < 2; ++j) {
      const size_t i = static_cast<size_t>(2 * k + j);
      const Eigen::Vector3d in_cam_before =
          before.keyframes()[static_cast<size_t>(k)].world_from_cam.Inverse() * before.landmarks()[i].point_in_world;
      const Eigen::Vector3d in_cam_after = kf.world_from_cam.Inverse() * map.landmarks()[i].point_in_world;
      EXPECT_LT((in_cam_after - in_cam_before).norm(), 1e-12);
    }
  }
  // The images and ids are carried over.
  EXPECT_EQ(map.landmarks().size(), before.landmarks().size());
  EXPECT_EQ(map.keyframes()[5].landmark_ids, before.keyframes()[5].landmark_ids);
}

INSTANTIATE_TEST_SUITE_P(Methods, LoopCloserTest, ::testing::Values("cycle", "pose_graph", "constrained"));

TEST(LoopCloser, LeavesTheMapAloneOnABadKeyframe) {
  const auto ring = testing::TrueRing(4);
  odometry::GlobalMap map = RingMap(ring);
  const ClosingResult result = CloseLoop(&map, 9, ring[4], ring[4], ClosingOptions{});
  EXPECT_FALSE(result.success);
  EXPECT_EQ(map.keyframes()[1].world_from_cam.translation, ring[1].translation);
}

TEST(LoopCloser, CurrentKeyframeEndsTheRingAtTheLoopPose) {
  // The current frame is the newest keyframe itself (n - 1): the ring ends there, that keyframe
  // moves onto the loop pose exactly (cycle) and the ring composes without an extra node.
  constexpr int n = 12;
  const auto truth = testing::TrueRing(n);
  const auto vo = testing::DriftedRing(truth, 0.005, Eigen::Vector3d(0.01, 0, 0.02));
  odometry::GlobalMap map = RingMap(vo);
  const geometry::Rigid3d loop = vo[2] * (truth[2].Inverse() * truth[n - 1]);
  const ClosingResult result = CloseLoop(&map, 2, vo[n - 1], loop, ClosingOptions{}, /*current_is_last_keyframe=*/true);
  ASSERT_TRUE(result.success) << result.message;
  EXPECT_EQ(result.ring_keyframes.size(), static_cast<size_t>(n - 2));
  const auto& last = map.keyframes().back().world_from_cam;
  EXPECT_LT((last.translation - loop.translation).norm(), 1e-12);
  EXPECT_LT(geometry::RotationAngleRad(last.rotation.inverse() * loop.rotation), 1e-12);
  EXPECT_LT((result.world_from_current.translation - loop.translation).norm(), 1e-12);
  // A ring of the revisited keyframe alone cannot be closed this way.
  odometry::GlobalMap small = RingMap(testing::TrueRing(1));
  EXPECT_FALSE(CloseLoop(&small, 0, vo[0], vo[0], ClosingOptions{}, true).success);
}

TEST(LoopCloser, MoveLandmarkKeepsTheRefinementSumsInStep) {
  odometry::Landmark landmark;
  const Eigen::Vector3d a(1, 2, 3), b(1.2, 2.1, 2.9);
  landmark.weighted_sum_in_world = 0.25 * a + 0.75 * b;
  landmark.sum_weight = 1.0;
  landmark.point_in_world = landmark.weighted_sum_in_world;
  const geometry::Rigid3d move(Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d(0, 1, 0.2).normalized())),
                               Eigen::Vector3d(0.5, -0.1, 2));
  MoveLandmark(move, &landmark);
  EXPECT_LT((landmark.point_in_world - move * (0.25 * a + 0.75 * b)).norm(), 1e-12);
  // The next stereo observation averages in the moved frame: the sums are those of moved points.
  EXPECT_LT((landmark.weighted_sum_in_world - (0.25 * (move * a) + 0.75 * (move * b))).norm(), 1e-12);
}

TEST(LoopCloser, MoveLandmarkMovesTheWindowPrior) {
  odometry::Landmark landmark;
  const Eigen::Vector3d mean(1, 2, 3);
  Eigen::Matrix3d information;
  information << 4, 1, 0, 1, 3, 0.5, 0, 0.5, 9;  // anisotropic, as a stereo prior is
  landmark.prior_information = information;
  landmark.prior_information_vector = information * mean;
  const geometry::Rigid3d move(Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 0.3, 0).normalized())),
                               Eigen::Vector3d(-0.4, 0.2, 1));
  MoveLandmark(move, &landmark);
  // The moved prior is centred on the moved mean, and its shape turns with the rotation.
  const Eigen::Vector3d moved_mean = landmark.prior_information.ldlt().solve(landmark.prior_information_vector);
  EXPECT_LT((moved_mean - move * mean).norm(), 1e-12);
  const Eigen::Matrix3d r = move.RotationMatrix();
  EXPECT_LT((landmark.prior_information - r * information * r.transpose()).norm(), 1e-12);
}

TEST(LoopCloser, MoveSegmentMovesOnlyTheLostSegment) {
  const auto ring = testing::TrueRing(6);
  odometry::GlobalMap map = RingMap(ring);  // keyframes 0..5, two landmarks each
  const odometry::GlobalMap before = map;
  std::vector<odometry::Landmark> local = {before.landmarks()[8], before.landmarks()[2]};  // keyframes 4 and 1
  const geometry::Rigid3d world_from_segment(Eigen::Quaterniond(Eigen::AngleAxisd(1.0, Eigen::Vector3d::UnitY())),
                                             Eigen::Vector3d(3, 0, -1));
  EXPECT_EQ(MoveSegment(&map, 4, world_from_segment, &local), 2 * 2 + 1);
  for (size_t k = 0; k < 6; ++k) {
    const geometry::Rigid3d expected = k >= 4 ? world_from_segment * ring[k] : ring[k];
    EXPECT_LT((map.keyframes()[k].world_from_cam.translation - expected.translation).norm(), 1e-12) << k;
    for (size_t j = 0; j < 2; ++j) {
      const size_t i = 2 * k + j;
      const Eigen::Vector3d p = k >= 4 ? world_from_segment * before.landmarks()[i].point_in_world
                                        : before.landmarks()[i].point_in_world;
      EXPECT_LT((map.landmarks()[i].point_in_world - p).norm(), 1e-12) << i;
    }
  }
  EXPECT_LT((local[0].point_in_world - world_from_segment * before.landmarks()[8].point_in_world).norm(), 1e-12);
  EXPECT_EQ(local[1].point_in_world, before.landmarks()[2].point_in_world);
}

TEST(ClosedTrajectory, FramesFollowTheirKeyframesThroughAClosing) {
  constexpr int n = 12;
  const auto truth = testing::TrueRing(n);
  const auto vo = testing::DriftedRing(truth, 0.005, Eigen::Vector3d(0.01, 0, 0.02));
  odometry::GlobalMap map = RingMap(vo);
  // Frames between keyframes: 5 per keyframe, slightly ahead of it.
  std::vector<FrameAnchor> anchors;
  for (int f = 0; f < 5 * (n - 1); ++f) {
    const auto& kf = map.keyframes()[static_cast<size_t>(f / 5)];
    const geometry::Rigid3d world_from_cam = kf.world_from_cam * geometry::Rigid3d(Eigen::Quaterniond::Identity(),
                                                                                   Eigen::Vector3d(0, 0, 0.05 * (f % 5)));
    anchors.push_back(AnchorFrame(f, static_cast<std::int64_t>(f) * 100'000'000, world_from_cam, kf));
  }
  anchors.push_back({5 * (n - 1), 5 * (n - 1) * 100'000'000LL, -1, truth[0]});  // unanchored: kept as is
  const io::StampedTrajectory online = ClosedTrajectory(anchors, map);
  const ClosingResult result = CloseLoop(&map, 0, vo[n], truth[n], ClosingOptions{});
  ASSERT_TRUE(result.success);
  const io::StampedTrajectory closed = ClosedTrajectory(anchors, map);
  ASSERT_EQ(closed.size(), anchors.size());
  for (size_t f = 0; f + 1 < anchors.size(); ++f) {
    const auto& kf_before = result.world_from_keyframe_before[f / 5];
    const auto& kf_after = result.world_from_keyframe_after[f / 5];
    // Relative to its keyframe the frame is where it was.
    const geometry::Rigid3d rel_before = kf_before.Inverse() * online[f].world_from_cam;
    const geometry::Rigid3d rel_after = kf_after.Inverse() * closed[f].world_from_cam;
    EXPECT_LT((rel_before.translation - rel_after.translation).norm(), 1e-12);
    EXPECT_EQ(closed[f].timestamp_ns, anchors[f].timestamp_ns);
  }
  EXPECT_EQ(closed.back().world_from_cam.translation, truth[0].translation);

  // The file round-trips.
  ::loopbench::testing::ScratchDir scratch;
  const auto file = scratch.path() / "trajectory_closed.txt";
  WriteClosedTrajectory(file, anchors, map);
  const io::StampedTrajectory read = io::ReadTumTrajectory(file);
  ASSERT_EQ(read.size(), closed.size());
  for (size_t f = 0; f < read.size(); ++f) {
    EXPECT_EQ(read[f].timestamp_ns, closed[f].timestamp_ns);
    EXPECT_EQ(read[f].world_from_cam.translation, closed[f].world_from_cam.translation);
  }
}

TEST(ClosingOptions, ReadsKnownKeysAndRejectsUnknownOnes) {
  const ClosingOptions options = ReadClosingOptions(nlohmann::json{{"method", "pose_graph"}}, "c.json");
  EXPECT_EQ(options.method, "pose_graph");
  EXPECT_EQ(ReadClosingOptions(ToJson(options), "c.json").method, "pose_graph");
  EXPECT_THROW(ReadClosingOptions(nlohmann::json{{"methods", "cycle"}}, "c.json"), InputError);
  try {
    ReadClosingOptions(nlohmann::json{{"method", "magic"}}, "c.json");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.place(), "closing.method");
  }
}

TEST(ClosingOptions, AutoRingStartDependsOnTheMethod) {
  ClosingOptions options;
  EXPECT_EQ(options.ring_start, "auto");
  EXPECT_EQ(options.ResolvedRingStart(), "since_last_closing");  // cycle
  options.method = "pose_graph";
  EXPECT_EQ(options.ResolvedRingStart(), "since_last_closing");
  options.method = "constrained";
  EXPECT_EQ(options.ResolvedRingStart(), "revisited");
  options.ring_start = "since_last_closing";  // an explicit choice stands
  EXPECT_EQ(options.ResolvedRingStart(), "since_last_closing");
  EXPECT_THROW(ReadClosingOptions(nlohmann::json{{"ring_start", "sometimes"}}, "c.json"), InputError);
}

}  // namespace
}  // namespace loopbench::closing
