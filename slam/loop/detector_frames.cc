#include "slam/loop/detector_frames.h"

#include <cmath>
#include <opencv2/imgproc.hpp>

#include "slam/io/error.h"

namespace loopbench::loop {

geometry::StereoRig ScaledRig(const geometry::StereoRig& rig, int width_px, int height_px) {
  LB_CHECK(width_px > 0 && height_px > 0 && rig.camera.width_px > 0 && rig.camera.height_px > 0, "sizes must be positive");
  const double sx = static_cast<double>(width_px) / rig.camera.width_px;
  const double sy = static_cast<double>(height_px) / rig.camera.height_px;
  geometry::StereoRig scaled = rig;
  scaled.camera.width_px = width_px;
  scaled.camera.height_px = height_px;
  scaled.camera.fx_px = rig.camera.fx_px * sx;
  scaled.camera.fy_px = rig.camera.fy_px * sy;
  scaled.camera.cx_px = (rig.camera.cx_px + 0.5) * sx - 0.5;
  scaled.camera.cy_px = (rig.camera.cy_px + 0.5) * sy - 0.5;
  return scaled;
}

DetectorFrames::DetectorFrames(const io::Dataset& dataset, int max_width_px) : dataset_(dataset), rig_(dataset.info().rig) {
  LB_CHECK(max_width_px >= 0, "max_width_px must be >= 0");
  const geometry::PinholeCamera& camera = rig_.camera;
  if (max_width_px == 0 || camera.width_px <= max_width_px) return;
  const int height_px = std::max(1, static_cast<int>(std::lround(static_cast<double>(camera.height_px) * max_width_px / camera.width_px)));
  rig_ = ScaledRig(rig_, max_width_px, height_px);
  scaled_ = true;
}

cv::Mat DetectorFrames::Scaled(const cv::Mat& image) const {
  if (!scaled_) return image;
  cv::Mat out;
  cv::resize(image, out, cv::Size(rig_.camera.width_px, rig_.camera.height_px), 0, 0, cv::INTER_AREA);
  return out;
}

}  // namespace loopbench::loop
