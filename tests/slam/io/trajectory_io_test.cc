#include "slam/io/trajectory_io.h"

#include <cmath>
#include <fstream>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "slam/io/error.h"
#include "tests/testing/paths.h"

namespace loopbench::io {
namespace {

using ::testing::HasSubstr;

void WriteText(const std::filesystem::path& file, const std::string& text) {
  std::ofstream out(file, std::ios::binary);
  out << text;
}

// The InputError message of reading `file` with `read`, or "" when it did not throw.
template <typename Reader>
std::string ErrorOf(Reader read) {
  try {
    read();
  } catch (const InputError& error) {
    return error.what();
  }
  return "";
}

StampedTrajectory SampleTrajectory() {
  StampedTrajectory trajectory;
  const std::int64_t stamps_ns[] = {0, 99999819000, 100049819001, 1403715273262142976};
  for (int i = 0; i < 4; ++i) {
    StampedPose pose;
    pose.timestamp_ns = stamps_ns[i];
    pose.world_from_cam = geometry::Rigid3d(
        Eigen::Quaterniond(Eigen::AngleAxisd(0.3 * i + 0.1, Eigen::Vector3d(1, 2, 3 + i).normalized())),
        Eigen::Vector3d(0.1 * i, -1.0 / 3.0 + i, 1e-7 * i));
    trajectory.push_back(pose);
  }
  return trajectory;
}

void ExpectSameTrajectory(const StampedTrajectory& expected, const StampedTrajectory& actual, double tolerance) {
  ASSERT_EQ(expected.size(), actual.size());
  for (std::size_t i = 0; i < expected.size(); ++i) {
    EXPECT_EQ(expected[i].timestamp_ns, actual[i].timestamp_ns) << i;
    EXPECT_LE((expected[i].world_from_cam.translation - actual[i].world_from_cam.translation).norm(), tolerance) << i;
    EXPECT_LE(geometry::RotationAngleRad(expected[i].world_from_cam.rotation.inverse() * actual[i].world_from_cam.rotation),
              tolerance)
        << i;
  }
}

TEST(ParseSecondsToNs, IsExactForDecimalText) {
  EXPECT_EQ(ParseSecondsToNs("99.999819"), 99999819000);
  EXPECT_EQ(ParseSecondsToNs("1403715273.262142976"), 1403715273262142976);
  EXPECT_EQ(ParseSecondsToNs("1.403715278862139940e+09"), 1403715278862139940);
  EXPECT_EQ(ParseSecondsToNs("0"), 0);
  EXPECT_EQ(ParseSecondsToNs("-0.25"), -250000000);
  EXPECT_EQ(ParseSecondsToNs("+2."), 2000000000);
  EXPECT_EQ(ParseSecondsToNs(".5"), 500000000);
  EXPECT_EQ(ParseSecondsToNs("1.0000000004"), 1000000000);   // rounds to nearest ns
  EXPECT_EQ(ParseSecondsToNs("1.0000000005"), 1000000001);
  EXPECT_EQ(ParseSecondsToNs("5E-9"), 5);
  EXPECT_FALSE(ParseSecondsToNs("").has_value());
  EXPECT_FALSE(ParseSecondsToNs("nan").has_value());
  EXPECT_FALSE(ParseSecondsToNs("inf").has_value());
  EXPECT_FALSE(ParseSecondsToNs("1.2.3").has_value());
  EXPECT_FALSE(ParseSecondsToNs("1e").has_value());
  EXPECT_FALSE(ParseSecondsToNs("1e10").has_value());  // 1e19 ns overflows int64
}

TEST(FormatNsAsSeconds, PrintsNineDecimals) {
  EXPECT_EQ(FormatNsAsSeconds(99999819000), "99.999819000");
  EXPECT_EQ(FormatNsAsSeconds(0), "0.000000000");
  EXPECT_EQ(FormatNsAsSeconds(-250000000), "-0.250000000");
  EXPECT_EQ(FormatNsAsSeconds(1403715273262142976), "1403715273.262142976");
}

TEST(TumTrajectory, RoundTripsExactly) {
  testing::ScratchDir dir;
  const StampedTrajectory trajectory = SampleTrajectory();
  const auto file = dir.path() / "traj.txt";
  WriteTumTrajectory(file, trajectory, "written by a test\nsecond line");
  const StampedTrajectory read = ReadTumTrajectory(file);
  ExpectSameTrajectory(trajectory, read, 1e-9);
  // Shortest round-trip printing: the translation comes back bit for bit.
  for (std::size_t i = 0; i < read.size(); ++i) {
    EXPECT_EQ(read[i].world_from_cam.translation, trajectory[i].world_from_cam.translation);
  }
  // Nothing but the file itself is left behind (the temporary was renamed).
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir.path()), std::filesystem::directory_iterator()), 1);
}

