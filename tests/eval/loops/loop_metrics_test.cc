#include "eval/loops/loop_metrics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "eval/loops/ground_truth_loops.h"
#include "eval/loops/loop_evaluation.h"
#include "eval/oracle/dataset_frames.h"
#include "slam/io/error.h"
#include "tests/eval/box_room_dataset.h"
#include "tests/testing/paths.h"

namespace loopbench::eval {
namespace {

LoopCandidate Candidate(int query, int match, const std::string& detector, double score, bool accepted) {
  return {query, match, detector, score, true, accepted, 30};
}

// Planted on the box room (24 frames a lap, 2 laps): (i, i - 24) is the same view (a ground-truth
// loop; 26 query frames have one: 22 ... 47); (i, i - 12) looks the other way (overlap 0); (26, 25) overlaps but is 0.5 s apart.
std::vector<LoopCandidate> PlantedCandidates() {
  return {
      Candidate(24, 0, "vote", 0.9, true),    Candidate(30, 6, "vote", 0.8, true),
      Candidate(36, 12, "vote", 0.7, true),   Candidate(35, 23, "vote", 0.6, true),   // wrong: opposite view
      Candidate(26, 25, "vote", 0.55, false),  // wrong: too close in time; scored, not accepted
      Candidate(40, 16, "vote", 0.5, true),
      Candidate(47, 23, "bow", 2.0, true),    Candidate(47, 23, "bow", 1.0, false),   // a duplicate pair
      Candidate(30, 6, "bow", 1.5, true),     Candidate(44, 20, "bow", 1.2, true),
      Candidate(45, 33, "bow", 1.1, true),    // wrong: opposite view
  };
}

class BoxRoomLoops : public ::testing::Test {
 protected:
  void SetUp() override {
    folder_ = scratch_.path() / "dataset";
    room_.Write(folder_);
  }
  loopbench::testing::ScratchDir scratch_;
  eval::testing::BoxRoom room_;
  std::filesystem::path folder_;
};

const DetectorMetrics& Find(const std::vector<DetectorMetrics>& all, const std::string& name) {
  for (const DetectorMetrics& d : all) {
    if (d.detector == name) return d;
  }
  throw std::runtime_error("no detector " + name);
}

TEST_F(BoxRoomLoops, GroundTruthIsTheSecondLapAndTheEndOfTheFirst) {
  const io::Dataset dataset = io::Dataset::Open(folder_);
  const LoopEvaluation e = EvaluateLoops(dataset, {}, {});
  ASSERT_EQ(e.gt.frames.size(), 48u);
  EXPECT_FLOAT_EQ(e.gt.overlap.at<float>(30, 6), 1.0f);  // the same view
  EXPECT_FLOAT_EQ(e.gt.overlap.at<float>(35, 23), 0.0f);  // opposite views
  // The first lap closes too: frames 22 and 23 look within 30 deg of frames 0 and 1, over 5 s and
  // 2 m of path before; 45 deg apart (21 vs 0) the views share less than 0.3.
  EXPECT_GT(e.gt.overlap.at<float>(22, 0), 0.32f);
  EXPECT_LT(e.gt.overlap.at<float>(21, 0), 0.28f);
  EXPECT_EQ(e.gt.gt_query_frames, 26);
  for (int k = 0; k < 48; ++k) EXPECT_EQ(e.gt.query_has_loop[k], k >= 22) << k;
  EXPECT_EQ(e.gt_query_frames.size(), 26u);
}

TEST_F(BoxRoomLoops, PlantedDetectionsGiveExactPrecisionAndRecall) {
  const io::Dataset dataset = io::Dataset::Open(folder_);
  const std::vector<LoopCandidate> candidates = PlantedCandidates();
  const LoopEvaluation e = EvaluateLoops(dataset, candidates, {});
  const std::vector<bool> expected_labels = {true, true, true, false, false, true, true, true, true, true, false};
  ASSERT_EQ(e.candidates.size(), expected_labels.size());
  for (std::size_t k = 0; k < expected_labels.size(); ++k) EXPECT_EQ(e.candidates[k].correct, expected_labels[k]) << k;

  ASSERT_EQ(e.detectors.size(), 3u);  // bow, vote, all
  const DetectorMetrics& vote = Find(e.detectors, "vote");
  EXPECT_EQ(vote.detections, 5);
  EXPECT_EQ(vote.true_positives, 4);
  EXPECT_EQ(vote.gt_query_frames, 26);
  EXPECT_DOUBLE_EQ(*vote.precision, 0.8);
  EXPECT_DOUBLE_EQ(*vote.recall, 4.0 / 26);
  // Sweep: 0.9 c, 0.8 c, 0.7 c, 0.6 w, 0.55 w, 0.5 c -> 100 % precision up to 3 detections.
  EXPECT_DOUBLE_EQ(*vote.recall_at_100_precision, 3.0 / 26);
  ASSERT_EQ(vote.pr_curve.size(), 6u);
  EXPECT_DOUBLE_EQ(vote.pr_curve[4].precision, 3.0 / 5);
  EXPECT_DOUBLE_EQ(vote.pr_curve[5].recall, 4.0 / 26);

  const DetectorMetrics& bow = Find(e.detectors, "bow");
  EXPECT_EQ(bow.detections, 4);  // (47, 23) counted once
  EXPECT_EQ(bow.true_positives, 3);
  EXPECT_DOUBLE_EQ(*bow.precision, 0.75);
  EXPECT_DOUBLE_EQ(*bow.recall, 3.0 / 26);
  EXPECT_DOUBLE_EQ(*bow.recall_at_100_precision, 3.0 / 26);  // 2.0 c, 1.5 c, 1.2 c, 1.1 w

  const DetectorMetrics& all = Find(e.detectors, "all");
  EXPECT_EQ(all.detector, e.detectors.back().detector);
  EXPECT_EQ(all.detections, 8);  // union of accepted pairs: (30, 6) from both counts once
  EXPECT_EQ(all.true_positives, 6);
  EXPECT_DOUBLE_EQ(*all.precision, 0.75);
  EXPECT_DOUBLE_EQ(*all.recall, 6.0 / 26);
}

TEST_F(BoxRoomLoops, OptionsChangeTheGroundTruth) {
  const io::Dataset dataset = io::Dataset::Open(folder_);
  LoopGroundTruthOptions options;
  options.min_time_s = 0;          // now (26, 25) meets DESIGN.md's criteria: overlap >= 0.3 ...
  options.min_path_distance_m = 0; // ... and any distance
  const LoopEvaluation continuous = EvaluateLoops(dataset, {Candidate(26, 25, "vote", 1, true)}, options);
  // ... but no frame between them lost sight of 25: a continuous view, neither right nor wrong.
  EXPECT_FALSE(continuous.candidates[0].correct);
  EXPECT_TRUE(continuous.candidates[0].continuous_view);
  EXPECT_EQ(Find(continuous.detectors, "vote").detections, 0);
  EXPECT_EQ(Find(continuous.detectors, "vote").continuous_view_detections, 1);
  EXPECT_EQ(continuous.gt.gt_query_frames, 26);  // the same loops as with the defaults
  options.require_view_loss = false;  // DESIGN.md's definition as written
  const LoopEvaluation e = EvaluateLoops(dataset, {Candidate(26, 25, "vote", 1, true)}, options);
  EXPECT_TRUE(e.candidates[0].correct);
  EXPECT_FALSE(e.candidates[0].continuous_view);
  EXPECT_EQ(e.gt.gt_query_frames, 47);  // every frame after the first overlaps its predecessor
  EXPECT_EQ(e.gt.continuous_view_pairs, 0);
  options.min_overlap = 1.01;
  EXPECT_THROW(options.Check(), InputError);
}

TEST_F(BoxRoomLoops, FrameStepSamplesTheRecallFrames) {
  const io::Dataset dataset = io::Dataset::Open(folder_);
  LoopGroundTruthOptions options;
  options.frame_step = 2;
  const LoopEvaluation e = EvaluateLoops(dataset, PlantedCandidates(), options);
  EXPECT_EQ(e.gt.frames.size(), 24u);
  EXPECT_EQ(e.gt.gt_query_frames, 13);  // frame 22 and the even frames of lap 2
  // Labels stay exact for pairs outside the sample (35, 23), (47, 23), (45, 33).
  EXPECT_FALSE(e.candidates[3].correct);
  EXPECT_TRUE(e.candidates[6].correct);
  const DetectorMetrics& vote = Find(e.detectors, "vote");
  EXPECT_DOUBLE_EQ(*vote.precision, 0.8);
  EXPECT_DOUBLE_EQ(*vote.recall, 4.0 / 13);  // 24, 30, 36, 40 are all sampled
  const DetectorMetrics& bow = Find(e.detectors, "bow");
  EXPECT_DOUBLE_EQ(*bow.recall, 2.0 / 13);   // 47 is not sampled; 30 and 44 are
}

TEST(LoopMetrics, EmptyInputsGiveNullsNotZeros) {
  const std::vector<DetectorMetrics> none = ComputeLoopMetrics({}, {});
  ASSERT_EQ(none.size(), 1u);
  EXPECT_FALSE(none[0].precision.has_value());
  EXPECT_FALSE(none[0].recall.has_value());
  EXPECT_FALSE(none[0].recall_at_100_precision.has_value());
  const std::vector<DetectorMetrics> some = ComputeLoopMetrics({{Candidate(9, 1, "vote", 1, true), false}}, {9});
  EXPECT_DOUBLE_EQ(*some[0].precision, 0.0);
  EXPECT_DOUBLE_EQ(*some[0].recall, 0.0);
  EXPECT_DOUBLE_EQ(*some[0].recall_at_100_precision, 0.0);
  const nlohmann::json json = LoopMetricsJson(none[0]);
  EXPECT_TRUE(json["precision"].is_null());
  for (const char* key : {"precision", "recall", "recall_at_100_precision", "detections", "true_positives", "gt_query_frames"}) {
    EXPECT_TRUE(json.contains(key)) << key;
  }
}

// A candidate labelled by hand, with the pose error eval would have computed from match_from_query.
LabelledCandidate WithPose(LoopCandidate c, bool correct, std::optional<double> error_m, std::optional<double> error_deg) {
  LabelledCandidate l{std::move(c), correct};
  l.pose_error_m = error_m;
  l.pose_error_deg = error_deg;
  return l;
}

TEST(LoopMetrics, LoopPoseCountsPosesWithinToleranceOfTrueLoops) {
  const std::vector<LabelledCandidate> candidates = {
      WithPose(Candidate(30, 6, "vote", 0.9, true), true, 0.1, 2.0),    // a true loop, a good pose
      WithPose(Candidate(31, 7, "vote", 0.8, true), true, 3.0, 1.0),    // a true loop, its pose 3 m off
      WithPose(Candidate(35, 23, "vote", 0.7, true), false, 0.2, 4.0),  // a false loop, a good pose
      WithPose(Candidate(40, 16, "vote", 0.6, true), true, std::nullopt, std::nullopt),  // no pose
      WithPose(Candidate(41, 17, "bow", 1.0, true), true, std::nullopt, std::nullopt),   // a detector without poses
  };
  const std::set<int> gt_query_frames = {30, 31, 40, 41};
  const std::vector<DetectorMetrics> metrics = ComputeLoopMetrics(candidates, gt_query_frames);
  const DetectorMetrics& vote = Find(metrics, "vote");
  EXPECT_EQ(vote.detections, 4);
  EXPECT_EQ(vote.true_positives, 3);  // the pose does not change the labels
  ASSERT_TRUE(vote.loop_pose.has_value());
  const LoopPoseMetrics& pose = *vote.loop_pose;
  EXPECT_EQ(pose.detections_with_pose, 3);
  EXPECT_EQ(pose.within_tolerance, 2);  // (30, 6) and (35, 23)
  EXPECT_EQ(pose.true_positives_within_tolerance, 1);
  EXPECT_DOUBLE_EQ(pose.precision_with_pose, 1.0 / 3);
  EXPECT_EQ(pose.detected_query_frames_with_pose, 1);
  EXPECT_DOUBLE_EQ(*pose.recall_with_pose, 1.0 / 4);
  // Nearest rank over {0.1, 0.2, 3.0} m and {1, 2, 4} deg: p50 = the 2nd, p90 = the 3rd (ceil(2.7)).
  EXPECT_DOUBLE_EQ(pose.translation_error_m.median, 0.2);
  EXPECT_DOUBLE_EQ(pose.translation_error_m.p90, 3.0);
  EXPECT_DOUBLE_EQ(pose.translation_error_m.max, 3.0);
  EXPECT_DOUBLE_EQ(pose.rotation_error_deg.median, 2.0);
  EXPECT_DOUBLE_EQ(pose.rotation_error_deg.p90, 4.0);
  EXPECT_DOUBLE_EQ(pose.rotation_error_deg.max, 4.0);
  const nlohmann::json json = LoopMetricsJson(vote)["loop_pose"];
  EXPECT_EQ(json["detections_with_pose"], 3);
  EXPECT_EQ(json["within_tolerance"], 2);
  EXPECT_EQ(json["true_positives_within_tolerance"], 1);
  EXPECT_DOUBLE_EQ(json["precision_with_pose"].get<double>(), 1.0 / 3);
  EXPECT_DOUBLE_EQ(json["recall_with_pose"].get<double>(), 0.25);
  EXPECT_DOUBLE_EQ(json["translation_error_m"]["median"].get<double>(), 0.2);
  EXPECT_DOUBLE_EQ(json["rotation_error_deg"]["p90"].get<double>(), 4.0);

  const DetectorMetrics& bow = Find(metrics, "bow");
  EXPECT_EQ(bow.detections, 1);
  EXPECT_FALSE(bow.loop_pose.has_value());
  EXPECT_TRUE(LoopMetricsJson(bow).contains("loop_pose"));
  EXPECT_TRUE(LoopMetricsJson(bow)["loop_pose"].is_null());
  const DetectorMetrics& all = Find(metrics, "all");
  ASSERT_TRUE(all.loop_pose.has_value());
  EXPECT_EQ(all.loop_pose->detections_with_pose, 3);

  // A wider translation tolerance takes the 3 m pose in; the labels and precision stay.
  LoopGroundTruthOptions wide;
  wide.pose_max_error_m = 5;
  const DetectorMetrics wide_vote = Find(ComputeLoopMetrics(candidates, gt_query_frames, {}, wide), "vote");
  EXPECT_EQ(wide_vote.loop_pose->true_positives_within_tolerance, 2);
  EXPECT_DOUBLE_EQ(*wide_vote.loop_pose->recall_with_pose, 2.0 / 4);
  EXPECT_DOUBLE_EQ(*wide_vote.precision, *vote.precision);
}

TEST(LoopMetrics, LoopPoseTakesTheFirstAcceptedCopyAndBothTolerances) {
  const std::vector<LabelledCandidate> candidates = {
      WithPose(Candidate(30, 6, "vote", 0.9, false), true, 7.0, 50.0),  // not accepted: not the pair's pose
      WithPose(Candidate(30, 6, "vote", 0.5, true), true, 0.1, 1.0),    // the first accepted copy
      WithPose(Candidate(30, 6, "vote", 0.7, true), true, 6.0, 40.0),   // a later accepted copy
      WithPose(Candidate(31, 7, "vote", 0.8, true), true, 0.05, 12.0),  // within 1 m, beyond 10 deg
      WithPose(Candidate(32, 8, "vote", 0.8, false), true, 0.05, 1.0),  // not accepted: no detection
  };
  const DetectorMetrics vote = Find(ComputeLoopMetrics(candidates, {30, 31, 32}), "vote");
  EXPECT_EQ(vote.detections, 2);
  ASSERT_TRUE(vote.loop_pose.has_value());
  EXPECT_EQ(vote.loop_pose->detections_with_pose, 2);
  EXPECT_EQ(vote.loop_pose->within_tolerance, 1);
  EXPECT_EQ(vote.loop_pose->true_positives_within_tolerance, 1);
  EXPECT_DOUBLE_EQ(vote.loop_pose->translation_error_m.max, 0.1);
  EXPECT_DOUBLE_EQ(vote.loop_pose->translation_error_m.median, 0.05);  // the lower of two
  EXPECT_DOUBLE_EQ(vote.loop_pose->rotation_error_deg.p90, 12.0);      // ceil(1.8) = the 2nd
  // A detector whose accepted pairs carry no pose, and no candidates at all: null, not zeros.
  EXPECT_FALSE(ComputeLoopMetrics({{Candidate(9, 1, "vote", 1, true), true}}, {9})[0].loop_pose.has_value());
  EXPECT_TRUE(LoopMetricsJson(ComputeLoopMetrics({}, {})[0])["loop_pose"].is_null());
}

TEST(LoopMetrics, PoseTolerancesMustBePositiveAndFinite) {
  for (const double bad : {0.0, -1.0, std::nan(""), std::numeric_limits<double>::infinity()}) {
    LoopGroundTruthOptions options;
    options.pose_max_error_m = bad;
    try {
      options.Check();
      ADD_FAILURE() << "accepted pose_max_error_m " << bad;
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), "loops.pose_max_error_m");
    }
    options = {};
    options.pose_max_error_deg = bad;
    try {
      options.Check();
      ADD_FAILURE() << "accepted pose_max_error_deg " << bad;
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), "loops.pose_max_error_deg");
    }
  }
  EXPECT_NO_THROW(LoopGroundTruthOptions().Check());
}

TEST(LoopMetrics, TiedScoresShareOneThreshold) {
  const std::vector<DetectorMetrics> m = ComputeLoopMetrics(
      {{Candidate(9, 1, "vote", 1, true), true}, {Candidate(8, 1, "vote", 1, true), false}}, {9});
  ASSERT_EQ(m[0].pr_curve.size(), 1u);
  EXPECT_DOUBLE_EQ(m[0].pr_curve[0].precision, 0.5);
  EXPECT_DOUBLE_EQ(*m[0].recall_at_100_precision, 0.0);
}

}  // namespace
}  // namespace loopbench::eval
