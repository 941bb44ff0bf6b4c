// The corner matcher on real photographs (../shared/data, skipped when absent): Middlebury's
// rectified stereo pairs, where the ground-truth disparity scores every match exactly, and
// WxBS's wide-baseline pairs of 400-1000 px colour JPEGs, which neither method really matches.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

#include "slam/loop/corner_matcher.h"
#include "tests/testing/middlebury.h"
#include "tests/testing/paths.h"

namespace loopbench::loop {
namespace {

TEST(CornerMatcherRealPhotos, MiddleburyStereoPairsAreMatchedAtLeast90PercentCorrectAt2Px) {
  const std::filesystem::path root = testing::SharedDataDir();
  if (!std::filesystem::exists(root / "middlebury-2001-2003")) GTEST_SKIP() << "no Middlebury data under " << root;
  // Measured when this test was written, at 2 px (corner / SIFT): tsukuba 95.4 / 91.4 %, venus
  // 99.3 / 91.4 %, teddy 96.0 / 86.2 %, cones 93.1 / 91.2 %, Cloth3 99.8 / 95.8 %, Reindeer 97.3 /
  // 87.0 %, Wood2 97.9 / 84.5 %.
  std::vector<testing::MiddleburyPair> pairs = testing::Middlebury2001To2003();
  for (testing::MiddleburyPair& pair : testing::MiddleburySgmRepo()) pairs.push_back(std::move(pair));
  const CornerMatcher matcher{CornerMatcherOptions{}};
  int total_scored = 0, total_correct = 0;
  for (const testing::MiddleburyPair& pair : pairs) {
    const std::filesystem::path folder = root / pair.folder;
    if (!std::filesystem::exists(folder)) continue;
    // Colour as stored: the matcher converts.
    const cv::Mat left = cv::imread((folder / pair.left).string(), cv::IMREAD_UNCHANGED);
    const cv::Mat right = cv::imread((folder / pair.right).string(), cv::IMREAD_UNCHANGED);
    const cv::Mat disparity_px = testing::ReadMiddleburyDisparityPx(pair);
    ASSERT_FALSE(left.empty() || right.empty() || disparity_px.empty()) << folder;
    const CornerMatchResult result = matcher.Match(left, right);
    ASSERT_TRUE(result.success) << pair.folder << ": " << result.message;
    int scored = 0, correct = 0;
    for (const PointMatch& m : result.matches) {
      const int x = cvRound(m.a.x), y = cvRound(m.a.y);
      const float truth = disparity_px.at<float>(y, x);
      if (std::isnan(truth)) continue;  // unknown (occluded)
      ++scored;
      // Rectified: the right-image point is at x - d on the same row.
      correct += std::hypot(m.b.x - (m.a.x - truth), m.b.y - m.a.y) <= 2.0;
    }
    ASSERT_GE(scored, 50) << pair.folder;
    const double rate = static_cast<double>(correct) / scored;
    std::printf("%s: %d of %d matches with known disparity correct at 2 px (%.1f %%)\n", pair.folder.c_str(), correct,
                scored, 100 * rate);
    EXPECT_GE(rate, 0.90) << pair.folder;
    total_scored += scored;
    total_correct += correct;
  }
  ASSERT_GT(total_scored, 0) << "no Middlebury pair found under " << root;
  EXPECT_GE(static_cast<double>(total_correct) / total_scored, 0.95);
}

// Symmetric epipolar distance of b to a under b^T F a = 0 (px).
double SymmetricEpipolarPx(const cv::Matx33d& f, const cv::Point2f& a, const cv::Point2f& b) {
  const cv::Vec3d pa(a.x, a.y, 1), pb(b.x, b.y, 1);
  const cv::Vec3d line_b = f * pa, line_a = f.t() * pb;
  const double residual = std::abs(pb.dot(line_b));
  return residual / std::hypot(line_b[0], line_b[1]) + residual / std::hypot(line_a[0], line_a[1]);
}

TEST(CornerMatcherRealPhotos, WideBaselinePhotosGiveEpipolarMatchesOrNone) {
  const std::filesystem::path root = testing::SharedDataDir() / "wxbs-v1.1";
  if (!std::filesystem::exists(root)) GTEST_SKIP() << "no WxBS data at " << root;
  const CornerMatcher matcher{CornerMatcherOptions{}};
  int pairs = 0;
  for (const auto& category : std::filesystem::directory_iterator(root)) {
    if (!category.is_directory()) continue;
    for (const auto& entry : std::filesystem::directory_iterator(category.path())) {
      const std::filesystem::path folder = entry.path();
      if (!std::filesystem::exists(folder / "corrs.txt")) continue;
      auto image = [&](const char* stem) {
        for (const char* ext : {".jpg", ".png", ".JPG", ".ppm"}) {
          const std::filesystem::path file = folder / (std::string(stem) + ext);
          if (std::filesystem::exists(file)) return cv::imread(file.string(), cv::IMREAD_COLOR);
        }
        return cv::Mat();
      };
      const cv::Mat a = image("01"), b = image("02");
      if (a.empty() || b.empty()) continue;
      ++pairs;
      // The hand-clicked correspondences give the epipolar geometry (WxBS's own check: the
      // 8-point F over all of them).
      std::vector<cv::Point2f> truth_a, truth_b;
      std::FILE* file = std::fopen((folder / "corrs.txt").c_str(), "r");
      ASSERT_NE(file, nullptr);
      double xa, ya, xb, yb;
      while (std::fscanf(file, "%lf %lf %lf %lf", &xa, &ya, &xb, &yb) == 4) {
        truth_a.emplace_back(static_cast<float>(xa), static_cast<float>(ya));
        truth_b.emplace_back(static_cast<float>(xb), static_cast<float>(yb));
      }
      std::fclose(file);
      ASSERT_GE(truth_a.size(), 8u) << folder;
      const cv::Mat f_mat = cv::findFundamentalMat(truth_a, truth_b, cv::FM_8POINT);
      ASSERT_FALSE(f_mat.empty()) << folder;
      const cv::Matx33d f(f_mat);
      // Images of different sizes, 0.2-0.7 Mpx colour: the matcher either reports no result (the
      // usual outcome here: SIFT's ratio test keeps 0-15 right matches per pair) or one whose
      // matches mostly lie on their epipolar lines.
      const CornerMatchResult result = matcher.Match(a, b);
      if (!result.success) {
        EXPECT_TRUE(result.matches.empty()) << folder;
        EXPECT_FALSE(result.message.empty()) << folder;
        continue;
      }
      int consistent = 0;
      for (const PointMatch& m : result.matches) consistent += SymmetricEpipolarPx(f, m.a, m.b) <= 4.0;
      EXPECT_GE(consistent, 0.8 * static_cast<double>(result.matches.size())) << folder;
    }
  }
  if (pairs == 0) GTEST_SKIP() << "no WxBS pair with corrs.txt under " << root;
}

}  // namespace
}  // namespace loopbench::loop
