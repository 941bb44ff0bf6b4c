// Row and column standardisation of the (cleaned) similarity matrix before the sequence search;
// not in seed 001.
//
// Why: some images are similar to every other one (a view full of texture has many words),
// others to none (a bare wall). Their rows are high or low as a whole, so a fixed match_offset
// lets the first make streaks anywhere and cuts the second's real streaks short; and because the
// significance shuffles keep each row's values together, such rows also raise the null. Centring
// each cell by its row and column means and scaling it by their spreads,
//   S_ij = sigma * (X_ij - mu_i - mu_j + mu) / sqrt(sigma_i sigma_j),
// (mu_i, sigma_i over row i's cells outside the diagonal band, mu and sigma over all of them)
// leaves what sets a revisit apart, that image i is more like j than like the others. S keeps
// X's units (sigma), so the sequence options keep their meaning.
#pragma once

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <string>

namespace loopbench::loop {

struct StandardizeOptions {
  // Off: the matrix passes through unchanged (the seed's own pipeline).
  bool enabled = true;
  // "zscore" (above) or "quantile": each cell replaced by min(rank in its row, rank in its
  // column) as a fraction in [0, 1] of the row's off-band cells (the sequence options then
  // work in quantile units: match_offset 0.9 scores the top tenth). Measured on office_320 /
  // lobby_320 before the step-down null, with one-to-many steps scoring (recall of accepted
  // loops): quantile at offset 0.9 0.624 / 0.442 but lobby precision 0.945; zscore at 0.2
  // 0.640 / 0.377, precision 1.0 on both.
  std::string method = "zscore";
  // Rows whose spread is below this fraction of the matrix's (an image with hardly any words)
  // are scaled as if their spread were that fraction: dividing by ~0 would make noise streaks.
  double min_spread_fraction = 0.25;

  void Check() const;
};

// Path "loop.appearance.standardize"; null keeps defaults; unknown keys are errors; checked.
StandardizeOptions ReadStandardizeOptions(const nlohmann::json& object, const std::string& path, const std::string& source);
nlohmann::json ToJson(const StandardizeOptions& options);

// S of `matrix` (symmetric, n x n); cells with |i - j| < band are left at 0 and do not enter the
// statistics (they were zeroed before the decomposition).
Eigen::MatrixXd StandardizeSimilarity(const Eigen::MatrixXd& matrix, int band, const StandardizeOptions& options);

}  // namespace loopbench::loop
