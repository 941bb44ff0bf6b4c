#include "slam/loop/localizer.h"

#include <algorithm>
#include <numeric>
#include <opencv2/imgproc.hpp>

#include "slam/io/error.h"
#include "slam/io/json_file.h"

namespace loopbench::loop {
namespace {

constexpr const char* kPath = "loop.localize";

}  // namespace

void LocalizeOptions::Check() const {
  auto fail = [](const char* field, const std::string& expected) {
    throw InputError("options", std::string(kPath) + "." + field, "expected " + expected);
  };
  if (thumbnail_width_px < 4) fail("thumbnail_width_px", "at least 4");
  if (num_candidates < 1) fail("num_candidates", "at least 1");
  if (!(min_thumbnail_ncc >= -1 && min_thumbnail_ncc <= 1)) fail("min_thumbnail_ncc", "a value in [-1, 1]");
  if (min_inliers < 0) fail("min_inliers", "an inlier count >= 0");
}

LocalizeOptions ReadLocalizeOptions(const nlohmann::json& object, const std::string& source) {
  LocalizeOptions options;
  if (object.is_null()) return options;
  io::JsonFields fields(object, kPath, source);
  fields.Read("thumbnail_width_px", &options.thumbnail_width_px);
  fields.Read("num_candidates", &options.num_candidates);
  fields.Read("min_thumbnail_ncc", &options.min_thumbnail_ncc);
  fields.Read("min_inliers", &options.min_inliers);
  fields.Finish();
  io::CheckOptionsFrom(options, source);
  return options;
}

nlohmann::json ToJson(const LocalizeOptions& o) {
  return {{"thumbnail_width_px", o.thumbnail_width_px},
          {"num_candidates", o.num_candidates},
          {"min_thumbnail_ncc", o.min_thumbnail_ncc},
          {"min_inliers", o.min_inliers}};
}

Localizer::Localizer(LocalizeOptions options, const LoopVerifier* verifier)
    : options_(std::move(options)), verifier_(verifier) {
  options_.Check();
  LB_CHECK(verifier_ != nullptr, "localizer needs a verifier");
}

cv::Mat Localizer::Thumbnail(const cv::Mat& image) const {
  LB_CHECK(!image.empty(), "empty image");
  cv::Mat grey = image;
  if (image.channels() == 3) cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
  const int width = options_.thumbnail_width_px;
  const int height = std::max(1, static_cast<int>(std::lround(static_cast<double>(width) * grey.rows / grey.cols)));
  cv::Mat small;
  cv::resize(grey, small, cv::Size(width, height), 0, 0, cv::INTER_AREA);
  small.convertTo(small, CV_32F);
  cv::GaussianBlur(small, small, cv::Size(3, 3), 0.7);
  small -= cv::mean(small)[0];
  const double norm = cv::norm(small);
  if (norm > 1e-9) small /= norm;
  return small;
}

LocalizeResult Localizer::Localize(const cv::Mat& left, const odometry::GlobalMap& map, std::uint64_t stream,
                                   int num_keyframes) {
  const auto& keyframes = map.keyframes();
  if (thumbnails_.size() > keyframes.size()) thumbnails_.clear();
  for (size_t k = thumbnails_.size(); k < keyframes.size(); ++k) thumbnails_.push_back(Thumbnail(keyframes[k].left));
  LocalizeResult result;
  const size_t count = num_keyframes < 0 ? keyframes.size() : std::min(keyframes.size(), static_cast<size_t>(num_keyframes));
  if (count == 0) {
    result.message = "no keyframes";
    return result;
  }
  const cv::Mat query = Thumbnail(left);
  std::vector<double> scores(count);
  for (size_t k = 0; k < count; ++k) scores[k] = query.dot(thumbnails_[k]);
  std::vector<int> order(count);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return scores[static_cast<size_t>(a)] > scores[static_cast<size_t>(b)]; });
  int best_inliers = -1;
  for (int k : order) {
    if (static_cast<int>(result.candidates.size()) >= options_.num_candidates) break;
    if (scores[static_cast<size_t>(k)] < options_.min_thumbnail_ncc) break;
    result.candidates.push_back(k);
    result.candidate_scores.push_back(scores[static_cast<size_t>(k)]);
    VerifyResult verified = verifier_->Verify(left, keyframes[static_cast<size_t>(k)], map, std::nullopt, stream);
    if (verified.success && verified.num_inliers < options_.min_inliers) {
      verified.success = false;
      verified.message = std::to_string(verified.num_inliers) + " inliers < loop.localize.min_inliers";
    }
    // An accepted verification beats any rejected one; among equals the most inliers win.
    const int rank = verified.num_inliers + (verified.success ? 1 << 20 : 0);
    if (rank > best_inliers) {
      best_inliers = rank;
      result.keyframe_index = k;
      result.thumbnail_ncc = scores[static_cast<size_t>(k)];
      result.verification = std::move(verified);
    }
  }
  if (result.candidates.empty()) {
    result.message = "no keyframe reaches min_thumbnail_ncc";
    return result;
  }
  result.success = result.verification.success;
  if (!result.success) result.message = "no candidate verified; best: " + result.verification.message;
  return result;
}

}  // namespace loopbench::loop
