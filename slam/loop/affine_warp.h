// Bilinear affine resampling, bit for bit what cv::warpAffine(src, dst, m, size,
// INTER_LINEAR | WARP_INVERSE_MAP, border) returns (OpenCV 4.x: coordinates in 1/32 px fixed
// point, weights from its 32 x 32 tables, the four taps summed in the same order). The corner
// matcher resamples one small patch per circle descriptor and per KLT region; on patches of
// 27 x 27 to 70 x 70 pixels cv::warpAffine's setup (tables, blocks, parallel loop, remap) cost more
// than its arithmetic. Eight pixels at a time with AVX2 where the machine has it (integer
// arithmetic, and for floats the same multiplications and additions without FMA, so the same
// bits). affine_warp_test checks the bits against cv::warpAffine.
#pragma once

#include <opencv2/core.hpp>

namespace loopbench::loop {

// src: not empty. m maps a destination pixel (x, y) to the source point m (x, y, 1)^T (OpenCV's
// WARP_INVERSE_MAP convention). dst: resized to `size`, of src's type.

// CV_32FC1, BORDER_REPLICATE (each tap clamped to the image).
void WarpAffineLinearReplicate(const cv::Mat& src, const cv::Matx23d& m, cv::Size size, cv::Mat* dst);

// CV_8UC1, BORDER_CONSTANT with value 0 (taps outside the image count as 0). dst: CV_8UC1.
void WarpAffineLinearZero(const cv::Mat& src, const cv::Matx23d& m, cv::Size size, cv::Mat* dst);

}  // namespace loopbench::loop
