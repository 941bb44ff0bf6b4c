#include "slam/loop/smith_waterman.h"

#include <algorithm>
#include <cstdint>

#include "slam/io/error.h"
#include "slam/io/json_file.h"

namespace loopbench::loop {
namespace {

// Predecessor steps (di, dj) before mirroring, and whether they pay the speed / stop penalty.
struct Step {
  int di, dj;
  int penalty;  // 0 none, 1 speed, 2 stop
};
constexpr Step kSteps[5] = {{1, 1, 0}, {1, 2, 1}, {2, 1, 1}, {1, 0, 2}, {0, 1, 2}};
constexpr std::int8_t kStart = -1;

struct Grid {
  int n = 0;
  std::vector<double> h;
  std::vector<std::int8_t> move;
  std::vector<std::uint16_t> gap;  // consecutive non-scoring cells at the end of the best path
  double& H(int i, int j) { return h[static_cast<size_t>(i) * n + j]; }
};

// One pass of the recursion in direction `reverse`; `blocked` (may be empty) cells score nothing.
// Returns the best end cell's score and position; fills `grid` when traceback is needed.
double Pass(const Eigen::MatrixXd& m, const SequenceOptions& o, bool reverse, const std::vector<std::uint8_t>& blocked,
            bool keep_moves, Grid& grid, int* best_i, int* best_j) {
  const int n = static_cast<int>(m.rows());
  grid.n = n;
  grid.h.assign(static_cast<size_t>(n) * n, 0.0);
  if (keep_moves) grid.move.assign(static_cast<size_t>(n) * n, kStart);
  grid.gap.assign(static_cast<size_t>(n) * n, 0);
  const double penalty[3] = {0.0, o.speed_penalty, o.stop_penalty};
  const int dir = reverse ? -1 : 1;
  double best = 0;
  *best_i = *best_j = -1;
  for (int i = 0; i < n; ++i) {
    const int last_j = i - o.min_separation;  // valid: j <= last_j
    for (int step = 0; step <= last_j; ++step) {
      const int j = reverse ? last_j - step : step;
      const size_t cell = static_cast<size_t>(i) * n + j;
      if (!blocked.empty() && blocked[cell]) continue;
      const double s = std::max(m(i, j) - o.match_offset, -o.gap_penalty);
      const bool scores = m(i, j) - o.match_offset > 0;
      double value = 0;
      std::int8_t from = kStart;
      std::uint16_t gap = 0;
      for (int k = 0; k < 5; ++k) {
        const int pi = i - kSteps[k].di, pj = j - dir * kSteps[k].dj;
        if (pi < 0 || pj < 0 || pj >= n || pi - pj < o.min_separation) continue;
        const double previous = grid.h[static_cast<size_t>(pi) * n + pj];
        if (previous <= 0) continue;  // no path ends there: this cell would start one
        const bool stop = kSteps[k].penalty == 2;
        const bool earns = !stop || o.stop_scores;
        const int run = (scores && earns) ? 0 : grid.gap[static_cast<size_t>(pi) * n + pj] + 1;
        if (run > o.max_gap) continue;  // alpha allows short gaps, not bridges to unrelated streaks
        const double candidate = previous + (earns ? s : 0.0) - penalty[kSteps[k].penalty];
        if (candidate > value) value = candidate, from = static_cast<std::int8_t>(k), gap = static_cast<std::uint16_t>(run);
      }
      // A path starts at a cell that scores on its own.
      if (s > value) value = s, from = kStart, gap = 0;
      if (value <= 0) continue;
      grid.h[cell] = value;
      grid.gap[cell] = gap;
      if (keep_moves) grid.move[cell] = from;
      if (value > best) best = value, *best_i = i, *best_j = j;
    }
  }
  return best;
}

}  // namespace

void SequenceOptions::Check() const {
  auto fail = [](const char* field, const char* expected) {
    throw InputError("options", std::string("loop.appearance.sequence.") + field, expected);
  };
  if (!(gap_penalty >= 0)) fail("gap_penalty", "expected a value >= 0");
  if (!(speed_penalty >= 0)) fail("speed_penalty", "expected a value >= 0");
  if (!(stop_penalty >= 0)) fail("stop_penalty", "expected a value >= 0");
  if (min_separation < 1) fail("min_separation", "expected an integer >= 1");
  if (min_length < 1) fail("min_length", "expected an integer >= 1");
  if (max_sequences < 0) fail("max_sequences", "expected a count >= 0");
  if (block_radius < 0) fail("block_radius", "expected an integer >= 0");
  if (max_gap < 0 || max_gap > 1000) fail("max_gap", "expected an integer in [0, 1000]");
}

SequenceOptions ReadSequenceOptions(const nlohmann::json& object, const std::string& path, const std::string& source) {
  SequenceOptions options;
  if (object.is_null()) return options;
  io::JsonFields fields(object, path, source);
  fields.Read("match_offset", &options.match_offset);
  fields.Read("gap_penalty", &options.gap_penalty);
  fields.Read("speed_penalty", &options.speed_penalty);
  fields.Read("stop_penalty", &options.stop_penalty);
  fields.Read("min_separation", &options.min_separation);
  fields.Read("min_length", &options.min_length);
  fields.Read("max_sequences", &options.max_sequences);
  fields.Read("block_radius", &options.block_radius);
  fields.Read("max_gap", &options.max_gap);
  fields.Read("reverse", &options.reverse);
  fields.Read("stop_scores", &options.stop_scores);
  fields.Finish();
  io::CheckOptionsAt(options, path, source);
  return options;
}

nlohmann::json ToJson(const SequenceOptions& o) {
  return {{"match_offset", o.match_offset},   {"gap_penalty", o.gap_penalty},     {"speed_penalty", o.speed_penalty},
          {"stop_penalty", o.stop_penalty},   {"min_separation", o.min_separation}, {"min_length", o.min_length},
          {"max_sequences", o.max_sequences}, {"block_radius", o.block_radius}, {"max_gap", o.max_gap},   {"reverse", o.reverse},
          {"stop_scores", o.stop_scores}};
}

double BestSequenceScore(const Eigen::MatrixXd& matrix, const SequenceOptions& options) {
  LB_CHECK(matrix.rows() == matrix.cols(), "the similarity matrix must be square");
  Grid grid;
  int i, j;
  double best = Pass(matrix, options, false, {}, false, grid, &i, &j);
  if (options.reverse) best = std::max(best, Pass(matrix, options, true, {}, false, grid, &i, &j));
  return best;
}

std::vector<Sequence> FindSequences(const Eigen::MatrixXd& matrix, const SequenceOptions& options) {
  LB_CHECK(matrix.rows() == matrix.cols(), "the similarity matrix must be square");
  const int n = static_cast<int>(matrix.rows());
  std::vector<std::uint8_t> blocked(static_cast<size_t>(n) * n, 0);
  std::vector<Sequence> sequences;
  Grid forward, backward;
  // A search that yields only too-short sequences blocks them and tries again, a bounded number of times.
  int attempts = 0;
  while (static_cast<int>(sequences.size()) < options.max_sequences && attempts < 4 * options.max_sequences + 4) {
    ++attempts;
    int fi, fj, bi = -1, bj = -1;
    const double f = Pass(matrix, options, false, blocked, true, forward, &fi, &fj);
    const double b = options.reverse ? Pass(matrix, options, true, blocked, true, backward, &bi, &bj) : 0.0;
    const bool use_reverse = b > f;
    Grid& grid = use_reverse ? backward : forward;
    int i = use_reverse ? bi : fi, j = use_reverse ? bj : fj;
    if (i < 0) break;
    const int dir = use_reverse ? -1 : 1;
    Sequence sequence;
    sequence.eta = use_reverse ? b : f;
    sequence.reversed = use_reverse;
    while (true) {
      sequence.pairs.emplace_back(i, j);
      const std::int8_t from = grid.move[static_cast<size_t>(i) * n + j];
      if (from == kStart) break;
      i -= kSteps[from].di;
      j -= dir * kSteps[from].dj;
    }
    std::reverse(sequence.pairs.begin(), sequence.pairs.end());
    for (const auto& [pi, pj] : sequence.pairs) {
      for (int a = std::max(0, pi - options.block_radius); a <= std::min(n - 1, pi + options.block_radius); ++a) {
        for (int c = std::max(0, pj - options.block_radius); c <= std::min(n - 1, pj + options.block_radius); ++c) {
          blocked[static_cast<size_t>(a) * n + c] = 1;
        }
      }
    }
    if (static_cast<int>(sequence.pairs.size()) >= options.min_length) sequences.push_back(std::move(sequence));
  }
  return sequences;
}

}  // namespace loopbench::loop
