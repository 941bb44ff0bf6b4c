// The loop, matching and lap plots of loopbench-eval; plain data in, PNG out (no metric code here).
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace loopbench::eval {

// Precision against recall, one point per score threshold (highest threshold first).
void PlotPrecisionRecall(const std::vector<double>& recall, const std::vector<double>& precision,
                         const std::string& detector, double recall_at_100_precision, const std::filesystem::path& png);

// The frame x frame overlap matrix (CV_32FC1 in [0, 1]) as an image: row = query frame i,
// column = frame j, TURBO colours from dark blue (0) to dark red (1), frame 0 at the top-left. A matrix larger
// than max_px is reduced by taking the maximum of each block (so a thin loop diagonal stays
// visible); a small one is enlarged with nearest-neighbour pixels.
void PlotOverlapMatrix(const cv::Mat& overlap, const std::filesystem::path& png, int max_px = 1000);

// Images a and b side by side (grey or BGR), a line per match: green when correct, red when not.
void PlotMatches(const cv::Mat& image_a, const cv::Mat& image_b, const std::vector<Eigen::Vector2d>& pixels_a,
                 const std::vector<Eigen::Vector2d>& pixels_b, const std::vector<bool>& correct,
                 const std::string& title, const std::filesystem::path& png);

// One bar per view change class (names[k]): the fraction accepted[k] / frames[k], labelled with
// both counts (loops_by_view_change).
void PlotRecallByViewChange(const std::vector<std::string>& names, const std::vector<int>& accepted,
                            const std::vector<int>& frames, const std::string& title, const std::filesystem::path& png);

// One bar per lap: the end-point error in metres.
void PlotLapErrors(const std::vector<double>& errors_m, const std::string& title, const std::filesystem::path& png);

}  // namespace loopbench::eval
