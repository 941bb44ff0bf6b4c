// GroundTruthQueries: the best and the easiest partner of each ground-truth query frame, its view
// change class, and the recall per class.
#include "eval/loops/ground_truth_queries.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "slam/io/error.h"

namespace loopbench::eval {
namespace {

// A camera at (x, 0, z) turned by yaw_deg about the vertical axis.
io::StampedPose PoseAt(int frame, double x_m, double z_m, double yaw_deg) {
  const Eigen::Quaterniond rotation(Eigen::AngleAxisd(yaw_deg * M_PI / 180.0, Eigen::Vector3d::UnitY()));
  return {static_cast<std::int64_t>(frame) * 100'000'000, geometry::Rigid3d(rotation, Eigen::Vector3d(x_m, 0, z_m))};
}

class GroundTruthQueriesTest : public ::testing::Test {
 protected:
  void SetUp() override {
    // Frames 0, 100, 200, 300 sampled out of 301 at 10 Hz and 0.4 m/s: every pair is 10 s and
    // 4 m of path apart, so the overlap alone decides which pairs are loops (no sampled frame lies
    // between 0 and 100 to lose sight of 0, so the view-loss criterion is off: view_loss_test.cc).
    options_.require_view_loss = false;
    for (int f = 0; f <= 300; ++f) {
      track_.time_s.push_back(0.1 * f);
      track_.path_m.push_back(0.04 * f);
      groundtruth_.push_back(PoseAt(f, 0, 0, 0));
    }
    groundtruth_[100] = PoseAt(100, 3.2, 0, 90);    // 3.2 m and 90 deg from frame 0: far
    groundtruth_[200] = PoseAt(200, 3.2, 1.5, 95);  // 1.5 m and 5 deg from frame 100: moderate
    groundtruth_[300] = PoseAt(300, 0.5, 0, 10);    // 0.5 m and 10 deg from frame 0: near
    cv::Mat overlap = cv::Mat::zeros(4, 4, CV_32FC1);
    overlap.at<float>(1, 0) = 0.4f;  // 100 - 0
    overlap.at<float>(2, 1) = 0.6f;  // 200 - 100
    overlap.at<float>(3, 0) = 0.5f;  // 300 - 0
    overlap.at<float>(3, 1) = 0.9f;  // 300 - 100: the best partner, 2.7 m and 80 deg away
    overlap.at<float>(3, 2) = 0.2f;  // 300 - 200: not a loop
    gt_ = GroundTruthFromOverlap(overlap, {0, 100, 200, 300}, track_, options_);
  }
  FrameTrack track_;
  io::StampedTrajectory groundtruth_;
  LoopGroundTruthOptions options_;
  GroundTruthLoops gt_;
};

TEST_F(GroundTruthQueriesTest, BestAndEasiestPartnerAndClass) {
  const LoopCandidate accepted{300, 100, "sequence", 1, true, true, 20};
  const LoopCandidate rejected{200, 100, "sequence", 1, true, false, 20};
  const auto queries = GroundTruthQueries(gt_, track_, groundtruth_, options_, {{accepted, true, 0.9}, {rejected, true, 0.6}});
  ASSERT_EQ(queries.size(), 3u);
  EXPECT_EQ(queries[0].frame, 100);
  EXPECT_EQ(queries[0].easiest_match_frame, 0);
  EXPECT_NEAR(queries[0].easiest_distance_m, 3.2, 1e-9);
  EXPECT_NEAR(queries[0].easiest_angle_deg, 90, 1e-6);
  EXPECT_EQ(queries[0].view_change, ViewChange::kFar);

  EXPECT_EQ(queries[1].frame, 200);
  EXPECT_EQ(queries[1].easiest_match_frame, 100);
  EXPECT_NEAR(queries[1].easiest_angle_deg, 5, 1e-6);
  EXPECT_NEAR(queries[1].easiest_distance_m, 1.5, 1e-9);
  EXPECT_EQ(queries[1].view_change, ViewChange::kModerate);
  EXPECT_TRUE(queries[1].detected);
  EXPECT_FALSE(queries[1].accepted);

  EXPECT_EQ(queries[2].frame, 300);
  EXPECT_EQ(queries[2].partners, 2);
  EXPECT_EQ(queries[2].best_match_frame, 100);  // most overlap ...
  EXPECT_EQ(queries[2].easiest_match_frame, 0);  // ... but frame 0 is the easier view
  EXPECT_NEAR(queries[2].easiest_distance_m, 0.5, 1e-9);
  EXPECT_NEAR(queries[2].easiest_angle_deg, 10, 1e-6);
  EXPECT_EQ(queries[2].view_change, ViewChange::kNear);
  EXPECT_TRUE(queries[2].accepted);

  const auto recall = RecallByViewChange(queries);
  ASSERT_EQ(recall.size(), 3u);
  EXPECT_EQ(recall[0].view_change, ViewChange::kNear);
  EXPECT_EQ(recall[0].gt_query_frames, 1);
  EXPECT_EQ(recall[0].accepted_frames, 1);
  EXPECT_EQ(recall[1].gt_query_frames, 1);
  EXPECT_EQ(recall[1].accepted_frames, 0);
  EXPECT_EQ(recall[2].gt_query_frames, 1);
  const nlohmann::json json = RecallByViewChangeJson(recall, options_);
  EXPECT_DOUBLE_EQ(json["near"]["recall"].get<double>(), 1.0);
  EXPECT_DOUBLE_EQ(json["moderate"]["recall"].get<double>(), 0.0);

  const std::string csv = GroundTruthQueriesCsv(queries);
  EXPECT_EQ(csv.substr(0, csv.find('\n')),
            "frame,best_match_frame,best_overlap,partners,detected,accepted,easiest_match_frame,easiest_distance_m,"
            "easiest_angle_deg,view_change");
  EXPECT_NE(csv.find("\n300,100,0.9000,2,1,1,0,0.500,10.00,near\n"), std::string::npos) << csv;
}

TEST_F(GroundTruthQueriesTest, TheNearBoundsSetTheClasses) {
  // Frame 300's easiest partner (0.5 m, 10 deg) is moderate when "near" means 0.3 m and 20 deg,
  // and far at 0.2 m.
  options_.view_near_distance_m = 0.3;
  EXPECT_EQ(GroundTruthQueries(gt_, track_, groundtruth_, options_, {}).back().view_change, ViewChange::kModerate);
  options_.view_near_distance_m = 0.2;
  EXPECT_EQ(GroundTruthQueries(gt_, track_, groundtruth_, options_, {}).back().view_change, ViewChange::kFar);
  options_.view_near_distance_m = 0;
  EXPECT_THROW(options_.Check(), loopbench::InputError);
  options_.view_near_distance_m = 1;
  options_.view_near_angle_deg = 200;
  EXPECT_THROW(options_.Check(), loopbench::InputError);
}

}  // namespace
}  // namespace loopbench::eval
