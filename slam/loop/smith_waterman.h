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
// In the seed's reading a one-to-many step earns no similarity, only its penalty, so a box (one
// image similar to many) accumulates no more than its diagonal (stop_scores off). With
// stop_scores (the default) a one-to-many step earns its cell's s_ij too, minus stop_penalty:
// the office's reversed lap makes streaks with vertical runs (one view of the forward lap is the
// best match of 5-20 positions of the reversed one, measured on office_320), which the seed's
// model cut into pieces too short to be significant. A box then earns at most 2b - 1 of its
// b x b cells on a staircase, and the row/column standardisation before the search
// (slam/loop/similarity_standardize.h) already takes out the rows that are similar to everything.
// A path may cross at most max_gap consecutive non-scoring cells. With `reverse`
// the column steps are mirrored (j + 1 instead of j - 1): a place revisited in the opposite direction.
#pragma once

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

namespace loopbench::loop {

struct SequenceOptions {
  // Subtracted from every (cleaned, standardised) similarity: unrelated pairs must score below
  // zero so that streaks stand out and random alignments die out. Measured with today's
  // pipeline on office_320 and lobby_320 (1 spp, default vocabulary; recall of accepted loops):
  // 0.1 lets shuffled matrices align (office null location 14) and accepts almost nothing;
  // 0.15: office 0.36, lobby 0.20; 0.2: 0.645 / 0.442; 0.25 see README. (Before the
  // standardisation the matrix had other units, and 0.1 was best.)
  double match_offset = 0.2;
  // alpha: the most a single unmatched pair costs inside a sequence (gaps: occlusion, blur).
  double gap_penalty = 0.05;
  // Consecutive non-scoring cells (below match_offset, or one-to-many steps) a sequence may
  // cross: alpha lets it bridge an occluded image or two, not run on to an unrelated streak or box.
  int max_gap = 3;
  // Extra cost of a (1, 2) or (2, 1) step: a change of speed between the two traversals.
  double speed_penalty = 0.02;
  // Extra cost of a (1, 0) or (0, 1) step: one image matched to several (boxes, a stopped
  // vehicle, the reversed lap's vertical runs). Small, since such a step now earns its cell.
  double stop_penalty = 0.02;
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
  // A one-to-many step earns its cell's similarity too (minus stop_penalty), instead of only
  // paying the penalty (the seed's reading, off). See the file comment for why.
  bool stop_scores = true;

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
