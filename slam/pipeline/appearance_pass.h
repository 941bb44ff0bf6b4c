// Seed 001's appearance loop detector inside a SLAM run, after the last frame: the keyframes'
// left images (at least loop.appearance.frame_step frames apart) go through words -> tf-idf -> similarity matrix -> common-mode removal ->
// Smith-Waterman -> shuffle significance, each significant pair gets the 5-point + stereo loop
// geometry, and one pose graph over every keyframe (odometry edges from the poses as the run
// left them, so voting's online closings are kept, plus one edge per verified appearance loop)
// moves the keyframes and re-anchors their landmarks. It needs no pose estimate: it closes the
// loops that voting cannot see after a large drift (seed 000's stated limit).
#pragma once

#include <string>
#include <vector>

#include "slam/closing/closing_options.h"
#include "slam/closing/pose_graph.h"
#include "slam/io/dataset.h"
#include "slam/loop/sequence_detector.h"
#include "slam/loop/vocabulary.h"
#include "slam/odometry/map.h"
#include "slam/pipeline/loop_candidate.h"
#include "slam/pipeline/loop_options.h"

namespace loopbench::pipeline {

struct AppearancePassResult {
  loop::SequenceDetectorResult detection;  // over the keyframes (rows = keyframes, in order)
  std::vector<LoopCandidate> candidates;   // one per significant or tested pair, detector "sequence"
  int loop_edges = 0;                      // verified appearance loops in the pose graph
  bool closed = false;                     // the pose graph ran and moved the map
  // Median correction its accepted loops ask of the map (LoopOptions::appearance_min_correction_sigmas).
  double median_correction_m = 0;
  double median_correction_deg = 0;
  // The loops agreed with the map within their noise, so it was left as it was.
  bool map_already_agrees = false;
  closing::PoseGraphResult graph;
  int landmarks_moved = 0;
};

// Runs the pass on `map` (keyframes and landmarks are moved in place when a loop closes).
// `dataset` supplies the keyframes' images (left for words, left and right for the geometry).
AppearancePassResult RunAppearancePass(const io::Dataset& dataset, const loop::Vocabulary& vocabulary,
                                       const LoopOptions& loop_options, const closing::ClosingOptions& closing_options,
                                       odometry::GlobalMap* map);

}  // namespace loopbench::pipeline
