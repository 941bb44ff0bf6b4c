// A small 2-D chart drawn with OpenCV imgproc: a frame, "nice" ticks with labels, axis titles,
// a title and a legend. Data coordinates are mapped into the frame; everything else is pixels.
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <string>
#include <utility>
#include <vector>

namespace loopbench::eval {

struct AxisRange {
  double min = 0;
  double max = 1;
};

// The data range of `values` widened by `margin` (fraction) on each side, never empty.
AxisRange RangeOf(const std::vector<double>& values, double margin = 0.05);

struct ChartOptions {
  int width_px = 900;
  int height_px = 700;
  std::string title;
  std::string x_label;
  std::string y_label;
  bool equal_aspect = false;  // one metre is as long in x as in y (trajectory from above)
};

class Chart {
 public:
  Chart(AxisRange x, AxisRange y, ChartOptions options);

  cv::Point ToPixel(double x, double y) const;
  void Line(double x0, double y0, double x1, double y1, const cv::Scalar& bgr, int thickness = 1);
  void Polyline(const std::vector<Eigen::Vector2d>& points, const cv::Scalar& bgr, int thickness = 1);
  void Dot(double x, double y, const cv::Scalar& bgr, int radius = 3);
  // `text` centred horizontally on data point (x, y), its bottom dy_px pixels below it.
  void Label(double x, double y, const std::string& text, int dy_px = 0);
  // Legend entries in the top-right corner of the frame.
  void Legend(const std::vector<std::pair<std::string, cv::Scalar>>& entries);
  // A vertical colour bar right of the frame labelled from `min` to `max` (`unit` below it).
  void ColourBar(double min, double max, const std::string& unit);
  const cv::Mat& image() const { return image_; }

 private:
  void DrawAxes();

  AxisRange x_, y_;
  ChartOptions options_;
  cv::Rect frame_;
  cv::Mat image_;
};

// BGR colour of t in [0, 1] on a perceptual blue -> yellow -> red ramp (OpenCV's TURBO map).
cv::Scalar RampColour(double t);

// "Nice" tick positions (1, 2 or 5 times a power of ten) covering [min, max], about `target` of them.
std::vector<double> NiceTicks(double min, double max, int target = 6);
// A tick label: shortest of fixed notation with the tick step's decimals.
std::string TickLabel(double value, double step);

}  // namespace loopbench::eval
