// Sequence significance of seed 001: a high eta does not by itself mean a loop, so the rows and
// columns of M are shuffled many times, eta is recomputed for each shuffle, an extreme value
// distribution is fitted to those maxima, and a sequence counts only when the probability that
// a random matrix scores as high is below a threshold (0.5 % in the seed).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "slam/loop/gumbel.h"
#include "slam/loop/smith_waterman.h"

namespace loopbench::loop {

struct SignificanceOptions {
  // Shuffled copies of M; 100 maxima fit the Gumbel's two parameters to a few percent.
  int num_shuffles = 100;
  // Accept a sequence when P(eta_random >= eta) is below this: 0.5 %, the seed's bound. A
  // bound of 1e-8 was needed while a single verified pair accepted a sequence (twin_corridors_320
  // has a look-alike sequence at p = 4e-7 with one verified pair of 32); with
  // SequenceDetectorOptions::min_verified_pairs 3 the seed's bound accepts no false loop there,
  // and office_320's recall of accepted loops rises from 0.49 (1e-8) to 0.55, lobby's from 0.20
  // to 0.21.
  double max_p_value = 5e-3;
  // Seeds the permutations through counter-based hashing of (seed, shuffle, position).
  std::uint64_t seed = 1;
  // Step-down rounds (not in seed 001, which tests one sequence): the shuffles scatter the cells
  // of the real loops over the matrix, so a matrix with several strong loops has a null raised
  // by its own loops, and every later, weaker sequence is judged against it. After the
  // significant sequences have been verified, the cells of those confirmed by the geometry are
  // replaced by the matrix's median (MaskExplainedCells), the null is recomputed, and the
  // sequences still waiting are tested again, up to this many times (0 = the seed's single
  // null). Each round is a null of a matrix with fewer loops, so a sequence it accepts is judged
  // against chance alignments only, as the seed's test intends.
  int step_down_rounds = 5;
  // Off: every sequence of FindSequences is accepted (for the ablation).
  bool enabled = true;

  // Whether a sequence with this p-value passes the test (always, when the test is off).
  bool Accepts(double p_value) const { return !enabled || p_value < max_p_value; }

  void Check() const;
};

// Path "loop.appearance.significance"; null keeps defaults; unknown keys are errors; checked.
SignificanceOptions ReadSignificanceOptions(const nlohmann::json& object, const std::string& path, const std::string& source);
nlohmann::json ToJson(const SignificanceOptions& options);

struct NullDistribution {
  std::vector<double> maxima;  // eta of each shuffled matrix
  GumbelFit fit;
  // P(eta_random >= eta): the Gumbel tail; when the fit failed, the empirical fraction
  // (with +1 smoothing, so never 0).
  double PValue(double eta) const;
};

// Independent random permutations of rows and of columns (Fisher-Yates from a hash of
// (seed, shuffle, position)); deterministic for a seed. With `min_separation` > 0, a shuffled
// cell whose source (r, c) has |r - c| < min_separation takes the next source column along the
// permutation that is far enough from r: the sequence search never scores those cells (images
// close in time, similar because they are neighbours), so the null must not draw them either.
// Drawn, they are the matrix's highest values: on office_320 (standardised matrix, match_offset
// 0.2) the null's Gumbel location falls from 1.35 to 0.93 and its scale from 0.26 to 0.14 when
// they are left out.
Eigen::MatrixXd ShuffleRowsAndColumns(const Eigen::MatrixXd& matrix, std::uint64_t seed, int shuffle, int min_separation = 0);

NullDistribution ShuffleNull(const Eigen::MatrixXd& matrix, const SequenceOptions& sequence, const SignificanceOptions& options);

}  // namespace loopbench::loop
