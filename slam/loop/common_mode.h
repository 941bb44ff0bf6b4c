// Common-mode similarity removal of seed 001 ("Removing common mode similarity (finding boxes)"):
// M = sum_i lambda_i v_i v_i^T; the dominant outer products are the repetitive structure
// (vehicle stopped, bricks, leaves) that makes boxes, and are subtracted.
//
// How many: the slides name the rule "relative significance / maximise entropy" without the
// formulas. Our reading: the relative significance of component i is
//   q_i = |lambda_i| / sum_j |lambda_j|   (components sorted by |lambda| descending);
// removing the first k leaves the spectrum q_k, q_{k+1}, ...; renormalised, its entropy is
//   H_k = -sum_{i>=k} p_i log p_i,  p_i = q_i / sum_{j>=k} q_j.
// A matrix dominated by a few components has a peaked spectrum (low entropy); once they are gone
// the rest is flat (near maximal entropy). Removing one more component of a flat spectrum still
// raises H by ~1/n (the remainder is a little flatter), so the plain argmax would always remove
// max_components; we remove components greedily while each raises the entropy by more than
// min_entropy_gain (a component of relative significance q among m flat ones gains
// q log m - h(q), h the binary entropy: with m = 300 and the default, q >~ 0.02 is removed).
//
// Which of those: only components whose eigenvector has one sign over the images (sign
// coherence |sum_i v_i| / sum_i |v_i| >= min_sign_coherence). A common mode (sky, bricks, the
// same carpet in every view) raises the similarity of all images together, so its eigenvector
// is one-signed. A loop structure is not: on a trajectory that drives the same laps, the next
// components are the lap's periodic structure (positive in one part of the lap, negative in
// another), and they *are* the loop diagonals. Measured on the office 5 laps (320x240, 279
// images, default vocabulary): component 0 has coherence 1.00, the next five 0.00-0.29; the
// entropy rule alone removes four and the AUC of ground-truth loop cells against the rest falls
// from 0.79 to 0.66, removing only component 0 raises it to 0.84 (lobby: 0.79 -> 0.63 / 0.81).
#pragma once

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace loopbench::loop {

struct CommonModeOptions {
  // Upper bound on the components removed (the rule picks k* <= this).
  int max_components = 10;
  // Smallest entropy gain H_{k+1} - H_k (nats) for which component k is removed.
  double min_entropy_gain = 0.01;
  // Of the components the entropy rule picks, only those with at least this sign coherence are
  // removed (above); 0 removes every one the entropy rule picks.
  double min_sign_coherence = 0.5;
  // Off: M passes through unchanged (for the ablation showing why the step exists).
  bool enabled = true;

  void Check() const;
};

// Path "loop.appearance.common_mode"; null keeps defaults; unknown keys are errors; checked.
CommonModeOptions ReadCommonModeOptions(const nlohmann::json& object, const std::string& path, const std::string& source);
nlohmann::json ToJson(const CommonModeOptions& options);

struct CommonModeResult {
  Eigen::MatrixXd cleaned;
  int removed = 0;                   // components subtracted
  int skipped = 0;                   // picked by the entropy rule but not one-signed: kept
  std::vector<double> coherences;    // sign coherence of the components the entropy rule picked
  std::vector<double> eigenvalues;   // sorted by |lambda| descending
  std::vector<double> entropies;     // H_0 .. H_max_components
};

// `matrix` must be symmetric (the similarity matrix, usually with the diagonal band zeroed).
CommonModeResult RemoveCommonMode(const Eigen::MatrixXd& matrix, const CommonModeOptions& options);

}  // namespace loopbench::loop
