#include "eval/loops/loop_evaluation.h"

#include <algorithm>
#include <map>

#include "eval/loops/loop_pose_error.h"
#include "eval/oracle/dataset_frames.h"

namespace loopbench::eval {

LoopEvaluation EvaluateLoops(const io::Dataset& dataset, const std::vector<LoopCandidate>& candidates,
                             const LoopGroundTruthOptions& options, const std::set<int>& query_frames) {
  options.Check();
  const CorrespondenceOracle oracle(dataset.info().rig.camera, options.oracle);
  const FrameTrack track = TrackOf(dataset.groundtruth());
  std::vector<int> sampled = SampledFrames(dataset.num_frames(), options.frame_step);
  std::vector<OracleFrame> frames = LoadOracleFrames(dataset, sampled);
  LoopEvaluation result;
  result.gt = GroundTruthFromOverlap(OverlapMatrix(oracle, frames, options.overlap), sampled, track, options);

  std::map<int, OracleFrame> extra;  // frames outside the sample that a candidate needs
  const auto frame_of = [&](int index) -> const OracleFrame& {
    const int a = result.gt.SampleIndex(index);
    if (a >= 0) return frames[a];
    auto it = extra.find(index);
    if (it == extra.end()) it = extra.emplace(index, LoadOracleFrame(dataset, index)).first;
    return it->second;
  };
  // The overlaps of the sample are float: compute on-demand ones in float too, so that a pair gets
  // the same label whichever way its overlap was computed.
  const auto overlap_of = [&](int query, int match) {
    const int a = result.gt.SampleIndex(query), b = result.gt.SampleIndex(match);
    if (a >= 0 && b >= 0) return result.gt.overlap.at<float>(a, b);
    return static_cast<float>(Overlap(oracle, frame_of(query), frame_of(match), options.overlap));
  };
  std::map<int, int> view_left_at;  // match frames outside the sample -> their first view loss
  const auto view_left_at_of = [&](int match) {
    const int b = result.gt.SampleIndex(match);
    if (b >= 0) return result.gt.view_left_at[b];
    auto it = view_left_at.find(match);
    if (it == view_left_at.end()) {
      const auto later = std::upper_bound(sampled.begin(), sampled.end(), match);
      const auto overlap_with_match = [&](int frame) { return overlap_of(frame, match); };
      it = view_left_at.emplace(match, FirstViewLoss(later, sampled.end(), overlap_with_match, options)).first;
    }
    return it->second;
  };
  struct Label {
    LoopLabel label;
    float overlap;
  };
  std::map<std::pair<int, int>, Label> labels;
  for (const LoopCandidate& c : candidates) {
    const auto key = std::make_pair(c.query_frame, c.match_frame);
    auto it = labels.find(key);
    if (it == labels.end()) {
      const float overlap = overlap_of(c.query_frame, c.match_frame);
      const LoopLabel label =
          LabelLoop(track, c.query_frame, c.match_frame, overlap, view_left_at_of(c.match_frame), options);
      it = labels.emplace(key, Label{label, overlap}).first;
    }
    LabelledCandidate labelled{c, it->second.label == LoopLabel::kLoop, it->second.overlap};
    labelled.continuous_view = it->second.label == LoopLabel::kContinuousView;
    if (c.match_from_query) {
      const LoopPoseError error = ComputeLoopPoseError(
          GroundTruthMatchFromQuery(dataset.groundtruth(), c.query_frame, c.match_frame), *c.match_from_query);
      labelled.pose_error_m = error.translation_m;
      labelled.pose_error_deg = error.rotation_deg;
    }
    result.candidates.push_back(labelled);
  }

  for (std::size_t a = 0; a < sampled.size(); ++a) {
    if (result.gt.query_has_loop[a]) result.gt_query_frames.insert(sampled[a]);
  }
  std::set<int> recall_frames;
  if (options.frame_step > 1) recall_frames.insert(sampled.begin(), sampled.end());
  for (const LabelledCandidate& c : result.candidates) {
    if (c.correct && (recall_frames.empty() || recall_frames.count(c.candidate.query_frame))) {
      result.gt_query_frames.insert(c.candidate.query_frame);
    }
  }
  result.detectors = ComputeLoopMetrics(result.candidates, result.gt_query_frames, recall_frames, options);
  if (!query_frames.empty()) {
    // Only sampled ones: an unsampled frame's own loops are not known.
    std::set<int> sampled_query_frames;
    for (const int frame : query_frames) {
      if (result.gt.SampleIndex(frame) >= 0) sampled_query_frames.insert(frame);
    }
    result.sampled_query_frames = static_cast<int>(sampled_query_frames.size());
    for (const int frame : result.gt_query_frames) {
      if (sampled_query_frames.count(frame)) result.query_frame_gt_frames.insert(frame);
    }
    // An empty recall set means "every frame" to the metrics; no sampled query frame is none.
    if (!sampled_query_frames.empty()) {
      result.query_frame_detectors =
          ComputeLoopMetrics(result.candidates, result.query_frame_gt_frames, sampled_query_frames, options);
    }
  }
  result.gt_queries = GroundTruthQueries(result.gt, track, dataset.groundtruth(), options, result.candidates);
  return result;
}

}  // namespace loopbench::eval
