#include "slam/features/stereo_matcher.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "slam/features/harris.h"
#include "slam/io/error.h"
#include "tests/slam/features/stereo_texture.h"
#include "tests/testing/middlebury.h"
#include "tests/testing/paths.h"

namespace loopbench::features {
namespace {

struct Shifted {
  cv::Mat left, right;
  std::vector<cv::Point2f> corners;
};

Shifted MakeShifted(double disparity_px) {
  const auto waves = testing::TextureWaves(11);
  Shifted s;
  // left(x) = texture(x) and right(x) = texture(x + d), so right(x - d) = left(x).
  s.left = testing::RenderTexture(waves, 320, 240, 0);
  s.right = testing::RenderTexture(waves, 320, 240, disparity_px);
  HarrisOptions harris;
  harris.max_corners = 150;
  harris.border_px = 12;
  s.corners = DetectHarrisCorners(s.left, harris);
  // Keep corners whose match stays inside the right image.
  std::erase_if(s.corners, [&](const cv::Point2f& c) { return c.x - disparity_px < 14; });
  return s;
}

void ExpectRecovers(const std::string& method, double disparity_px, double tolerance_px, double min_valid_fraction) {
  const Shifted s = MakeShifted(disparity_px);
  StereoMatchOptions options;
  options.method = method;
  const auto matches = MatchStereo(s.left, s.right, s.corners, options);
  ASSERT_EQ(matches.size(), s.corners.size());
  int valid = 0;
  double worst = 0;
  for (size_t i = 0; i < matches.size(); ++i) {
    EXPECT_EQ(matches[i].left_px, s.corners[i]);
    if (!matches[i].valid) continue;
    ++valid;
    worst = std::max(worst, std::abs(matches[i].disparity_px - disparity_px));
  }
  EXPECT_GE(valid, min_valid_fraction * static_cast<double>(matches.size())) << method;
  EXPECT_LE(worst, tolerance_px) << method << " d=" << disparity_px;
}

TEST(KltStereo, RecoversKnownSubpixelDisparity) {
  for (double d : {0.4, 3.25, 7.3, 12.6}) ExpectRecovers("klt1d", d, 0.05, 0.9);
  // Far from d_min the coarse levels must carry the start into the basin; the short wavelengths
  // of this texture alias there, so fewer corners converge, but those accepted are exact.
  ExpectRecovers("klt1d", 23.8, 0.05, 0.6);
}

TEST(KltStereo, PredictionStartedMatchUsesFewLevels) {
  // A tracked landmark's predicted disparity starts the 1-D KLT within a pixel: one level and
  // the left-right check from the same start recover the sub-pixel disparity.
  const double d = 17.35;
  const Shifted s = MakeShifted(d);
  StereoMatchOptions options;
  const auto left = BuildFloatPyramid(s.left, 1), right = BuildFloatPyramid(s.right, 1);
  int valid = 0;
  for (const auto& corner : s.corners) {
    const StereoMatch m = Klt1dMatchChecked(left, right, corner, d + 0.8, 1, options);
    if (!m.valid) continue;
    ++valid;
    EXPECT_NEAR(m.disparity_px, d, 0.05);
  }
  EXPECT_GE(valid, static_cast<int>(0.9 * static_cast<double>(s.corners.size())));
}

TEST(KltStereo, ReusedPyramidEqualsAFreshOne) {
  const Shifted small = MakeShifted(2), other = MakeShifted(5);
  std::vector<cv::Mat> reused;
  BuildFloatPyramid(other.right, 3, &reused);
  BuildFloatPyramid(small.left, 3, &reused);
  const auto fresh = BuildFloatPyramid(small.left, 3);
  ASSERT_EQ(reused.size(), fresh.size());
  for (size_t i = 0; i < fresh.size(); ++i) EXPECT_EQ(cv::norm(reused[i], fresh[i], cv::NORM_INF), 0.0) << i;
}

TEST(KltStereo, BaselinesRecoverKnownDisparity) {
  ExpectRecovers("klt2d", 7.3, 0.1, 0.9);
  ExpectRecovers("ncc", 7.3, 0.35, 0.9);
}

TEST(KltStereo, StartsFromMinimumDisparity) {
  // A far larger disparity than the pyramid can reach from 0 is found when d_min is close.
  const Shifted s = MakeShifted(61.4);
  StereoMatchOptions options;
  options.min_disparity_px = 58;
  int valid = 0;
  for (const auto& m : MatchStereo(s.left, s.right, s.corners, options)) {
    if (!m.valid) continue;
    ++valid;
    EXPECT_NEAR(m.disparity_px, 61.4, 0.05);
  }
  EXPECT_GT(valid, 50);
}

TEST(KltStereo, RejectsFlatAndHorizontalEdgeAndBorder) {
  cv::Mat left(100, 100, CV_8UC1, cv::Scalar(90));
  left.rowRange(50, 100).setTo(200);  // a horizontal edge: no horizontal gradient
  StereoMatchOptions options;
  const auto matches = MatchStereo(left, left, {{40, 20}, {40, 50}, {2, 50}}, options);
  EXPECT_EQ(matches[0].reject, StereoReject::kLowGradient);
  EXPECT_EQ(matches[1].reject, StereoReject::kLowGradient);
  EXPECT_EQ(matches[2].reject, StereoReject::kOutsideImage);
  for (const auto& m : matches) EXPECT_FALSE(m.valid);
}

TEST(KltStereo, LeftRightCheckRejectsOccludedPoints) {
  // The right image shows a different texture: nothing should survive as a valid match with a
  // small residual and a consistent back-match.
  const auto a = testing::RenderTexture(testing::TextureWaves(1), 200, 150, 0);
  const auto b = testing::RenderTexture(testing::TextureWaves(2), 200, 150, 0);
  HarrisOptions harris;
  const auto corners = DetectHarrisCorners(a, harris);
  int valid = 0;
  for (const auto& m : MatchStereo(a, b, corners, StereoMatchOptions{})) valid += m.valid;
  EXPECT_LT(valid, static_cast<int>(corners.size()) / 10);
}

TEST(KltStereo, OptionsRoundTripAndRejectBadValues) {
  StereoMatchOptions options;
  options.method = "ncc";
  options.half_window_px = 4;
  EXPECT_EQ(ToJson(ReadStereoMatchOptions(ToJson(options), "t.json")), ToJson(options));
  EXPECT_THROW(ReadStereoMatchOptions(nlohmann::json{{"method", "sgm"}}, "t.json"), InputError);
  EXPECT_THROW(ReadStereoMatchOptions(nlohmann::json{{"window", 3}}, "t.json"), InputError);
}

// Middlebury 2001-2003 pairs (../shared/data): bad-2 = fraction of matched Harris corners whose
// disparity is more than 2 px from the ground truth (unknown ground truth excluded).
TEST(KltStereo, MiddleburyBad2) {
  const auto root = testing::SharedDataDir() / "middlebury-2001-2003";
  if (!std::filesystem::exists(root)) GTEST_SKIP() << "no Middlebury data at " << root;
  for (const char* method : {"klt1d", "klt2d", "ncc"}) {
    int total_bad = 0, total_matched = 0, total_corners = 0;
    for (const testing::MiddleburyPair& pair : testing::Middlebury2001To2003()) {
      const auto folder = testing::SharedDataDir() / pair.folder;
      const cv::Mat left = cv::imread((folder / pair.left).string(), cv::IMREAD_GRAYSCALE);
      const cv::Mat right = cv::imread((folder / pair.right).string(), cv::IMREAD_GRAYSCALE);
      const cv::Mat truth_px = testing::ReadMiddleburyDisparityPx(pair);
      ASSERT_FALSE(left.empty() || right.empty() || truth_px.empty()) << folder;
      StereoMatchOptions options;
      options.method = method;
      options.max_disparity_px = 80;
      const auto corners = DetectHarrisCorners(left, HarrisOptions{});
      int bad = 0, matched = 0;
      for (const auto& m : MatchStereo(left, right, corners, options)) {
        const float truth = truth_px.at<float>(static_cast<int>(m.left_px.y), static_cast<int>(m.left_px.x));
        if (!m.valid || std::isnan(truth)) continue;
        ++matched;
        bad += std::abs(m.disparity_px - truth) > 2.0;
      }
      std::printf("middlebury %-30s %-6s corners %4zu matched %4d bad-2 %.3f\n", pair.folder.c_str(), method, corners.size(),
                  matched, matched ? static_cast<double>(bad) / matched : 1.0);
      total_bad += bad;
      total_matched += matched;
      total_corners += static_cast<int>(corners.size());
    }
    const double bad2 = static_cast<double>(total_bad) / std::max(1, total_matched);
    std::printf("middlebury all      %-6s corners %4d matched %4d bad-2 %.3f\n", method, total_corners, total_matched,
                bad2);
    if (std::string(method) == "klt1d") {
      EXPECT_LE(bad2, 0.15);
      EXPECT_GE(total_matched, total_corners / 3);
    }
  }
}

}  // namespace
}  // namespace loopbench::features
