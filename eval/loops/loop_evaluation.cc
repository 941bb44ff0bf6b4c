#include "eval/loops/loop_evaluation.h"

#include <map>

#include "eval/loops/loop_pose_error.h"
#include "eval/oracle/dataset_frames.h"

namespace loopbench::eval {

LoopEvaluation EvaluateLoops(const io::Dataset& dataset, const std::vector<LoopCandidate>& candidates,
                             const LoopGroundTruthOptions& options) {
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
  struct Label {
    bool correct;
    float overlap;
  };
  std::map<std::pair<int, int>, Label> labels;
  for (const LoopCandidate& c : candidates) {
    const auto key = std::make_pair(c.query_frame, c.match_frame);
    auto it = labels.find(key);
    if (it == labels.end()) {
      const int a = result.gt.SampleIndex(c.query_frame), b = result.gt.SampleIndex(c.match_frame);
      // The matrix holds float overlaps: compare the on-demand value in float too, so a pair gets
      // the same label whichever way it was computed.
      const float overlap = a >= 0 && b >= 0
                                ? result.gt.overlap.at<float>(a, b)
                                : static_cast<float>(Overlap(oracle, frame_of(c.query_frame), frame_of(c.match_frame), options.overlap));
      it = labels.emplace(key, Label{IsGroundTruthLoop(track, c.query_frame, c.match_frame, overlap, options), overlap})
               .first;
    }
    LabelledCandidate labelled{c, it->second.correct, it->second.overlap};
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
  result.gt_queries = GroundTruthQueries(result.gt, track, dataset.groundtruth(), options, result.candidates);
  return result;
}

}  // namespace loopbench::eval