// A single pose's 7 TUM values (loops.json's match_from_query) and back; an unnormalised
// quaternion is normalised, its order is x y z w.
TEST(TumPoseValues, RoundTripAndOrder) {
  const geometry::Rigid3d pose(Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, -2, 0.5).normalized())),
                               Eigen::Vector3d(1.5, -0.25, 3));
  const std::array<double, 7> values = TumPoseValues(pose);
  EXPECT_EQ(values[0], 1.5);
  EXPECT_EQ(values[6], pose.rotation.w());
  EXPECT_EQ(values[3], pose.rotation.x());
  const geometry::Rigid3d back = PoseFromTumValues(values);
  EXPECT_LT((back.translation - pose.translation).norm(), 1e-15);
  EXPECT_LT(geometry::RotationAngleRad(back.rotation.conjugate() * pose.rotation), 1e-12);
  const geometry::Rigid3d scaled = PoseFromTumValues({0, 0, 0, 0, 0, 2 * std::sin(0.25), 2 * std::cos(0.25)});
  EXPECT_NEAR(geometry::RotationAngleRad(scaled.rotation), 0.5, 1e-12);  // 0.5 rad about z
  EXPECT_NEAR(scaled.rotation.norm(), 1.0, 1e-15);
}

TEST(TumTrajectory, SkipsCommentsAndBlankLines) {
  testing::ScratchDir dir;
  const auto file = dir.path() / "traj.txt";
  WriteText(file, "# header\n\n  1.5 1 2 3 0 0 0 2\r\n   # indented comment\n2.5 1 2 3 0 0 1 0\n");
  const StampedTrajectory read = ReadTumTrajectory(file);
  ASSERT_EQ(read.size(), 2u);
  EXPECT_EQ(read[0].timestamp_ns, 1500000000);
  EXPECT_DOUBLE_EQ(read[0].world_from_cam.rotation.w(), 1.0);  // normalised
  EXPECT_EQ(read[0].world_from_cam.translation, Eigen::Vector3d(1, 2, 3));
  EXPECT_DOUBLE_EQ(read[1].world_from_cam.rotation.z(), 1.0);
}

TEST(TumTrajectory, ErrorsNameTheLine) {
  testing::ScratchDir dir;
  const auto file = dir.path() / "bad.txt";
  const std::string good = "# c\n1.0 0 0 0 0 0 0 1\n";
  const std::pair<std::string, std::string> cases[] = {
      {good + "2.0 0 0 0 0 0 1\n", "found 7 columns"},
      {good + "2.0 0 0 x 0 0 0 1\n", "is not a number"},
      {good + "2.0 0 0 nan 0 0 0 1\n", "not finite"},
      {good + "2.0 0 0 0 0 0 0 inf\n", "not finite"},
      {good + "2.0 0 0 0 0 0 0 1e-9\n", "norm < 1e-6"},
      {good + "1.0 0 0 0 0 0 0 1\n", "not after the previous"},
      {good + "0.5 0 0 0 0 0 0 1\n", "not after the previous"},
      {good + "abc 0 0 0 0 0 0 1\n", "timestamp 'abc'"},
  };
  for (const auto& [text, problem] : cases) {
    WriteText(file, text);
    const std::string message = ErrorOf([&] { ReadTumTrajectory(file); });
    EXPECT_THAT(message, HasSubstr(file.string())) << text;
    EXPECT_THAT(message, HasSubstr("line 3")) << text;
    EXPECT_THAT(message, HasSubstr(problem)) << text;
    EXPECT_THAT(message, HasSubstr("timestamp_s tx ty tz qx qy qz qw")) << text;
  }
  WriteText(file, "# only a comment\n\n");
  EXPECT_THAT(ErrorOf([&] { ReadTumTrajectory(file); }), HasSubstr("no poses"));
  EXPECT_THAT(ErrorOf([&] { ReadTumTrajectory(dir.path() / "missing.txt"); }), HasSubstr("missing.txt"));
}

TEST(KittiTrajectory, RoundTripsWithTimesFile) {
  testing::ScratchDir dir;
  const StampedTrajectory trajectory = SampleTrajectory();
  std::vector<std::int64_t> times;
  for (const StampedPose& pose : trajectory) times.push_back(pose.timestamp_ns);
  WriteKittiTrajectory(dir.path() / "poses.txt", trajectory);
  WriteTimesFile(dir.path() / "times.txt", times);
  EXPECT_EQ(ReadTimesFile(dir.path() / "times.txt"), times);
  ExpectSameTrajectory(trajectory, ReadKittiTrajectory(dir.path() / "poses.txt", dir.path() / "times.txt"), 1e-9);
}

TEST(KittiTrajectory, WithoutTimesUsesTheIndexInSeconds) {
  testing::ScratchDir dir;
  WriteKittiTrajectory(dir.path() / "poses.txt", SampleTrajectory());
  const StampedTrajectory read = ReadKittiTrajectory(dir.path() / "poses.txt");
  ASSERT_EQ(read.size(), 4u);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(read[i].timestamp_ns, i * 1000000000LL);
}

