#include "eval/plots/evaluation_plots.h"

#include <algorithm>
#include <cstdio>
#include <opencv2/imgproc.hpp>

#include "eval/plots/plot_canvas.h"
#include "slam/io/error.h"
#include "slam/io/image_io.h"

namespace loopbench::eval {

void PlotPrecisionRecall(const std::vector<double>& recall, const std::vector<double>& precision,
                         const std::string& detector, double recall_at_100_precision, const std::filesystem::path& png) {
  LB_CHECK(recall.size() == precision.size(), "one precision per recall");
  char title[160];
  std::snprintf(title, sizeof(title), "Precision-recall of '%s' over its score (recall at 100%% precision %.3f)",
                detector.c_str(), recall_at_100_precision);
  Chart chart({0, 1.02}, {0, 1.02}, {.width_px = 800, .height_px = 650, .title = title, .x_label = "recall",
                                     .y_label = "precision"});
  std::vector<Eigen::Vector2d> points;
  for (std::size_t k = 0; k < recall.size(); ++k) points.emplace_back(recall[k], precision[k]);
  chart.Polyline(points, cv::Scalar(180, 90, 20), 2);
  for (const Eigen::Vector2d& p : points) chart.Dot(p.x(), p.y(), cv::Scalar(180, 90, 20), 3);
  io::WritePngAtomic(png, chart.image());
}

void PlotOverlapMatrix(const cv::Mat& overlap, const std::filesystem::path& png, int max_px) {
  LB_CHECK(overlap.type() == CV_32FC1 && overlap.rows == overlap.cols, "a square CV_32FC1 overlap matrix");
  const int n = std::max(1, overlap.rows);
  const int block = (n + max_px - 1) / max_px;  // frames per output pixel when reducing
  const int size = (n + block - 1) / block;
  cv::Mat grey(size, size, CV_8UC1, cv::Scalar(0));
  for (int r = 0; r < overlap.rows; ++r) {
    for (int c = 0; c < overlap.cols; ++c) {
      const auto value = static_cast<unsigned char>(std::lround(std::clamp(overlap.at<float>(r, c), 0.0f, 1.0f) * 255.0f));
      unsigned char& out = grey.at<unsigned char>(r / block, c / block);
      out = std::max(out, value);
    }
  }
  cv::Mat colour;
  cv::applyColorMap(grey, colour, cv::COLORMAP_TURBO);
  if (size < 400) {
    const int scale = (400 + size - 1) / size;
    cv::resize(colour, colour, cv::Size(size * scale, size * scale), 0, 0, cv::INTER_NEAREST);
  }
  io::WritePngAtomic(png, colour);
}

void PlotMatches(const cv::Mat& image_a, const cv::Mat& image_b, const std::vector<Eigen::Vector2d>& pixels_a,
                 const std::vector<Eigen::Vector2d>& pixels_b, const std::vector<bool>& correct,
                 const std::string& title, const std::filesystem::path& png) {
  LB_CHECK(pixels_a.size() == pixels_b.size() && pixels_a.size() == correct.size(), "one flag per match");
  const auto to_bgr = [](const cv::Mat& image) {
    cv::Mat bgr;
    if (image.channels() == 1) {
      cv::cvtColor(image, bgr, cv::COLOR_GRAY2BGR);
    } else {
      bgr = image.clone();
    }
    return bgr;
  };
  const cv::Mat a = to_bgr(image_a), b = to_bgr(image_b);
  const int banner = 24;
  cv::Mat canvas(std::max(a.rows, b.rows) + banner, a.cols + b.cols, CV_8UC3, cv::Scalar(255, 255, 255));
  a.copyTo(canvas(cv::Rect(0, banner, a.cols, a.rows)));
  b.copyTo(canvas(cv::Rect(a.cols, banner, b.cols, b.rows)));
  cv::putText(canvas, title, {6, 17}, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  constexpr int kShift = 4;  // sub-pixel drawing: coordinates in 1/16 px
  const auto point = [&](const Eigen::Vector2d& p, int x_offset) {
    return cv::Point(static_cast<int>(std::lround((p.x() + x_offset) * 16)), static_cast<int>(std::lround((p.y() + banner) * 16)));
  };
  // Wrong matches first so that the correct ones stay on top where they cross.
  for (const bool draw_correct : {false, true}) {
    for (std::size_t k = 0; k < correct.size(); ++k) {
      if (correct[k] != draw_correct) continue;
      const cv::Scalar colour = correct[k] ? cv::Scalar(0, 200, 0) : cv::Scalar(0, 0, 230);
      const cv::Point pa = point(pixels_a[k], 0), pb = point(pixels_b[k], a.cols);
      cv::line(canvas, pa, pb, colour, 1, cv::LINE_AA, kShift);
      cv::circle(canvas, pa, 3 * 16, colour, 1, cv::LINE_AA, kShift);
      cv::circle(canvas, pb, 3 * 16, colour, 1, cv::LINE_AA, kShift);
    }
  }
  io::WritePngAtomic(png, canvas);
}

void PlotRecallByViewChange(const std::vector<std::string>& names, const std::vector<int>& accepted,
                            const std::vector<int>& frames, const std::string& title, const std::filesystem::path& png) {
  LB_CHECK(names.size() == accepted.size() && names.size() == frames.size(), "one count per class");
  const double n = static_cast<double>(std::max<std::size_t>(1, names.size()));
  Chart chart({0.4, n + 0.6}, {0, 1.2}, {.width_px = 800, .height_px = 500, .title = title,
                                         .x_label = "view change of the easiest ground-truth partner (class)",
                                         .y_label = "query frames with a correct accepted loop"});
  for (std::size_t k = 0; k < names.size(); ++k) {
    const double x = static_cast<double>(k + 1);
    const double fraction = frames[k] > 0 ? static_cast<double>(accepted[k]) / frames[k] : 0.0;
    for (double dx = -0.3; dx <= 0.3; dx += 0.01) chart.Line(x + dx, 0, x + dx, fraction, cv::Scalar(180, 90, 20), 2);
    chart.Label(x, fraction, std::to_string(accepted[k]) + " / " + std::to_string(frames[k]), -8);
    chart.Label(x, fraction, names[k], -28);
  }
  io::WritePngAtomic(png, chart.image());
}

void PlotLapErrors(const std::vector<double>& errors_m, const std::string& title, const std::filesystem::path& png) {
  std::vector<double> values = errors_m;
  values.push_back(0.0);
  AxisRange y = RangeOf(values, 0.08);
  y.min = 0;
  const double n = static_cast<double>(std::max<std::size_t>(1, errors_m.size()));
  Chart chart({0.4, n + 0.6}, y, {.width_px = 800, .height_px = 500, .title = title, .x_label = "lap",
                                  .y_label = "end-point error [m]"});
  for (std::size_t k = 0; k < errors_m.size(); ++k) {
    const double x = static_cast<double>(k + 1);
    for (double dx = -0.3; dx <= 0.3; dx += 0.01) chart.Line(x + dx, 0, x + dx, errors_m[k], cv::Scalar(180, 90, 20), 2);
  }
  io::WritePngAtomic(png, chart.image());
}

}  // namespace loopbench::eval
