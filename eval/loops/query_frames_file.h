// The dataset frames a detector queried, from a TUM file of their poses (a run's
// appearance_frames.txt or keyframes.txt), for the recall over the frames it could find a loop at
// at all. Why: seed 001's appearance pass in `loopbench-slam run` puts one keyframe per
// frame_step frames into its matrix, so its recall over every revisit frame is capped near
// 1 / frame_step however well it works, while voting queries every frame; side by side, only the
// recall over the same frames compares the two.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <set>

#include "slam/io/dataset.h"

namespace loopbench::eval {

// The dataset frame of each groundtruth.txt stamp (nanoseconds).
std::map<std::int64_t, int> FrameOfStamp(const io::Dataset& dataset);

// The frame of each pose of the TUM file `frames_file`, by its timestamp among the dataset's
// groundtruth.txt stamps (exact, in nanoseconds). InputError naming the file and the stamp for a
// timestamp that is no frame's, and the file's own errors (slam/io/trajectory_io.h).
std::set<int> ReadQueryFrames(const std::filesystem::path& frames_file, const io::Dataset& dataset);

}  // namespace loopbench::eval
