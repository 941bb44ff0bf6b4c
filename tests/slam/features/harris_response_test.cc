#include "slam/features/harris_response.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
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

// The exact integer response, straight from the definition: cv::Sobel's gradients, their
// products summed over the block (rows and columns reflected as BORDER_REFLECT_101), the response
// in double from the exact sums. Every block size and image size must give these bits.
cv::Mat ReferenceResponse(const cv::Mat& image, int block, double k) {
  cv::Mat dx, dy;
  cv::Sobel(image, dx, CV_16S, 1, 0, 3, 1, 0, cv::BORDER_REFLECT_101);
  cv::Sobel(image, dy, CV_16S, 0, 1, 3, 1, 0, cv::BORDER_REFLECT_101);
  auto reflect = [](int i, int n) { return i < 0 ? -i : i >= n ? 2 * n - 2 - i : i; };
  const double scale = 1.0 / (4.0 * block * 255.0);
  const double scale4 = scale * scale * scale * scale;
  cv::Mat response(image.size(), CV_32FC1);
  for (int y = 0; y < image.rows; ++y) {
    for (int x = 0; x < image.cols; ++x) {
      std::int64_t a = 0, b = 0, c = 0;
      for (int j = 0; j < block; ++j) {
        for (int i = 0; i < block; ++i) {
          const int yy = reflect(y - block / 2 + j, image.rows), xx = reflect(x - block / 2 + i, image.cols);
          const std::int64_t u = dx.at<std::int16_t>(yy, xx), v = dy.at<std::int16_t>(yy, xx);
          a += u * u;
          b += u * v;
          c += v * v;
        }
      }
      const double sa = static_cast<double>(a), sb = static_cast<double>(b), sc = static_cast<double>(c);
      const double trace = sa + sc;
      response.at<float>(y, x) = static_cast<float>((sa * sc - sb * sb - k * trace * trace) * scale4);
    }
  }
  return response;
}

TEST(HarrisResponse, IsBitExactlyTheIntegerResponse) {
  for (const int block : {2, 3, 4, 5}) {
    for (const cv::Size size : {cv::Size(320, 240), cv::Size(37, 23), cv::Size(2, 2), cv::Size(3, 7), cv::Size(9, 4)}) {
      if (block / 2 >= size.width || block / 2 >= size.height) continue;
      const cv::Mat image = TestImage(std::max(size.width, 4), std::max(size.height, 4), static_cast<unsigned>(block + size.area()))(
          cv::Rect(0, 0, size.width, size.height)).clone();
      cv::Mat actual;
      ComputeHarrisResponse(image, block, 0.04, &actual);
      const cv::Mat expected = ReferenceResponse(image, block, 0.04);
      int different = 0;
      for (int y = 0; y < image.rows; ++y) {
        different += std::memcmp(actual.ptr<float>(y), expected.ptr<float>(y), sizeof(float) * image.cols) != 0;
      }
      EXPECT_EQ(different, 0) << "block " << block << " size " << size;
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
