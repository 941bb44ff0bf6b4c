#include "eval/loops/ground_truth_loops.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <string>

#include "slam/io/error.h"

namespace loopbench::eval {

void LoopGroundTruthOptions::Check() const {
  if (!(min_overlap >= 0 && min_overlap <= 1)) {
    throw InputError("loops.min_overlap", "", std::to_string(min_overlap) + "; expected a fraction in [0, 1]");
  }
  if (!(min_path_distance_m >= 0) || !std::isfinite(min_path_distance_m)) {
    throw InputError("loops.min_path_distance_m", "", std::to_string(min_path_distance_m) + "; expected >= 0 m");
  }
  if (!(min_time_s >= 0) || !std::isfinite(min_time_s)) {
    throw InputError("loops.min_time_s", "", std::to_string(min_time_s) + "; expected >= 0 s");
  }
  if (frame_step < 1) throw InputError("loops.frame_step", "", std::to_string(frame_step) + "; expected an integer >= 1");
  if (!(view_near_distance_m > 0) || !std::isfinite(view_near_distance_m)) {
    throw InputError("loops.view_near_distance_m", "", std::to_string(view_near_distance_m) + "; expected > 0 m");
  }
  if (!(view_near_angle_deg > 0 && view_near_angle_deg <= 180)) {
    throw InputError("loops.view_near_angle_deg", "", std::to_string(view_near_angle_deg) + "; expected in (0, 180] deg");
  }
  if (!(pose_max_error_m > 0) || !std::isfinite(pose_max_error_m)) {
    throw InputError("loops.pose_max_error_m", "", std::to_string(pose_max_error_m) + "; expected a finite value > 0 m");
  }
  if (!(pose_max_error_deg > 0) || !std::isfinite(pose_max_error_deg)) {
    throw InputError("loops.pose_max_error_deg", "", std::to_string(pose_max_error_deg) + "; expected a finite value > 0 deg");
  }
  overlap.Check();
  oracle.Check();
}

FrameTrack TrackOf(const io::StampedTrajectory& groundtruth) {
  FrameTrack track;
  track.path_m.reserve(groundtruth.size());
  track.time_s.reserve(groundtruth.size());
  double path_m = 0;
  for (std::size_t k = 0; k < groundtruth.size(); ++k) {
    if (k > 0) path_m += (groundtruth[k].world_from_cam.translation - groundtruth[k - 1].world_from_cam.translation).norm();
    track.path_m.push_back(path_m);
    track.time_s.push_back(static_cast<double>(groundtruth[k].timestamp_ns - groundtruth.front().timestamp_ns) / 1e9);
  }
  return track;
}

bool FarEnoughApart(const FrameTrack& track, int i, int j, const LoopGroundTruthOptions& options) {
  return std::abs(track.path_m[i] - track.path_m[j]) > options.min_path_distance_m &&
         std::abs(track.time_s[i] - track.time_s[j]) > options.min_time_s;
}

bool IsGroundTruthLoop(const FrameTrack& track, int query, int match, double overlap_query_in_match,
                       const LoopGroundTruthOptions& options) {
  return query > match && overlap_query_in_match >= options.min_overlap && FarEnoughApart(track, query, match, options);
}

LoopLabel LabelLoop(const FrameTrack& track, int query, int match, double overlap_query_in_match,
                    int match_view_left_at, const LoopGroundTruthOptions& options) {
  if (!IsGroundTruthLoop(track, query, match, overlap_query_in_match, options)) return LoopLabel::kNotLoop;
  if (!options.require_view_loss || match_view_left_at < query) return LoopLabel::kLoop;
  return LoopLabel::kContinuousView;
}

LoopLabel GroundTruthLoops::SampledLabel(const FrameTrack& track, int a, int b, const LoopGroundTruthOptions& options) const {
  return LabelLoop(track, frames[a], frames[b], overlap.at<float>(a, b), view_left_at[b], options);
}

int GroundTruthLoops::SampleIndex(int frame) const {
  const auto it = std::lower_bound(frames.begin(), frames.end(), frame);
  return it != frames.end() && *it == frame ? static_cast<int>(it - frames.begin()) : -1;
}

std::vector<int> SampledFrames(int num_frames, int frame_step) {
  LB_CHECK(frame_step >= 1, "frame_step >= 1");
  std::vector<int> frames;
  for (int f = 0; f < num_frames; f += frame_step) frames.push_back(f);
  return frames;
}

GroundTruthLoops GroundTruthFromOverlap(cv::Mat overlap, std::vector<int> frames, const FrameTrack& track,
                                        const LoopGroundTruthOptions& options) {
  LB_CHECK(overlap.type() == CV_32FC1 && overlap.rows == static_cast<int>(frames.size()) && overlap.cols == overlap.rows,
           "one overlap row and column per sampled frame");
  GroundTruthLoops gt;
  gt.frames = std::move(frames);
  gt.overlap = std::move(overlap);
  const int n = static_cast<int>(gt.frames.size());
  gt.view_left_at.assign(n, kViewNeverLeft);
  for (int b = 0; b < n; ++b) {
    const auto overlap_with_b = [&](int frame) { return gt.overlap.at<float>(gt.SampleIndex(frame), b); };
    gt.view_left_at[b] = FirstViewLoss(gt.frames.begin() + b + 1, gt.frames.end(), overlap_with_b, options);
  }
  gt.query_has_loop.assign(n, false);
  for (int a = 0; a < n; ++a) {
    for (int b = 0; b < a; ++b) {
      const LoopLabel label = gt.SampledLabel(track, a, b, options);
      if (label == LoopLabel::kLoop) {
        gt.query_has_loop[a] = true;
        ++gt.gt_loop_pairs;
      } else if (label == LoopLabel::kContinuousView) {
        ++gt.continuous_view_pairs;
      }
    }
    gt.gt_query_frames += gt.query_has_loop[a];
  }
  return gt;
}

}  // namespace loopbench::eval
