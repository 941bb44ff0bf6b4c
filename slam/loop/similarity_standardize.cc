#include "slam/loop/similarity_standardize.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <vector>

#include "slam/io/error.h"
#include "slam/io/json_file.h"

namespace loopbench::loop {

void StandardizeOptions::Check() const {
  if (method != "zscore" && method != "quantile") {
    throw InputError("options", "loop.appearance.standardize.method", "expected \"zscore\" or \"quantile\"");
  }
  if (!(min_spread_fraction > 0 && min_spread_fraction <= 1)) {
    throw InputError("options", "loop.appearance.standardize.min_spread_fraction", "expected a fraction in (0, 1]");
  }
}

StandardizeOptions ReadStandardizeOptions(const nlohmann::json& object, const std::string& path, const std::string& source) {
  StandardizeOptions options;
  if (object.is_null()) return options;
  io::JsonFields fields(object, path, source);
  fields.Read("enabled", &options.enabled);
  fields.Read("method", &options.method);
  fields.Read("min_spread_fraction", &options.min_spread_fraction);
  fields.Finish();
  io::CheckOptionsAt(options, path, source);
  return options;
}

nlohmann::json ToJson(const StandardizeOptions& options) {
  return {{"enabled", options.enabled}, {"method", options.method}, {"min_spread_fraction", options.min_spread_fraction}};
}

Eigen::MatrixXd StandardizeSimilarity(const Eigen::MatrixXd& matrix, int band, const StandardizeOptions& options) {
  LB_CHECK(matrix.rows() == matrix.cols(), "the similarity matrix must be square");
  if (!options.enabled) return matrix;
  const int n = static_cast<int>(matrix.rows());
  auto outside_band = [band](int i, int j) { return std::abs(i - j) >= band; };
  if (options.method == "quantile") {
    Eigen::MatrixXd rank = Eigen::MatrixXd::Zero(n, n);
    std::vector<int> order;
    for (int i = 0; i < n; ++i) {
      order.clear();
      for (int j = 0; j < n; ++j) {
        if (outside_band(i, j)) order.push_back(j);
      }
      std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return matrix(i, a) < matrix(i, b); });
      const double denominator = std::max<size_t>(1, order.size() - 1);
      for (size_t k = 0; k < order.size(); ++k) rank(i, order[k]) = static_cast<double>(k) / denominator;
    }
    Eigen::MatrixXd result = Eigen::MatrixXd::Zero(n, n);
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < n; ++j) {
        if (outside_band(i, j)) result(i, j) = std::min(rank(i, j), rank(j, i));
      }
    }
    return result;
  }
  Eigen::VectorXd mean = Eigen::VectorXd::Zero(n), spread = Eigen::VectorXd::Zero(n);
  double sum = 0, sum_sq = 0, count = 0;
  for (int i = 0; i < n; ++i) {
    double row_sum = 0, row_sq = 0, row_count = 0;
    for (int j = 0; j < n; ++j) {
      if (!outside_band(i, j)) continue;
      row_sum += matrix(i, j);
      row_sq += matrix(i, j) * matrix(i, j);
      row_count += 1;
    }
    if (row_count > 0) {
      mean(i) = row_sum / row_count;
      spread(i) = std::sqrt(std::max(0.0, row_sq / row_count - mean(i) * mean(i)));
    }
    sum += row_sum;
    sum_sq += row_sq;
    count += row_count;
  }
  Eigen::MatrixXd result = Eigen::MatrixXd::Zero(n, n);
  if (count == 0) return result;
  const double grand_mean = sum / count;
  const double grand_spread = std::sqrt(std::max(0.0, sum_sq / count - grand_mean * grand_mean));
  if (grand_spread <= 0) return result;
  const double floor = options.min_spread_fraction * grand_spread;
  for (int i = 0; i < n; ++i) spread(i) = std::max(spread(i), floor);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      if (!outside_band(i, j)) continue;
      result(i, j) = grand_spread * (matrix(i, j) - mean(i) - mean(j) + grand_mean) / std::sqrt(spread(i) * spread(j));
    }
  }
  return result;
}

}  // namespace loopbench::loop
