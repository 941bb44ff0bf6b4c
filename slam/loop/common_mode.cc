#include "slam/loop/common_mode.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <numeric>

#include "slam/io/error.h"
#include "slam/io/json_file.h"

namespace loopbench::loop {

void CommonModeOptions::Check() const {
  if (max_components < 0) throw InputError("options", "common_mode.max_components", "expected a count >= 0");
  if (!(min_entropy_gain >= 0)) throw InputError("options", "common_mode.min_entropy_gain", "expected a value >= 0");
}

CommonModeOptions ReadCommonModeOptions(const nlohmann::json& object, const std::string& path, const std::string& source) {
  CommonModeOptions options;
  if (object.is_null()) return options;
  io::JsonFields fields(object, path, source);
  fields.Read("max_components", &options.max_components);
  fields.Read("min_entropy_gain", &options.min_entropy_gain);
  fields.Read("min_sign_coherence", &options.min_sign_coherence);
  fields.Read("enabled", &options.enabled);
  fields.Finish();
  if (options.max_components < 0) throw InputError(source, path + ".max_components", "expected a count >= 0");
  if (!(options.min_entropy_gain >= 0)) throw InputError(source, path + ".min_entropy_gain", "expected a value >= 0");
  if (!(options.min_sign_coherence >= 0 && options.min_sign_coherence <= 1)) {
    throw InputError(source, path + ".min_sign_coherence", "expected a fraction in [0, 1]");
  }
  return options;
}

nlohmann::json ToJson(const CommonModeOptions& options) {
  return {{"max_components", options.max_components}, {"min_entropy_gain", options.min_entropy_gain},
          {"min_sign_coherence", options.min_sign_coherence}, {"enabled", options.enabled}};
}

CommonModeResult RemoveCommonMode(const Eigen::MatrixXd& matrix, const CommonModeOptions& options) {
  LB_CHECK(matrix.rows() == matrix.cols(), "the similarity matrix must be square");
  CommonModeResult result;
  result.cleaned = matrix;
  const int n = static_cast<int>(matrix.rows());
  if (!options.enabled || n == 0) return result;
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> solver(matrix);
  const Eigen::VectorXd& lambda = solver.eigenvalues();
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  // |lambda| descending; ties by index so the order is deterministic.
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return std::abs(lambda(a)) > std::abs(lambda(b)); });
  double total = 0;
  for (int i = 0; i < n; ++i) total += std::abs(lambda(i));
  for (int i : order) result.eigenvalues.push_back(lambda(i));
  if (total <= 0) return result;
  const int max_k = std::min(options.max_components, n - 1);
  int best_k = 0;
  bool growing = true;
  for (int k = 0; k <= max_k; ++k) {
    double rest = 0;
    for (int i = k; i < n; ++i) rest += std::abs(result.eigenvalues[i]);
    double h = 0;
    if (rest > 0) {
      for (int i = k; i < n; ++i) {
        const double p = std::abs(result.eigenvalues[i]) / rest;
        if (p > 0) h -= p * std::log(p);
      }
    }
    if (k > 0 && growing && h - result.entropies.back() > options.min_entropy_gain) {
      best_k = k;
    } else if (k > 0) {
      growing = false;
    }
    result.entropies.push_back(h);
  }
  for (int m = 0; m < best_k; ++m) {
    const Eigen::VectorXd v = solver.eigenvectors().col(order[m]);
    const double l1 = v.cwiseAbs().sum();
    const double coherence = l1 > 0 ? std::abs(v.sum()) / l1 : 0.0;
    result.coherences.push_back(coherence);
    if (coherence < options.min_sign_coherence) {
      ++result.skipped;
      continue;
    }
    ++result.removed;
    result.cleaned.noalias() -= lambda(order[m]) * v * v.transpose();
  }
  return result;
}

}  // namespace loopbench::loop
