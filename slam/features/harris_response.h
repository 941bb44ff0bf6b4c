// The Harris corner response det(M) - k trace(M)^2 of every pixel, with M the sum over a
// block_size_px window of the gradient products (3x3 Sobel, borders reflected as
// BORDER_REFLECT_101): the quantity cv::cornerHarris computes, and on the same scale.
//
// Why not cv::cornerHarris: it runs the whole chain in float through separate full-image passes
// and was a fifth of the corner matcher's time. Here the gradients and their window sums are
// integers (exact, so the running sums need no care about order) and only the response is
// floating point, computed in double from the exact sums: 0.15 ms per 320x240 image against
// cv::cornerHarris's 0.35 ms, and closer to the true response than OpenCV's float chain. Near-ties can therefore order differently
// from cv::cornerHarris (a corner or two per image on some frames).
#pragma once

#include <opencv2/core.hpp>

namespace loopbench::features {

// grey_u8: CV_8UC1, at least 2x2. block_size_px in [2, 31], as cv::cornerHarris's blockSize
// (anchored as OpenCV's box filter: the window covers x - b/2 .. x - b/2 + b - 1).
// response: resized to the image, CV_32FC1. max_response (optional): the largest response, or 0
// when none is positive.
void ComputeHarrisResponse(const cv::Mat& grey_u8, int block_size_px, double harris_k, cv::Mat* response,
                           float* max_response = nullptr);

}  // namespace loopbench::features
