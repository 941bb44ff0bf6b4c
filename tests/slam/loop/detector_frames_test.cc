#include "slam/loop/detector_frames.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "slam/io/error.h"
#include "slam/loop/sequence_detector.h"
#include "tests/testing/paths.h"

namespace loopbench::loop {
namespace {

constexpr int kWidth = 64, kHeight = 48;

// A two-frame grey dataset at kWidth x kHeight whose pixels encode their position.
io::Dataset WriteDataset(const std::filesystem::path& folder) {
  io::DatasetInfo info;
  info.generator = {{"tool", "test"}};
  info.rig.camera = {.width_px = kWidth, .height_px = kHeight, .fx_px = 50, .fy_px = 40, .cx_px = 31.5, .cy_px = 23.5};
  info.rig.baseline_m = 0.12;
  info.frame_rate_hz = 10;
  info.num_frames = 2;
  io::StampedTrajectory groundtruth;
  io::DatasetWriter writer(folder, io::DatasetWriter::Mode::kNew, info.generator);
  for (int i = 0; i < 2; ++i) {
    cv::Mat left(kHeight, kWidth, CV_8UC1), right(kHeight, kWidth, CV_8UC1);
    for (int y = 0; y < kHeight; ++y) {
      for (int x = 0; x < kWidth; ++x) {
        left.at<uchar>(y, x) = static_cast<uchar>(2 * x + y + i);
        right.at<uchar>(y, x) = static_cast<uchar>(x + 2 * y);
      }
    }
    writer.WriteFrame(i, left, right, cv::Mat(kHeight, kWidth, CV_32FC1, cv::Scalar(2.0f)));
    io::StampedPose pose;
    pose.timestamp_ns = i * 100000000LL;
    groundtruth.push_back(pose);
  }
  writer.Finish(info, groundtruth);
  return io::Dataset::Open(folder);
}

TEST(ScaledRig, HalvesFocalLengthsAndMapsPixelCentres) {
  geometry::StereoRig rig;
  rig.camera = {640, 480, 492.76, 492.76, 319.5, 239.5};
  rig.baseline_m = 0.12;
  const geometry::StereoRig half = ScaledRig(rig, 320, 240);
  EXPECT_EQ(half.camera.width_px, 320);
  EXPECT_EQ(half.camera.height_px, 240);
  EXPECT_DOUBLE_EQ(half.camera.fx_px, 246.38);
  EXPECT_DOUBLE_EQ(half.camera.cx_px, 159.5);  // the image centre stays the centre
  EXPECT_DOUBLE_EQ(half.camera.cy_px, 119.5);
  EXPECT_EQ(half.baseline_m, 0.12);
  // The same ray: the full image's pixel (2k + 0.5) lies at pixel k of the half image.
  const Eigen::Vector3d ray = rig.camera.RayDirection(Eigen::Vector2d(100.5, 60.5));
  const Eigen::Vector3d same = half.camera.RayDirection(Eigen::Vector2d(50, 30));
  EXPECT_NEAR((ray - same).norm(), 0, 1e-12);
}

TEST(DetectorFrames, ScalesWideFramesAndTheirRigDown) {
  testing::ScratchDir dir;
  const io::Dataset dataset = WriteDataset(dir.path() / "data");
  const DetectorFrames frames(dataset, 32);
  EXPECT_EQ(frames.rig().camera.width_px, 32);
  EXPECT_EQ(frames.rig().camera.height_px, 24);
  EXPECT_DOUBLE_EQ(frames.rig().camera.fx_px, 25);
  const cv::Mat left = frames.Left(1), full = dataset.Left(1);
  ASSERT_EQ(left.size(), cv::Size(32, 24));
  // Area averaging by 2 x 2: each pixel is the mean of its block (the blocks' sums are even
  // here except where the rounding shows, so allow one grey level).
  for (int y = 0; y < 24; ++y) {
    for (int x = 0; x < 32; ++x) {
      const double mean = (full.at<uchar>(2 * y, 2 * x) + full.at<uchar>(2 * y, 2 * x + 1) + full.at<uchar>(2 * y + 1, 2 * x) +
                           full.at<uchar>(2 * y + 1, 2 * x + 1)) / 4.0;
      EXPECT_NEAR(left.at<uchar>(y, x), mean, 0.51) << x << "," << y;
    }
  }
  EXPECT_EQ(frames.Right(0).size(), cv::Size(32, 24));
}

TEST(DetectorFrames, LeavesFramesAtOrBelowTheWidthAlone) {
  testing::ScratchDir dir;
  const io::Dataset dataset = WriteDataset(dir.path() / "data");
  for (const int width : {0, 64, 320}) {
    const DetectorFrames frames(dataset, width);
    EXPECT_EQ(frames.rig().camera.fx_px, 50);
    EXPECT_EQ(cv::norm(frames.Left(0), dataset.Left(0), cv::NORM_INF), 0);
  }
}

TEST(SequenceDetectorOptions, ImageWidthAndMinimumTimeApartAreReadAndChecked) {
  EXPECT_EQ(ReadSequenceDetectorOptions({{"max_image_width_px", 0}}, "x").max_image_width_px, 0);
  EXPECT_EQ(ReadSequenceDetectorOptions({{"max_image_width_px", 640}}, "x").max_image_width_px, 640);
  EXPECT_THROW(ReadSequenceDetectorOptions({{"max_image_width_px", 8}}, "x"), InputError);
  EXPECT_EQ(ReadSequenceDetectorOptions({{"min_time_apart_s", 7.5}}, "x").min_time_apart_s, 7.5);
  EXPECT_THROW(ReadSequenceDetectorOptions({{"min_time_apart_s", -1}}, "x"), InputError);
}

}  // namespace
}  // namespace loopbench::loop
