// Interest points and SIFT descriptors for the visual words of seed 001 ("Detect interest points,
// SIFT descriptors, clustered into words"). SIFT's own detector stands in for the seed's
// Harris-affine regions; both give 128-D SIFT descriptors.
#pragma once

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace loopbench::loop {

struct BowFeatureOptions {
  // Strongest keypoints kept per image (0 = all). 500 keeps a 320x240 frame at ~10 ms and the
  // bag of words dense enough for tf-idf.
  int max_features = 500;
  // OpenCV SIFT contrast threshold; lower finds more points on the renderer's soft textures.
  double contrast_threshold = 0.03;

  void Check() const;
};

// Path "loop.bow.features"; null keeps the defaults; unknown keys are errors; checked.
// `defaults`: the values of the keys the object leaves out (the geometry's features differ from
// the words').
BowFeatureOptions ReadBowFeatureOptions(const nlohmann::json& object, const std::string& path, const std::string& source,
                                        const BowFeatureOptions& defaults = BowFeatureOptions{});
nlohmann::json ToJson(const BowFeatureOptions& options);

struct SiftFeatures {
  std::vector<cv::KeyPoint> keypoints;
  cv::Mat descriptors;  // CV_32F, one 128-D row per keypoint
};

// 8-bit grey or BGR image; deterministic (OpenCV SIFT is single-result for a given image).
SiftFeatures ExtractSift(const cv::Mat& image, const BowFeatureOptions& options);

}  // namespace loopbench::loop
