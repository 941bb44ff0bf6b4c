// LoopGroundTruthOptions::require_view_loss: a pair is a loop only when the camera lost sight of
// the match's view between the two frames; one that never did is a continuous view, left out of
// precision, recall and the PR curve.
#include <gtest/gtest.h>

#include "eval/loops/ground_truth_loops.h"
#include "eval/loops/loop_metrics.h"

namespace loopbench::eval {
namespace {

// Frames 0, 100, ..., 500 sampled out of 501 at 10 Hz and 0.4 m/s: every pair is 10 s and 4 m
// apart, so overlap and view loss alone decide. Frames 100 and 200 drive on towards the wall
// frame 0 faces (they see part of its view); 300 turns away; 400 comes back to it.
class ViewLossTest : public ::testing::Test {
 protected:
  void SetUp() override {
    for (int f = 0; f <= 500; ++f) {
      track_.time_s.push_back(0.1 * f);
      track_.path_m.push_back(0.04 * f);
    }
    overlap_ = cv::Mat::zeros(6, 6, CV_32FC1);
    overlap_.at<float>(1, 0) = 0.9f;  // 100 in 0
    overlap_.at<float>(2, 0) = 0.8f;  // 200 in 0
    overlap_.at<float>(2, 1) = 0.9f;  // 200 in 100
    overlap_.at<float>(3, 0) = 0.1f;  // 300 looks away: the view of 0 (and of 100, 200) is lost
    overlap_.at<float>(4, 0) = 0.7f;  // 400 returns to 0's view ...
    overlap_.at<float>(4, 2) = 0.5f;  // ... and to 200's
    overlap_.at<float>(5, 4) = 0.6f;  // 500 drives on from 400: a continuous view again
  }
  FrameTrack track_;
  cv::Mat overlap_;
  LoopGroundTruthOptions options_;
};

TEST_F(ViewLossTest, ALoopNeedsTheViewLostBetween) {
  const GroundTruthLoops gt = GroundTruthFromOverlap(overlap_.clone(), {0, 100, 200, 300, 400, 500}, track_, options_);
  ASSERT_EQ(gt.view_left_at.size(), 6u);
  EXPECT_EQ(gt.view_left_at[0], 300);  // 100 and 200 still overlap 0 by >= 0.3
  EXPECT_EQ(gt.view_left_at[1], 300);
  EXPECT_EQ(gt.view_left_at[4], kViewNeverLeft);  // 500 still sees it, and nothing comes after
  EXPECT_EQ(gt.SampledLabel(track_, 1, 0, options_), LoopLabel::kContinuousView);
  EXPECT_EQ(gt.SampledLabel(track_, 2, 0, options_), LoopLabel::kContinuousView);
  EXPECT_EQ(gt.SampledLabel(track_, 3, 0, options_), LoopLabel::kNotLoop);
  EXPECT_EQ(gt.SampledLabel(track_, 4, 0, options_), LoopLabel::kLoop);
  EXPECT_EQ(gt.SampledLabel(track_, 4, 2, options_), LoopLabel::kLoop);
  EXPECT_EQ(gt.SampledLabel(track_, 5, 4, options_), LoopLabel::kContinuousView);
  EXPECT_EQ(gt.query_has_loop, (std::vector<bool>{false, false, false, false, true, false}));
  EXPECT_EQ(gt.gt_query_frames, 1);
  EXPECT_EQ(gt.gt_loop_pairs, 2);
  EXPECT_EQ(gt.continuous_view_pairs, 4);  // (100, 0), (200, 0), (200, 100), (500, 400)
}

TEST_F(ViewLossTest, OffGivesDesignsDefinition) {
  options_.require_view_loss = false;
  const GroundTruthLoops gt = GroundTruthFromOverlap(overlap_.clone(), {0, 100, 200, 300, 400, 500}, track_, options_);
  EXPECT_EQ(gt.SampledLabel(track_, 1, 0, options_), LoopLabel::kLoop);
  EXPECT_EQ(gt.SampledLabel(track_, 3, 0, options_), LoopLabel::kNotLoop);
  EXPECT_EQ(gt.query_has_loop, (std::vector<bool>{false, true, true, false, true, true}));
  EXPECT_EQ(gt.gt_loop_pairs, 6);
  EXPECT_EQ(gt.continuous_view_pairs, 0);
}

TEST_F(ViewLossTest, TheLossIsJudgedWithTheLoopsOwnOverlapThreshold) {
  options_.min_overlap = 0.05;  // now 300 (0.1 of it in 0) still sees 0's view: lost only at 500
  const GroundTruthLoops gt = GroundTruthFromOverlap(overlap_.clone(), {0, 100, 200, 300, 400, 500}, track_, options_);
  EXPECT_EQ(gt.view_left_at[0], 500);
  EXPECT_EQ(gt.SampledLabel(track_, 4, 0, options_), LoopLabel::kContinuousView);
  EXPECT_EQ(gt.SampledLabel(track_, 3, 0, options_), LoopLabel::kContinuousView);
  EXPECT_EQ(FirstViewLoss(gt.frames.begin(), gt.frames.end(), [](int frame) { return frame == 200 ? 0.0 : 1.0; }, options_),
            200);
}

TEST(ViewLossMetrics, ContinuousViewsAreNeitherRightNorWrong) {
  const auto labelled = [](int query, int match, double score, bool correct, bool continuous_view) {
    LabelledCandidate l{{query, match, "vote", score, true, true, 30}, correct};
    l.continuous_view = continuous_view;
    return l;
  };
  const std::vector<LabelledCandidate> candidates = {
      labelled(400, 0, 0.9, true, false),
      labelled(200, 0, 0.8, false, true),   // a continuous view, scored above a false loop
      labelled(300, 0, 0.7, false, false),  // false
  };
  const DetectorMetrics& vote = ComputeLoopMetrics(candidates, {400})[0];
  EXPECT_EQ(vote.detections, 2);
  EXPECT_EQ(vote.true_positives, 1);
  EXPECT_EQ(vote.continuous_view_detections, 1);
  EXPECT_EQ(vote.candidates, 2);
  EXPECT_DOUBLE_EQ(*vote.precision, 0.5);
  ASSERT_EQ(vote.pr_curve.size(), 2u);  // the continuous view is no point of the curve
  EXPECT_EQ(vote.pr_curve[1].detections, 2);
  EXPECT_DOUBLE_EQ(*vote.recall_at_100_precision, 1.0);
  EXPECT_EQ(LoopMetricsJson(vote)["continuous_view_detections"], 1);
}

}  // namespace
}  // namespace loopbench::eval
