// Middlebury stereo pairs of ../shared/data (see its README): the file names, the disparity
// scale, and the ground truth in pixels. Tests skip when the folder is absent.
#pragma once

#include <cmath>
#include <filesystem>
#include <limits>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

#include "tests/testing/paths.h"

namespace loopbench::testing {

struct MiddleburyPair {
  std::string folder;  // under SharedDataDir()
  std::string left, right, disparity;
  double scale;  // disparity = stored value / scale; 0 = unknown
};

// The 2001-2003 pairs: tsukuba, venus, teddy, cones.
inline std::vector<MiddleburyPair> Middlebury2001To2003() {
  return {{"middlebury-2001-2003/tsukuba", "im3.png", "im4.png", "disp3.pgm", 16},
          {"middlebury-2001-2003/venus", "im2.png", "im6.png", "disp2.pgm", 8},
          {"middlebury-2001-2003/teddy", "im2.png", "im6.png", "disp2.png", 4},
          {"middlebury-2001-2003/cones", "im2.png", "im6.png", "disp2.png", 4}};
}

// The sgm-repo pairs (views 1 and 5): Cloth3, Reindeer, Wood2.
inline std::vector<MiddleburyPair> MiddleburySgmRepo() {
  return {{"middlebury-sgm-repo/Cloth3", "view1.png", "view5.png", "disp1.png", 2},
          {"middlebury-sgm-repo/Reindeer", "view1.png", "view5.png", "disp1.png", 2},
          {"middlebury-sgm-repo/Wood2", "view1.png", "view5.png", "disp1.png", 2}};
}

// The left view's ground-truth disparity in pixels (CV_32FC1), NaN where unknown; empty when the
// file cannot be read.
inline cv::Mat ReadMiddleburyDisparityPx(const MiddleburyPair& pair) {
  const cv::Mat stored =
      cv::imread((SharedDataDir() / pair.folder / pair.disparity).string(), cv::IMREAD_UNCHANGED);
  if (stored.empty()) return stored;
  cv::Mat disparity_px;
  stored.convertTo(disparity_px, CV_32F, 1.0 / pair.scale);
  disparity_px.setTo(std::numeric_limits<float>::quiet_NaN(), stored == 0);
  return disparity_px;
}

}  // namespace loopbench::testing
