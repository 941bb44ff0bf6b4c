#include <cstdlib>
#include "slam/loop/significance.h"

#include <algorithm>
#include <numeric>

#include "slam/io/error.h"
#include "slam/io/json_file.h"

namespace loopbench::loop {
namespace {

std::uint64_t Mix(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

std::vector<int> Permutation(int n, std::uint64_t seed, std::uint64_t stream) {
  std::vector<int> p(n);
  std::iota(p.begin(), p.end(), 0);
  for (int i = n - 1; i > 0; --i) {
    const std::uint64_t h = Mix(Mix(Mix(seed) ^ stream) ^ static_cast<std::uint64_t>(i));
    std::swap(p[i], p[static_cast<int>(h % static_cast<std::uint64_t>(i + 1))]);
  }
  return p;
}

}  // namespace

void SignificanceOptions::Check() const {
  if (num_shuffles < 2) throw InputError("options", "loop.appearance.significance.num_shuffles", "expected an integer >= 2");
  if (step_down_rounds < 0) throw InputError("options", "loop.appearance.significance.step_down_rounds", "expected a count >= 0");
  if (!(max_p_value > 0 && max_p_value < 1)) {
    throw InputError("options", "loop.appearance.significance.max_p_value", "expected a probability in (0, 1)");
  }
}

SignificanceOptions ReadSignificanceOptions(const nlohmann::json& object, const std::string& path, const std::string& source) {
  SignificanceOptions options;
  if (object.is_null()) return options;
  io::JsonFields fields(object, path, source);
  fields.Read("num_shuffles", &options.num_shuffles);
  fields.Read("max_p_value", &options.max_p_value);
  fields.Read("seed", &options.seed);
  fields.Read("step_down_rounds", &options.step_down_rounds);
  fields.Read("enabled", &options.enabled);
  fields.Finish();
  io::CheckOptionsAt(options, path, source);
  return options;
}

nlohmann::json ToJson(const SignificanceOptions& o) {
  return {{"num_shuffles", o.num_shuffles}, {"max_p_value", o.max_p_value}, {"seed", o.seed},
          {"step_down_rounds", o.step_down_rounds}, {"enabled", o.enabled}};
}

double NullDistribution::PValue(double eta) const {
  if (fit.success) return GumbelSurvival(fit, eta);
  const auto above = std::count_if(maxima.begin(), maxima.end(), [eta](double m) { return m >= eta; });
  return (static_cast<double>(above) + 1.0) / (static_cast<double>(maxima.size()) + 1.0);
}

Eigen::MatrixXd ShuffleRowsAndColumns(const Eigen::MatrixXd& matrix, std::uint64_t seed, int shuffle, int min_separation) {
  const int n = static_cast<int>(matrix.rows());
  const int m = static_cast<int>(matrix.cols());
  const std::vector<int> rows = Permutation(n, seed, 2 * static_cast<std::uint64_t>(shuffle));
  const std::vector<int> cols = Permutation(m, seed, 2 * static_cast<std::uint64_t>(shuffle) + 1);
  // Only when some column is far enough from every row can the walk below end.
  const bool exclude = min_separation > 0 && m > 2 * min_separation;
  Eigen::MatrixXd out(matrix.rows(), matrix.cols());
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < m; ++j) {
      int c = cols[j];
      for (int k = 1; exclude && std::abs(rows[i] - c) < min_separation; ++k) c = cols[(j + k) % m];
      out(i, j) = matrix(rows[i], c);
    }
  }
  return out;
}

NullDistribution ShuffleNull(const Eigen::MatrixXd& matrix, const SequenceOptions& sequence, const SignificanceOptions& options) {
  NullDistribution null;
  for (int s = 0; s < options.num_shuffles; ++s) {
    null.maxima.push_back(BestSequenceScore(ShuffleRowsAndColumns(matrix, options.seed, s, sequence.min_separation), sequence));
  }
  null.fit = FitGumbel(null.maxima);
  return null;
}

}  // namespace loopbench::loop
