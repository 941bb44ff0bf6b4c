// The frames of a dataset as the appearance detector reads them: left and right images at its
// processing size, and the stereo rig scaled to match.
//
// Why a processing size: the detector's thresholds were set, and measured, on 320x240 frames (the
// seed's size): the pixel thresholds of the geometry, the feature counts, the significance of
// similarity streaks. At the renderer's default 640x480 the same detector found the lobby's
// revisits at 12 % of its revisit frames with 19 % of its loops false (the lobby's evenly spaced
// pillars align, with finer features, at a pose one spacing off), against 61 % and none false at
// 320x240. Averaging each 2x2 block of a 640x480 frame gives what a 320x240 camera with 4 samples
// per pixel sees.
#pragma once

#include <opencv2/core.hpp>

#include "slam/geometry/stereo_rig.h"
#include "slam/io/dataset.h"

namespace loopbench::loop {

class DetectorFrames {
 public:
  // Frames wider than max_width_px are scaled down to that width (area averaging), keeping the
  // aspect ratio; 0 = the dataset's own size.
  DetectorFrames(const io::Dataset& dataset, int max_width_px);

  cv::Mat Left(int index) const { return Scaled(dataset_.Left(index)); }
  cv::Mat Right(int index) const { return Scaled(dataset_.Right(index)); }
  // The dataset's rig at the processing size (same baseline).
  const geometry::StereoRig& rig() const { return rig_; }
  int num_frames() const { return dataset_.num_frames(); }
  double frame_rate_hz() const { return dataset_.info().frame_rate_hz; }

 private:
  cv::Mat Scaled(const cv::Mat& image) const;

  const io::Dataset& dataset_;
  geometry::StereoRig rig_;
  bool scaled_ = false;
};

// `rig` for images resized to width_px x height_px: focal lengths scaled per axis, principal
// point mapped with pixel centres on integers ((c + 0.5) s - 0.5).
geometry::StereoRig ScaledRig(const geometry::StereoRig& rig, int width_px, int height_px);

}  // namespace loopbench::loop
