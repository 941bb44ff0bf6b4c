#include "slam/loop/affine_warp.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <opencv2/imgproc.hpp>
#include <random>

namespace loopbench::loop {
namespace {

// Rows that differ in any bit between two CV_32FC1 images of the same size (0 = bitwise equal).
int CountDifferentBits(const cv::Mat& a, const cv::Mat& b) {
  int different = 0;
  for (int y = 0; y < a.rows; ++y) {
    different += std::memcmp(a.ptr<float>(y), b.ptr<float>(y), sizeof(float) * a.cols) != 0;
  }
  return different;
}

TEST(AffineWarp, SameBitsAsOpenCvOnRandomSimilarities) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> unit(0, 1);
  cv::Mat src(61, 83, CV_32FC1);
  cv::randu(src, 0, 255);
  for (int trial = 0; trial < 500; ++trial) {
    const double angle = 2 * M_PI * unit(rng), step = 0.3 + 3 * unit(rng);
    const double c = std::cos(angle) * step, s = std::sin(angle) * step;
    // Centres anywhere from well inside to past the border, so the replicated border is exercised.
    const double cx = -10 + 103 * unit(rng), cy = -10 + 81 * unit(rng);
    const int half = 5 + trial % 12;
    const cv::Matx23d m(c, -s, cx - (c * half - s * half), s, c, cy - (s * half + c * half));
    const cv::Size size(2 * half + 1, 2 * half + 1);
    cv::Mat expected, actual;
    cv::warpAffine(src, expected, m, size, cv::INTER_LINEAR | cv::WARP_INVERSE_MAP, cv::BORDER_REPLICATE);
    WarpAffineLinearReplicate(src, m, size, &actual);
    ASSERT_EQ(CountDifferentBits(expected, actual), 0) << "trial " << trial;
  }
}

TEST(AffineWarp, SameBitsAsOpenCvOnPixelAlignedShifts) {
  cv::Mat src(20, 30, CV_32FC1);
  cv::randu(src, -1, 1);
  // Exact half and whole pixel offsets: the rounding ties of the fixed-point coordinates.
  for (const double shift : {0.0, 0.5, -0.5, 1.0 / 64, 2.5, -3.5}) {
    const cv::Matx23d m(1, 0, shift, 0, 1, -shift);
    cv::Mat expected, actual;
    cv::warpAffine(src, expected, m, src.size(), cv::INTER_LINEAR | cv::WARP_INVERSE_MAP, cv::BORDER_REPLICATE);
    WarpAffineLinearReplicate(src, m, src.size(), &actual);
    EXPECT_EQ(CountDifferentBits(expected, actual), 0) << "shift " << shift;
  }
}

TEST(AffineWarp, SameBytesAsOpenCvForGreyImagesWithZeroBorder) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> unit(0, 1);
  cv::Mat src(57, 71, CV_8UC1);
  cv::randu(src, 0, 256);
  for (int trial = 0; trial < 500; ++trial) {
    const double angle = 2 * M_PI * unit(rng), scale = 0.4 + 2.5 * unit(rng);
    const double c = std::cos(angle) * scale, s = std::sin(angle) * scale;
    // Every fourth map is a pure translation by whole 1/32 steps: fraction (0, 0), OpenCV's
    // special table entry, and exact ties.
    const bool aligned = trial % 4 == 0;
    const cv::Matx23d m = aligned ? cv::Matx23d(1, 0, -20 + (trial % 97) / 32.0 * 8, 0, 1, -15 + (trial % 89) / 32.0 * 4)
                                  : cv::Matx23d(c, -s, -15 + 90 * unit(rng), s, c, -15 + 80 * unit(rng));
    const cv::Size size(10 + trial % 60, 12 + trial % 50);
    cv::Mat expected, actual;
    cv::warpAffine(src, expected, m, size, cv::INTER_LINEAR | cv::WARP_INVERSE_MAP, cv::BORDER_CONSTANT,
                   cv::Scalar(0));
    WarpAffineLinearZero(src, m, size, &actual);
    ASSERT_EQ(cv::countNonZero(expected != actual), 0) << "trial " << trial;
  }
}

}  // namespace
}  // namespace loopbench::loop
