#include "eval/plots/plot_canvas.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>

namespace loopbench::eval {
namespace {

const cv::Scalar kBlack(0, 0, 0);
const cv::Scalar kGrid(225, 225, 225);
constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;

void Text(cv::Mat& image, const std::string& text, cv::Point at, double scale, int align_x, int align_y,
          const cv::Scalar& colour = kBlack) {
  int baseline = 0;
  const cv::Size size = cv::getTextSize(text, kFont, scale, 1, &baseline);
  // align: -1 left/top, 0 centre, 1 right/bottom of `at`.
  at.x -= align_x == 0 ? size.width / 2 : (align_x > 0 ? size.width : 0);
  at.y += align_y == 0 ? size.height / 2 : (align_y < 0 ? size.height : 0);
  cv::putText(image, text, at, kFont, scale, colour, 1, cv::LINE_AA);
}

}  // namespace

AxisRange RangeOf(const std::vector<double>& values, double margin) {
  AxisRange range{0, 1};
  if (values.empty()) return range;
  range.min = *std::min_element(values.begin(), values.end());
  range.max = *std::max_element(values.begin(), values.end());
  double span = range.max - range.min;
  if (!(span > 0)) span = std::max(1.0, std::abs(range.max));
  range.min -= margin * span;
  range.max += margin * span;
  return range;
}

std::vector<double> NiceTicks(double min, double max, int target) {
  std::vector<double> ticks;
  const double span = max - min;
  if (!(span > 0) || !std::isfinite(span)) return {min};
  const double raw = span / target;
  const double power = std::pow(10.0, std::floor(std::log10(raw)));
  double step = power;
  for (const double m : {1.0, 2.0, 5.0, 10.0}) {
    step = m * power;
    if (step >= raw) break;
  }
  for (double v = std::ceil(min / step) * step; v <= max + 1e-9 * step; v += step) {
    ticks.push_back(std::abs(v) < 1e-12 * step ? 0.0 : v);
  }
  return ticks;
}

std::string TickLabel(double value, double step) {
  const int decimals = std::clamp(static_cast<int>(-std::floor(std::log10(step) + 1e-9)), 0, 6);
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.*f", decimals, value);
  return buffer;
}

cv::Scalar RampColour(double t) {
  static const cv::Mat lut = [] {
    cv::Mat ramp(1, 256, CV_8UC1);
    for (int i = 0; i < 256; ++i) ramp.at<unsigned char>(0, i) = static_cast<unsigned char>(i);
    cv::Mat colours;
    cv::applyColorMap(ramp, colours, cv::COLORMAP_TURBO);
    return colours;
  }();
  const int i = std::clamp(static_cast<int>(std::lround(t * 255.0)), 0, 255);
  const cv::Vec3b c = lut.at<cv::Vec3b>(0, i);
  return cv::Scalar(c[0], c[1], c[2]);
}

Chart::Chart(AxisRange x, AxisRange y, ChartOptions options) : x_(x), y_(y), options_(std::move(options)) {
  image_ = cv::Mat(options_.height_px, options_.width_px, CV_8UC3, cv::Scalar(255, 255, 255));
  frame_ = cv::Rect(90, 50, options_.width_px - 90 - 110, options_.height_px - 50 - 70);
  if (options_.equal_aspect) {
    // Grow the shorter data span so that both axes have the same metres per pixel.
    const double per_px = std::max((x_.max - x_.min) / frame_.width, (y_.max - y_.min) / frame_.height);
    const double cx = (x_.min + x_.max) / 2, cy = (y_.min + y_.max) / 2;
    x_ = {cx - per_px * frame_.width / 2, cx + per_px * frame_.width / 2};
    y_ = {cy - per_px * frame_.height / 2, cy + per_px * frame_.height / 2};
  }
  DrawAxes();
}

cv::Point Chart::ToPixel(double x, double y) const {
  const double u = frame_.x + (x - x_.min) / (x_.max - x_.min) * frame_.width;
  const double v = frame_.y + frame_.height - (y - y_.min) / (y_.max - y_.min) * frame_.height;
  return cv::Point(static_cast<int>(std::lround(std::clamp(u, -1e6, 1e6))),
                   static_cast<int>(std::lround(std::clamp(v, -1e6, 1e6))));
}

void Chart::DrawAxes() {
  const std::vector<double> x_ticks = NiceTicks(x_.min, x_.max);
  const std::vector<double> y_ticks = NiceTicks(y_.min, y_.max);
  const double x_step = x_ticks.size() > 1 ? x_ticks[1] - x_ticks[0] : 1;
  const double y_step = y_ticks.size() > 1 ? y_ticks[1] - y_ticks[0] : 1;
  const int bottom = frame_.y + frame_.height;
  for (const double t : x_ticks) {
    const int u = ToPixel(t, y_.min).x;
    cv::line(image_, {u, frame_.y}, {u, bottom}, kGrid, 1);
    cv::line(image_, {u, bottom}, {u, bottom + 6}, kBlack, 1);
    Text(image_, TickLabel(t, x_step), {u, bottom + 10}, 0.45, 0, -1);
  }
  for (const double t : y_ticks) {
    const int v = ToPixel(x_.min, t).y;
    cv::line(image_, {frame_.x, v}, {frame_.x + frame_.width, v}, kGrid, 1);
    cv::line(image_, {frame_.x - 6, v}, {frame_.x, v}, kBlack, 1);
    Text(image_, TickLabel(t, y_step), {frame_.x - 10, v}, 0.45, 1, 0);
  }
  cv::rectangle(image_, frame_, kBlack, 1);
  Text(image_, options_.title, {options_.width_px / 2, 18}, 0.65, 0, -1);
  Text(image_, options_.x_label, {frame_.x + frame_.width / 2, bottom + 38}, 0.55, 0, -1);
  // y label: drawn horizontally then rotated into place.
  int baseline = 0;
  const cv::Size size = cv::getTextSize(options_.y_label, kFont, 0.55, 1, &baseline);
  cv::Mat label(size.height + baseline + 4, size.width + 4, CV_8UC3, cv::Scalar(255, 255, 255));
  cv::putText(label, options_.y_label, {2, size.height + 1}, kFont, 0.55, kBlack, 1, cv::LINE_AA);
  cv::rotate(label, label, cv::ROTATE_90_COUNTERCLOCKWISE);
  const int top = std::max(0, frame_.y + frame_.height / 2 - label.rows / 2);
  if (top + label.rows <= image_.rows && label.cols + 8 <= frame_.x) {
    label.copyTo(image_(cv::Rect(8, top, label.cols, label.rows)));
  }
}

void Chart::Line(double x0, double y0, double x1, double y1, const cv::Scalar& bgr, int thickness) {
  cv::Mat roi = image_(frame_);
  const cv::Point offset(frame_.x, frame_.y);
  cv::line(roi, ToPixel(x0, y0) - offset, ToPixel(x1, y1) - offset, bgr, thickness, cv::LINE_AA);
}

void Chart::Polyline(const std::vector<Eigen::Vector2d>& points, const cv::Scalar& bgr, int thickness) {
  for (std::size_t i = 1; i < points.size(); ++i) {
    Line(points[i - 1].x(), points[i - 1].y(), points[i].x(), points[i].y(), bgr, thickness);
  }
}

void Chart::Dot(double x, double y, const cv::Scalar& bgr, int radius) {
  cv::Mat roi = image_(frame_);
  cv::circle(roi, ToPixel(x, y) - cv::Point(frame_.x, frame_.y), radius, bgr, cv::FILLED, cv::LINE_AA);
}

void Chart::Label(double x, double y, const std::string& text, int dy_px) {
  Text(image_, text, ToPixel(x, y) + cv::Point(0, dy_px), 0.5, 0, 1);
}

void Chart::Legend(const std::vector<std::pair<std::string, cv::Scalar>>& entries) {
  int y = frame_.y + 18;
  for (const auto& [name, colour] : entries) {
    const int x = frame_.x + frame_.width - 190;
    cv::line(image_, {x, y}, {x + 28, y}, colour, 3, cv::LINE_AA);
    Text(image_, name, {x + 36, y}, 0.45, -1, 0);
    y += 20;
  }
}

void Chart::ColourBar(double min, double max, const std::string& unit) {
  const int x = frame_.x + frame_.width + 20;
  const int width = 18;
  for (int v = 0; v < frame_.height; ++v) {
    const double t = 1.0 - static_cast<double>(v) / std::max(1, frame_.height - 1);
    cv::line(image_, {x, frame_.y + v}, {x + width, frame_.y + v}, RampColour(t), 1);
  }
  cv::rectangle(image_, cv::Rect(x, frame_.y, width, frame_.height), kBlack, 1);
  const std::vector<double> ticks = NiceTicks(min, max, 5);
  const double step = ticks.size() > 1 ? ticks[1] - ticks[0] : std::max(1e-9, max - min);
  for (const double t : ticks) {
    const int v = frame_.y + frame_.height - static_cast<int>(std::lround((t - min) / (max - min) * frame_.height));
    cv::line(image_, {x + width, v}, {x + width + 4, v}, kBlack, 1);
    Text(image_, TickLabel(t, step), {x + width + 6, v}, 0.4, -1, 0);
  }
  Text(image_, unit, {x + width / 2, frame_.y + frame_.height + 14}, 0.45, 0, -1);
}

}  // namespace loopbench::eval
