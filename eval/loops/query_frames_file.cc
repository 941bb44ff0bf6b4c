#include "eval/loops/query_frames_file.h"

#include "slam/io/error.h"
#include "slam/io/trajectory_io.h"

namespace loopbench::eval {

std::map<std::int64_t, int> FrameOfStamp(const io::Dataset& dataset) {
  std::map<std::int64_t, int> frame_of_stamp;
  const io::StampedTrajectory& groundtruth = dataset.groundtruth();
  for (std::size_t k = 0; k < groundtruth.size(); ++k) frame_of_stamp[groundtruth[k].timestamp_ns] = static_cast<int>(k);
  return frame_of_stamp;
}

std::set<int> ReadQueryFrames(const std::filesystem::path& frames_file, const io::Dataset& dataset) {
  const std::map<std::int64_t, int> frame_of_stamp = FrameOfStamp(dataset);
  std::set<int> frames;
  for (const io::StampedPose& pose : io::ReadTumTrajectory(frames_file)) {
    const auto it = frame_of_stamp.find(pose.timestamp_ns);
    if (it == frame_of_stamp.end()) {
      throw InputError(frames_file.string(), "timestamp " + io::FormatNsAsSeconds(pose.timestamp_ns) + " s",
                       "no frame of the dataset has it; expected the timestamps of " +
                           (dataset.folder() / "groundtruth.txt").string());
    }
    frames.insert(it->second);
  }
  return frames;
}

}  // namespace loopbench::eval
