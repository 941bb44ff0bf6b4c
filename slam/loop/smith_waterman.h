// Sequence extraction of seed 001 ("Modified Smith-Waterman algorithm: dynamic programming,
// penalty terms avoid boxes, allow for curved lines (change in velocity), alpha term allows gaps;
// maximum H_ij = eta_AB, the maximal cumulative similarity").
//
// Rows are the later (query) images A, columns the earlier (matched) images B; only cells with
// i - j >= min_separation enter (a loop is between images far apart in time). With the cell score
//   s_ij = max(M_ij - match_offset, -gap_penalty)      (alpha: an unmatched pair costs at most alpha)
// the recursion over predecessors at (di, dj) is
//   H_ij = max(0, H_{i-1,j-1} + s_ij,                                   one-to-one (both move)
//                 H_{i-1,j-2} + s_ij - speed_penalty,                   B faster: curved line
//                 H_{i-2,j-1} + s_ij - speed_penalty,                   A faster
//                 H_{i-1,j} - stop_penalty,                             B stopped: one-to-many
//                 H_{i,j-1} - stop_penalty)                             A stopped
// A one-to-many step earns no similarity, only its penalty, so a box (one image similar to many)
// accumulates no more than its diagonal: a streak of the same length. A path may cross at most
// max_gap consecutive non-scoring cells. With `reverse`
// the column steps are mirrored (j + 1 instead of j - 1): a place revisited in the opposite direction.
#pragma once

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

namespace loopbench::loop {

struct SequenceOptions {
  // Subtracted from every (cleaned) similarity: unrelated pairs must score below zero so that
  // streaks stand out and random alignments die out. Measured on office_320 (corridor
  // vocabulary): 0.05 lets shuffled matrices align (null Gumbel location 3.9) and recall at 100 %
  // precision is 0.32; 0.1 brings the null to 0.55 and recall to 0.67; 0.15 and 0.2 cut real
  // streaks short (0.54, 0.34).
  double match_offset = 0.1;
  // alpha: the most a single unmatched pair costs inside a sequence (gaps: occlusion, blur).
  double gap_penalty = 0.05;
  // Consecutive non-scoring cells (below match_offset, or one-to-many steps) a sequence may
  // cross: alpha lets it bridge an occluded image or two, not run on to an unrelated streak or box.
  int max_gap = 3;
  // Extra cost of a (1, 2) or (2, 1) step: a change of speed between the two traversals.
  double speed_penalty = 0.02;
  // Extra cost of a (1, 0) or (0, 1) step: one image matched to several (boxes, a stopped vehicle).
  double stop_penalty = 0.1;
  // Cells with i - j below this (in matrix rows) are not loops and score nothing.
  int min_separation = 10;
  // Sequences covering fewer pairs than this are dropped.
  int min_length = 3;
  // Sequences extracted at most (each one's cells are blocked before the next search). Five laps
  // give up to ten lap-against-lap streaks, each split where the views differ: 20 left streaks
  // unsearched on office_320; the search stops earlier when no cell scores.
  int max_sequences = 100;
  // Cells within this distance (rows/columns) of an extracted sequence are blocked too, so the
  // next search does not find the same streak shifted by one.
  int block_radius = 2;
  // Also search anti-diagonal streaks (revisits in the opposite direction).
  bool reverse = true;

  void Check() const;
};

// Path "loop.appearance.sequence"; null keeps defaults; unknown keys are errors; checked.
SequenceOptions ReadSequenceOptions(const nlohmann::json& object, const std::string& path, const std::string& source);
nlohmann::json ToJson(const SequenceOptions& options);

struct Sequence {
  double eta = 0;                            // maximal cumulative similarity H at the end cell
  bool reversed = false;                     // found by the mirrored recursion
  std::vector<std::pair<int, int>> pairs;    // (row i of A, column j of B), in order along the path
};

// eta of the best sequence only (the score the significance test compares); no traceback.
double BestSequenceScore(const Eigen::MatrixXd& matrix, const SequenceOptions& options);

// Up to max_sequences sequences, best first; each search blocks the cells of those found before.
std::vector<Sequence> FindSequences(const Eigen::MatrixXd& matrix, const SequenceOptions& options);

}  // namespace loopbench::loop
