// loopbench-slam match and match-bench end to end: the files they write and what they print.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <set>
#include <string>

#include "slam/io/image_io.h"
#include "tests/slam/loop/synthetic_images.h"
#include "tests/testing/paths.h"
#include "tests/testing/run_tool.h"

namespace loopbench::slam {
namespace {

namespace fs = std::filesystem;
using loopbench::testing::BinaryDir;
using loopbench::testing::ScratchDir;

testing::CommandResult RunSlam(const std::string& arguments, const fs::path& scratch) {
  return testing::RunTool(BinaryDir() / "slam" / "loopbench-slam", arguments, scratch);
}

std::vector<std::string> Lines(const fs::path& file) {
  std::ifstream in(file);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

// A textured image and the same turned by 10 degrees and scaled by 1.1.
void WritePair(const fs::path& folder) {
  const cv::Mat a = loop::testing::TexturedImage(320, 240, 7);
  io::WritePngAtomic(folder / "a.png", a);
  io::WritePngAtomic(folder / "b.png", loop::testing::Warp(a, loop::testing::ViewChange(320, 240, 10, 1.1, 0)));
}

TEST(MatchCli, WritesMatchesCirclesAndAPictureAndPrintsTheTime) {
  ScratchDir scratch;
  WritePair(scratch.path());
  const fs::path folder = scratch.path();
  const auto result = RunSlam("match " + (folder / "a.png").string() + " " + (folder / "b.png").string() +
                                  " --method corner --out " + (folder / "m.csv").string() + " --circles " +
                                  (folder / "c.csv").string() + " --viz " + (folder / "v.png").string() +
                                  " --initial " + (folder / "i.csv").string() + " --corners " + (folder / "k.csv").string(),
                              folder);
  ASSERT_EQ(result.exit_code, 0) << result.err;
  EXPECT_NE(result.out.find("matching time: "), std::string::npos) << result.out;
  const std::vector<std::string> matches = Lines(folder / "m.csv");
  ASSERT_GE(matches.size(), 13u);  // header + at least min_matches (12)
  EXPECT_EQ(matches[0], "xa,ya,xb,yb,origin");
  const std::vector<std::string> circles = Lines(folder / "c.csv");
  ASSERT_GE(circles.size(), 2u);
  EXPECT_EQ(circles[0], "xa,ya,ra,xb,yb,rb,descriptor_distance,matches");
  int from_circles = 0;
  for (size_t k = 1; k < circles.size(); ++k) {
    double xa, ya, ra, xb, yb, rb, distance;
    int n = 0;
    ASSERT_EQ(std::sscanf(circles[k].c_str(), "%lf,%lf,%lf,%lf,%lf,%lf,%lf,%d", &xa, &ya, &ra, &xb, &yb, &rb, &distance, &n), 8)
        << circles[k];
    EXPECT_GT(rb / ra, 0.9);  // the view scales by 1.1 (radii of small circles are noisy)
    EXPECT_LT(rb / ra, 1.4);
    from_circles += n;
  }
  // Circle tracks are part of the matches; growth adds the rest.
  EXPECT_LE(from_circles, static_cast<int>(matches.size()) - 1);
  EXPECT_GT(fs::file_size(folder / "v.png"), 1000u);
  // Step 1's candidates: as many rows as the printed count, scores within [ncc_min_score, 1].
  const std::vector<std::string> initial = Lines(folder / "i.csv");
  ASSERT_GE(initial.size(), 4u);
  EXPECT_EQ(initial[0], "xa,ya,xb,yb,ncc");
  EXPECT_NE(result.out.find(std::to_string(initial.size() - 1) + " initial matches"), std::string::npos) << result.out;
  for (size_t k = 1; k < initial.size(); ++k) {
    double xa, ya, xb, yb, ncc;
    ASSERT_EQ(std::sscanf(initial[k].c_str(), "%lf,%lf,%lf,%lf,%lf", &xa, &ya, &xb, &yb, &ncc), 5) << initial[k];
    EXPECT_GE(ncc, 0.5);
    EXPECT_LE(ncc, 1.0 + 1e-6);
  }
  // Both images' corners: the printed counts, and every candidate's corners among them.
  const std::vector<std::string> corners = Lines(folder / "k.csv");
  ASSERT_GE(corners.size(), 2u);
  EXPECT_EQ(corners[0], "image,x,y");
  std::set<std::string> corner_rows(corners.begin() + 1, corners.end());
  const long count_a = std::count_if(corners.begin(), corners.end(), [](const std::string& r) { return r.rfind("a,", 0) == 0; });
  const long count_b = std::count_if(corners.begin(), corners.end(), [](const std::string& r) { return r.rfind("b,", 0) == 0; });
  EXPECT_EQ(count_a + count_b + 1, static_cast<long>(corners.size()));
  EXPECT_NE(result.out.find(std::to_string(count_a) + "/" + std::to_string(count_b) + " corners"), std::string::npos) << result.out;
  for (size_t k = 1; k < initial.size(); ++k) {
    double xa, ya, xb, yb, ncc;
    ASSERT_EQ(std::sscanf(initial[k].c_str(), "%lf,%lf,%lf,%lf,%lf", &xa, &ya, &xb, &yb, &ncc), 5) << initial[k];
    char corner_a[64], corner_b[64];  // both files print 3 decimals
    std::snprintf(corner_a, sizeof(corner_a), "a,%.3f,%.3f", xa, ya);
    std::snprintf(corner_b, sizeof(corner_b), "b,%.3f,%.3f", xb, yb);
    EXPECT_TRUE(corner_rows.count(corner_a)) << initial[k];
    EXPECT_TRUE(corner_rows.count(corner_b)) << initial[k];
  }
}

TEST(MatchCli, BenchTimesBothMethodsOnOneThreadAndPrintsTheRatio) {
  ScratchDir scratch;
  WritePair(scratch.path());
  const fs::path a = scratch.path() / "a.png", b = scratch.path() / "b.png";
  const auto result = RunSlam("match-bench --repeat 1 " + a.string() + " " + b.string() + " " + b.string() + " " + a.string(),
                              scratch.path());
  ASSERT_EQ(result.exit_code, 0) << result.err;
  EXPECT_NE(result.out.find("OpenCV threads: 1"), std::string::npos) << result.out;
  EXPECT_NE(result.out.find("pair 1 (320x240)"), std::string::npos) << result.out;
  EXPECT_NE(result.out.find("corner stages, mean per pair: corners "), std::string::npos) << result.out;
  EXPECT_NE(result.out.find("time ratio corner/sift = "), std::string::npos) << result.out;
  // An odd number of images is bad input: one line, exit 2.
  const auto odd = RunSlam("match-bench " + a.string(), scratch.path());
  EXPECT_EQ(odd.exit_code, 2);
}

}  // namespace
}  // namespace loopbench::slam
