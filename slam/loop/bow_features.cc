#include "slam/loop/bow_features.h"

#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>

#include "slam/io/error.h"
#include "slam/io/json_file.h"

namespace loopbench::loop {

void BowFeatureOptions::Check() const {
  if (max_features < 0) throw InputError("options", "loop.bow.features.max_features", "expected a count >= 0");
  if (!(contrast_threshold > 0)) {
    throw InputError("options", "loop.bow.features.contrast_threshold", "expected a value > 0");
  }
}

BowFeatureOptions ReadBowFeatureOptions(const nlohmann::json& object, const std::string& path,
                                        const std::string& source, const BowFeatureOptions& defaults) {
  BowFeatureOptions options = defaults;
  if (object.is_null()) return options;
  io::JsonFields fields(object, path, source);
  fields.Read("max_features", &options.max_features);
  fields.Read("contrast_threshold", &options.contrast_threshold);
  fields.Finish();
  io::CheckOptionsFrom(options, source);
  return options;
}

nlohmann::json ToJson(const BowFeatureOptions& options) {
  return {{"max_features", options.max_features}, {"contrast_threshold", options.contrast_threshold}};
}

SiftFeatures ExtractSift(const cv::Mat& image, const BowFeatureOptions& options) {
  cv::Mat grey = image;
  if (image.channels() == 3) cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
  SiftFeatures features;
  if (grey.empty()) return features;
  auto sift = cv::SIFT::create(options.max_features, 3, options.contrast_threshold);
  sift->detectAndCompute(grey, cv::noArray(), features.keypoints, features.descriptors);
  if (features.descriptors.empty()) features.descriptors = cv::Mat(0, 128, CV_32F);
  return features;
}

}  // namespace loopbench::loop