TEST(KittiTrajectory, ErrorsNameTheLine) {
  testing::ScratchDir dir;
  const auto file = dir.path() / "poses.txt";
  const std::string good = "1 0 0 0 0 1 0 0 0 0 1 0\n";
  WriteText(file, good + "1 0 0 0 0 1 0 0 0 0 1\n");
  std::string message = ErrorOf([&] { ReadKittiTrajectory(file); });
  EXPECT_THAT(message, HasSubstr("line 2"));
  EXPECT_THAT(message, HasSubstr("found 11 columns"));
  EXPECT_THAT(message, HasSubstr("12 values"));
  WriteText(file, good + "1 0 0 0 0 1 0 0 0 0 1 -nan\n");
  EXPECT_THAT(ErrorOf([&] { ReadKittiTrajectory(file); }), HasSubstr("line 2"));
  WriteText(file, "");
  EXPECT_THAT(ErrorOf([&] { ReadKittiTrajectory(file); }), HasSubstr("no poses"));

  WriteText(file, good + good);
  const auto times = dir.path() / "times.txt";
  WriteText(times, "0.0\n0.1\n0.2\n");
  message = ErrorOf([&] { ReadKittiTrajectory(file, times); });
  EXPECT_THAT(message, HasSubstr("3 timestamps for 2 poses"));
  WriteText(times, "0.0\n0.0\n");
  message = ErrorOf([&] { ReadKittiTrajectory(file, times); });
  EXPECT_THAT(message, HasSubstr("times.txt: line 2"));
  EXPECT_THAT(message, HasSubstr("strictly increasing"));
  WriteText(times, "0.0 1\n");
  EXPECT_THAT(ErrorOf([&] { ReadTimesFile(times); }), HasSubstr("line 1"));
}

TEST(EurocGroundTruth, ParsesWFirstQuaternionsAndIgnoresExtraColumns) {
  testing::ScratchDir dir;
  const auto file = dir.path() / "data.csv";
  WriteText(file,
            "#timestamp [ns], p_RS_R_x [m], p_RS_R_y [m], p_RS_R_z [m], q_RS_w [], q_RS_x [], q_RS_y [], q_RS_z [], "
            "v_RS_R_x [m s^-1]\n"
            "1403715273262142976,0.878612,2.142470,0.947262,0.060514,-0.828459,-0.058956,-0.553641,0.01\n"
            "1403715273267142912, 0.5, 0.25, -1, 0, 0, 0, 2, 0.0, 0.0\n");
  const StampedTrajectory read = ReadEurocGroundTruth(file);
  ASSERT_EQ(read.size(), 2u);
  EXPECT_EQ(read[0].timestamp_ns, 1403715273262142976);
  EXPECT_EQ(read[1].timestamp_ns, 1403715273267142912);
  EXPECT_EQ(read[0].world_from_cam.translation, Eigen::Vector3d(0.878612, 2.142470, 0.947262));
  const Eigen::Quaterniond expected = Eigen::Quaterniond(0.060514, -0.828459, -0.058956, -0.553641).normalized();
  EXPECT_NEAR(read[0].world_from_cam.rotation.angularDistance(expected), 0, 1e-12);
  EXPECT_DOUBLE_EQ(read[1].world_from_cam.rotation.z(), 1.0);

  WriteText(file, "#timestamp\n1403715273262142976,0.8,2.1,0.9,1,0,0\n");
  const std::string message = ErrorOf([&] { ReadEurocGroundTruth(file); });
  EXPECT_THAT(message, HasSubstr("line 2"));
  EXPECT_THAT(message, HasSubstr("EuRoC"));
  WriteText(file, "1.5,0.8,2.1,0.9,1,0,0,0\n");
  EXPECT_THAT(ErrorOf([&] { ReadEurocGroundTruth(file); }), HasSubstr("integer number of nanoseconds"));
}

TEST(TrajectoryIo, ReadsTheSharedEvalReference) {
  const auto folder = testing::SourceDir().parent_path() / "shared" / "checks" / "eval_reference";
  if (!std::filesystem::exists(folder / "gt.tum") || !std::filesystem::exists(folder / "gt.kitti")) {
    GTEST_SKIP() << "no " << folder;
  }
  const StampedTrajectory tum = ReadTumTrajectory(folder / "gt.tum");
  const StampedTrajectory kitti = ReadKittiTrajectory(folder / "gt.kitti");
  EXPECT_GT(tum.size(), 0u);
  EXPECT_GT(kitti.size(), 0u);
  EXPECT_EQ(tum.front().timestamp_ns, 99000000000);
}

}  // namespace
}  // namespace loopbench::io
