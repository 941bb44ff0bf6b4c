#include "slam/features/harris_response.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>
#include <random>

namespace loopbench::features {
namespace {

// A textured image: smoothed noise plus a few rectangles, so that corners, edges and flat areas
// all occur, up to the borders.
cv::Mat TestImage(int width, int height, unsigned seed) {
  cv::Mat noise(height, width, CV_8UC1);
  cv::RNG rng(seed);
  rng.fill(noise, cv::RNG::UNIFORM, 0, 256);
  cv::Mat image;
  cv::GaussianBlur(noise, image, cv::Size(5, 5), 1.2);
  for (int k = 0; k < 6; ++k) {
    const int x = rng.uniform(0, width - 4), y = rng.uniform(0, height - 4);
    cv::rectangle(image, cv::Rect(x, y, rng.uniform(3, width / 2), rng.uniform(3, height / 2)),
                  cv::Scalar(rng.uniform(0, 256)), cv::FILLED);
  }
  return image;
}

// OpenCV's float chain against the exact integer one: the same response up to float rounding
// (relative to the image's largest response), at every pixel including the borders, for odd and
// even block sizes.
TEST(HarrisResponse, MatchesOpenCvCornerHarrisEverywhere) {
  for (const int block : {2, 3, 4, 5, 7}) {
    for (const cv::Size size : {cv::Size(320, 240), cv::Size(37, 23)}) {
      const cv::Mat image = TestImage(size.width, size.height, static_cast<unsigned>(block * 100 + size.width));
      cv::Mat expected, actual;
      cv::cornerHarris(image, expected, block, 3, 0.04, cv::BORDER_REFLECT_101);
      ComputeHarrisResponse(image, block, 0.04, &actual);
      ASSERT_EQ(actual.type(), CV_32FC1);
      ASSERT_EQ(actual.size(), image.size());
      double max_abs = 0;
      cv::minMaxLoc(cv::abs(expected), nullptr, &max_abs);
      ASSERT_GT(max_abs, 0);
      double worst = 0;
      cv::Point worst_at;
      for (int y = 0; y < image.rows; ++y) {
        for (int x = 0; x < image.cols; ++x) {
          const double d = std::abs(actual.at<float>(y, x) - expected.at<float>(y, x));
          if (d > worst) {
            worst = d;
            worst_at = {x, y};
          }
        }
      }
      EXPECT_LT(worst, 1e-5 * max_abs) << "block " << block << " size " << size << " at " << worst_at;
    }
  }
}

TEST(HarrisResponse, IsZeroOnAFlatImageAndPeaksAtASquaresCorner) {
  const cv::Mat flat(40, 50, CV_8UC1, cv::Scalar(77));
  cv::Mat response;
  ComputeHarrisResponse(flat, 3, 0.04, &response);
  EXPECT_EQ(cv::countNonZero(response), 0);
  cv::Mat square(60, 60, CV_8UC1, cv::Scalar(20));
  cv::rectangle(square, cv::Rect(20, 20, 20, 20), cv::Scalar(200), cv::FILLED);
  ComputeHarrisResponse(square, 3, 0.04, &response);
  cv::Point peak;
  cv::minMaxLoc(response, nullptr, nullptr, nullptr, &peak);
  EXPECT_TRUE((std::abs(peak.x - 20) <= 1 || std::abs(peak.x - 39) <= 1) &&
              (std::abs(peak.y - 20) <= 1 || std::abs(peak.y - 39) <= 1))
      << peak;
}

}  // namespace
}  // namespace loopbench::features
