#include "slam/loop/keyframe_voting.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "slam/io/error.h"
#include "slam/odometry/pose_ransac.h"

namespace loopbench::loop {
namespace {

// A round room: the camera on a circle of radius 2 m about the room's axis (world y, pointing
// down as the camera's), looking radially outward at a cylindrical wall of radius 8 m. Keyframe k
// sits at azimuth k * spacing and owns the wall points behind a grid of its pixels.
constexpr double kCameraRadiusM = 2.0;
constexpr double kWallRadiusM = 8.0;
constexpr int kNumKeyframes = 36;
constexpr double kSpacingRad = 2 * M_PI / kNumKeyframes;

geometry::PinholeCamera Camera() { return geometry::PinholeCamera::FromHorizontalFov(320, 240, 60); }

// Camera z along the outward radius at `azimuth`, y = world y (down), x = y cross z.
geometry::Rigid3d PoseAt(double azimuth_rad, double radius_m = kCameraRadiusM) {
  const Eigen::Vector3d z(std::cos(azimuth_rad), 0, std::sin(azimuth_rad));
  const Eigen::Vector3d y(0, 1, 0);
  Eigen::Matrix3d world_from_cam_rotation;
  world_from_cam_rotation << y.cross(z), y, z;
  return {world_from_cam_rotation, radius_m * z};
}

// Where the ray through `px` from `pose` meets the wall (the cylinder x^2 + z^2 = R^2).
Eigen::Vector3d OnWall(const geometry::Rigid3d& world_from_cam, const Eigen::Vector2d& px) {
  const Eigen::Vector3d o = world_from_cam.translation;
  const Eigen::Vector3d d = world_from_cam.rotation * Camera().RayDirection(px);
  const double a = d.x() * d.x() + d.z() * d.z(), b = 2 * (o.x() * d.x() + o.z() * d.z());
  const double c = o.x() * o.x() + o.z() * o.z() - kWallRadiusM * kWallRadiusM;
  const double s = (-b + std::sqrt(b * b - 4 * a * c)) / (2 * a);
  return o + s * d;
}

odometry::GlobalMap RoundRoomMap() {
  odometry::GlobalMap map;
  std::int64_t id = 0;
  for (int k = 0; k < kNumKeyframes; ++k) {
    odometry::Keyframe keyframe;
    keyframe.keyframe_index = k;
    keyframe.frame_index = 10 * k;
    keyframe.world_from_cam = PoseAt(k * kSpacingRad);
    std::vector<odometry::Landmark> landmarks;
    for (int v = 10; v < 240; v += 20) {
      for (int u = 10; u < 320; u += 20) {
        odometry::Landmark landmark;
        landmark.id = id++;
        landmark.keyframe_index = k;
        landmark.keyframe_px = cv::Point2f(static_cast<float>(u), static_cast<float>(v));
        landmark.point_in_world = OnWall(keyframe.world_from_cam, Eigen::Vector2d(u, v));
        landmarks.push_back(landmark);
        keyframe.landmark_ids.push_back(landmark.id);
        keyframe.corners_px.push_back(landmark.keyframe_px);
      }
    }
    map.AddLandmarks(landmarks);
    map.AddKeyframe(std::move(keyframe));
  }
  return map;
}

// A deterministic value in [-1, 1) from (seed, trial, axis).
double Noise(std::uint64_t seed, std::uint64_t trial, std::uint64_t axis) {
  return static_cast<double>(odometry::HashCounter(seed, trial, axis) >> 11) / static_cast<double>(1ULL << 52) - 1;
}

TEST(KeyframeVoting, RevisitedKeyframeWinsAtTheTruePose) {
  odometry::GlobalMap map = RoundRoomMap();
  KeyframeVoter voter(VoteOptions{}, Camera());
  for (int k : {0, 3, 12, 25}) {
    const VoteResult result = voter.Vote(map, PoseAt(k * kSpacingRad));
    ASSERT_TRUE(result.success) << result.message;
    EXPECT_EQ(result.keyframe_index, k);
    EXPECT_EQ(result.votes, 16 * 12);  // every landmark of the keyframe lands in the image
    EXPECT_DOUBLE_EQ(result.score, 1.0);
    // The culling skips the keyframes looking away: far fewer than all landmarks projected.
    EXPECT_LT(result.num_projected, static_cast<int>(map.landmarks().size()) / 2);
  }
}

TEST(KeyframeVoting, RecentKeyframesAreNeverCandidates) {
  odometry::GlobalMap map = RoundRoomMap();
  VoteOptions options;
  options.exclude_recent_keyframes = 10;
  KeyframeVoter voter(options, Camera());
  // At keyframe 30's pose (among the newest 10) the candidate is the best old one, or none.
  const VoteResult result = voter.Vote(map, PoseAt(30 * kSpacingRad));
  EXPECT_EQ(result.votes_per_keyframe[30], 16 * 12);
  EXPECT_LE(result.keyframe_index, kNumKeyframes - 1 - 10);
  EXPECT_FALSE(result.success);  // keyframe 25 is far out of view
  // Looking at keyframe 25 (the newest old one) it wins.
  const VoteResult old = voter.Vote(map, PoseAt(25 * kSpacingRad));
  EXPECT_TRUE(old.success);
  EXPECT_EQ(old.keyframe_index, 25);
}

TEST(KeyframeVoting, YoungKeyframesAreNeverCandidates) {
  odometry::GlobalMap map = RoundRoomMap();
  for (auto& keyframe : map.mutable_keyframes()) keyframe.timestamp_ns = std::int64_t{1'000'000'000} * keyframe.keyframe_index;
  VoteOptions options;
  options.exclude_recent_keyframes = 0;
  options.min_votes = 1;
  options.min_vote_fraction = 0;
  options.min_age_s = 5.0;
  KeyframeVoter voter(options, Camera());
  // At keyframe 20's pose at t = 22 s the keyframes of the last 5 s (18..22) are out, and so is
  // 17, exactly 5 s old: eval's ground-truth loops need more than 5 s.
  const std::int64_t now_ns = std::int64_t{22'000'000'000};
  const VoteResult aged = voter.Vote(map, PoseAt(20 * kSpacingRad), now_ns);
  ASSERT_TRUE(aged.success) << aged.message;
  EXPECT_EQ(aged.keyframe_index, 16);  // the nearest old neighbour still sees part of the view
  // Without the current time there is no age test: keyframe 20 itself wins.
  EXPECT_EQ(voter.Vote(map, PoseAt(20 * kSpacingRad)).keyframe_index, 20);
}

TEST(KeyframeVoting, KeyframesLessThanMinPathBackAreNeverCandidates) {
  odometry::GlobalMap map = RoundRoomMap();
  VoteOptions options;
  options.exclude_recent_keyframes = 0;
  options.min_votes = 1;
  options.min_vote_fraction = 0;
  options.min_path_m = 2.5;
  // At the newest keyframe's pose: keyframes are 2 * 2 m * sin(5 deg) = 0.349 m apart along the
  // path, so 2.5 m back is 7.2 keyframes: 27 is the newest candidate, and 28-35 never win.
  const double step_m = 2 * kCameraRadiusM * std::sin(kSpacingRad / 2);
  const int newest_far = kNumKeyframes - 1 - static_cast<int>(std::ceil(2.5 / step_m));
  ASSERT_EQ(newest_far, 27);
  const VoteResult far = KeyframeVoter(options, Camera()).Vote(map, PoseAt(35 * kSpacingRad));
  ASSERT_TRUE(far.success) << far.message;
  EXPECT_EQ(far.newest_candidate, newest_far);
  // Keyframe 0, 10 deg on round the circle, is the start of the lap: a revisit, and it wins.
  EXPECT_EQ(far.keyframe_index, 0);
  options.min_path_m = 0;  // no path test: the newest keyframe itself wins
  EXPECT_EQ(KeyframeVoter(options, Camera()).Vote(map, PoseAt(35 * kSpacingRad)).keyframe_index, 35);
  options.min_path_m = 100;  // longer than the whole path: no candidate
  const VoteResult none = KeyframeVoter(options, Camera()).Vote(map, PoseAt(35 * kSpacingRad));
  EXPECT_FALSE(none.success);
  EXPECT_EQ(none.newest_candidate, -1);
}

TEST(KeyframeVoting, LandmarksSeenFromFarOffTheirFirstViewDoNotVote) {
  odometry::GlobalMap map = RoundRoomMap();
  // Keyframe 0 looks along +x at the wall near (8, 0, 0). A camera at (5, 0, -5) looking at the
  // same patch sees it about 59 deg off keyframe 0's direction.
  const Eigen::Vector3d centre(5, 0, -5);
  const Eigen::Vector3d z = (Eigen::Vector3d(8, 0, 0) - centre).normalized(), y(0, 1, 0);
  Eigen::Matrix3d rotation;
  rotation << y.cross(z), y, z;
  const geometry::Rigid3d oblique(rotation, centre);
  VoteOptions options;
  options.max_view_angle_deg = 0;  // the seed's rule: no angle test
  const int seed_votes = KeyframeVoter(options, Camera()).Vote(map, oblique).votes_per_keyframe[0];
  options.max_view_angle_deg = 45;
  const int angle_votes = KeyframeVoter(options, Camera()).Vote(map, oblique).votes_per_keyframe[0];
  EXPECT_GT(seed_votes, 20);
  EXPECT_LT(angle_votes, seed_votes / 4);
  options.max_view_angle_deg = 80;  // a generous bound keeps them
  EXPECT_EQ(KeyframeVoter(options, Camera()).Vote(map, oblique).votes_per_keyframe[0], seed_votes);
}

TEST(KeyframeVoting, LooksAwayGivesNoCandidate) {
  odometry::GlobalMap map = RoundRoomMap();
  KeyframeVoter voter(VoteOptions{}, Camera());
  // Facing inward from outside the wall: everything is behind the camera or off the image.
  geometry::Rigid3d outside = PoseAt(0.0, 20.0);
  outside.rotation = outside.rotation * Eigen::Quaterniond(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitY()));
  outside.translation = Eigen::Vector3d(0, -50, 0);  // and far above the room
  const VoteResult result = voter.Vote(map, outside);
  EXPECT_FALSE(result.success);
  EXPECT_FALSE(result.message.empty());
}

TEST(KeyframeVoting, IncrementalIndexMatchesAFreshOne) {
  odometry::GlobalMap full = RoundRoomMap();
  odometry::GlobalMap growing;
  KeyframeVoter incremental(VoteOptions{}, Camera());
  for (const auto& keyframe : full.keyframes()) {
    std::vector<odometry::Landmark> owned;
    for (const auto& l : full.landmarks()) {
      if (l.keyframe_index == keyframe.keyframe_index) owned.push_back(l);
    }
    growing.AddLandmarks(owned);
    growing.AddKeyframe(keyframe);
    incremental.Vote(growing, PoseAt(0.3));
  }
  KeyframeVoter fresh(VoteOptions{}, Camera());
  const VoteResult a = incremental.Vote(growing, PoseAt(1.0)), b = fresh.Vote(full, PoseAt(1.0));
  EXPECT_EQ(a.votes_per_keyframe, b.votes_per_keyframe);
  EXPECT_EQ(a.keyframe_index, b.keyframe_index);
}

// Voting needs a pose estimate good enough for the projections to land (seed 000 §IV). The
// recall (the winner is the revisited keyframe or a neighbour) as the pose error grows: yaw error
// alone, then a lateral position error alone. Printed for the closing note; asserted at the ends.
TEST(KeyframeVoting, RecallFallsWithPoseError) {
  odometry::GlobalMap map = RoundRoomMap();
  VoteOptions options;
  options.exclude_recent_keyframes = 0;
  options.min_path_m = 0;
  KeyframeVoter voter(options, Camera());
  constexpr int kTrials = 60;
  auto recall = [&](double yaw_deg, double lateral_m) {
    int correct = 0;
    for (int trial = 0; trial < kTrials; ++trial) {
      const int k = trial % kNumKeyframes;
      const geometry::Rigid3d truth = PoseAt(k * kSpacingRad);
      geometry::Rigid3d estimate = truth;
      const double yaw = yaw_deg * M_PI / 180 * (Noise(11, static_cast<std::uint64_t>(trial), 0) < 0 ? -1 : 1);
      estimate.rotation = truth.rotation * Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitY()));
      const double side = Noise(11, static_cast<std::uint64_t>(trial), 1) < 0 ? -1 : 1;
      estimate.translation += truth.rotation * Eigen::Vector3d(side * lateral_m, 0, 0);
      const VoteResult result = voter.Vote(map, estimate);
      const int d = std::abs(result.keyframe_index - k);
      if (result.success && std::min(d, kNumKeyframes - d) <= 1) ++correct;
    }
    return static_cast<double>(correct) / kTrials;
  };
  std::printf("voting recall vs yaw error (keyframe spacing %.0f deg, hfov 60 deg):\n", kSpacingRad * 180 / M_PI);
  std::vector<double> yaw_recall;
  for (double yaw : {0.0, 2.0, 5.0, 10.0, 15.0, 20.0, 30.0, 45.0}) {
    yaw_recall.push_back(recall(yaw, 0));
    std::printf("  yaw %5.1f deg: recall %.2f\n", yaw, yaw_recall.back());
  }
  std::printf("voting recall vs lateral position error (wall at 6 m):\n");
  std::vector<double> lateral_recall;
  for (double lateral : {0.0, 0.25, 0.5, 1.0, 1.5, 2.0, 3.0}) {
    lateral_recall.push_back(recall(0, lateral));
    std::printf("  lateral %4.2f m: recall %.2f\n", lateral, lateral_recall.back());
  }
  EXPECT_EQ(yaw_recall.front(), 1.0);
  EXPECT_EQ(yaw_recall[2], 1.0);        // 5 deg: half the spacing, still the right place
  EXPECT_LT(yaw_recall.back(), 0.5);    // 45 deg: the projections land on other keyframes
  EXPECT_EQ(lateral_recall.front(), 1.0);
  EXPECT_LT(lateral_recall.back(), 0.5);
}

TEST(VoteOptions, ReadsKnownKeysAndRejectsUnknownOnes) {
  const VoteOptions options = ReadVoteOptions(nlohmann::json{{"min_votes", 5}, {"exclude_recent_keyframes", 3}}, "c.json");
  EXPECT_EQ(options.min_votes, 5);
  EXPECT_EQ(options.exclude_recent_keyframes, 3);
  EXPECT_EQ(ReadVoteOptions(ToJson(options), "c.json").min_votes, 5);
  EXPECT_THROW(ReadVoteOptions(nlohmann::json{{"min_vote", 5}}, "c.json"), InputError);
  try {
    ReadVoteOptions(nlohmann::json{{"min_vote_fraction", 2.0}}, "c.json");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "c.json");
    EXPECT_EQ(e.place(), "loop.vote.min_vote_fraction");
  }
}

}  // namespace
}  // namespace loopbench::loop
