// appearance_benchmark: the costs issue 7 bounds for the appearance detector of seed 001.
//   BM_InvertedIndexQuery/<words>/<images>: one tf-idf query (150 words, the ~134 SIFT words per
//     320x240 frame measured on the corridor) against 1k, 10k and 100k indexed images through the
//     inverted index; images draw their words Zipf-like, as real images do.
//   BM_VocabularyLoad: Vocabulary::Load of the shipped scenes/vocab/default.vocab.
//   BM_SmithWaterman/2000: the best-sequence search (forward and reverse passes) over a
//     2000 x 2000 similarity matrix with a planted streak, and the extraction of one sequence.
#include <benchmark/benchmark.h>

#include <Eigen/Core>
#include <cmath>
#include <random>
#include <vector>

#include "slam/loop/inverted_index.h"
#include "slam/loop/smith_waterman.h"
#include "slam/loop/tfidf.h"
#include "slam/loop/vocabulary.h"

namespace {

using loopbench::loop::BowVector;

// Words of one image, Zipf-distributed over the vocabulary (rank r has weight 1 / (r + 10)).
std::vector<int> RandomWords(std::mt19937_64& rng, const std::vector<double>& cdf, int count) {
  std::uniform_real_distribution<double> u(0, cdf.back());
  std::vector<int> words;
  for (int k = 0; k < count; ++k) words.push_back(static_cast<int>(std::lower_bound(cdf.begin(), cdf.end(), u(rng)) - cdf.begin()));
  return words;
}

void BM_InvertedIndexQuery(benchmark::State& state) {
  const int num_words = static_cast<int>(state.range(0));
  const int num_images = static_cast<int>(state.range(1));
  std::vector<double> cdf(num_words);
  double sum = 0;
  for (int r = 0; r < num_words; ++r) cdf[r] = (sum += 1.0 / (r + 10));
  std::mt19937_64 rng(7);
  std::vector<std::vector<int>> images;
  for (int i = 0; i < num_images; ++i) images.push_back(RandomWords(rng, cdf, 150));
  const std::vector<double> idf = loopbench::loop::IdfWeights(loopbench::loop::DocumentCounts(images, num_words), images.size());
  loopbench::loop::InvertedIndex index(num_words);
  for (const auto& words : images) index.Add(loopbench::loop::TfIdfVector(words, idf));
  std::vector<BowVector> queries;
  for (int q = 0; q < 16; ++q) queries.push_back(loopbench::loop::TfIdfVector(RandomWords(rng, cdf, 150), idf));
  size_t q = 0;
  for (auto _ : state) {
    auto top = index.Top(queries[q++ % queries.size()], 10);
    benchmark::DoNotOptimize(top);
  }
  state.counters["images"] = num_images;
}
BENCHMARK(BM_InvertedIndexQuery)
    ->ArgsProduct({{1000, 10000}, {1000, 10000, 100000}})
    ->Unit(benchmark::kMillisecond);

void BM_VocabularyLoad(benchmark::State& state) {
  const std::string file = std::string(LOOPBENCH_SOURCE_DIR) + "/scenes/vocab/default.vocab";
  for (auto _ : state) {
    auto vocabulary = loopbench::loop::Vocabulary::Load(file);
    benchmark::DoNotOptimize(vocabulary);
  }
}
BENCHMARK(BM_VocabularyLoad)->Unit(benchmark::kMillisecond);

Eigen::MatrixXd StreakMatrix(int n) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0, 0.1);
  Eigen::MatrixXd m(n, n);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j <= i; ++j) m(i, j) = m(j, i) = u(rng);
  }
  for (int k = 0; k < n / 4; ++k) m(n / 2 + k, k) = m(k, n / 2 + k) = 0.5;
  return m;
}

void BM_SmithWatermanBest(benchmark::State& state) {
  const Eigen::MatrixXd m = StreakMatrix(static_cast<int>(state.range(0)));
  const loopbench::loop::SequenceOptions options;
  for (auto _ : state) benchmark::DoNotOptimize(loopbench::loop::BestSequenceScore(m, options));
}
BENCHMARK(BM_SmithWatermanBest)->Arg(2000)->Unit(benchmark::kMillisecond);

void BM_SmithWatermanExtractOne(benchmark::State& state) {
  const Eigen::MatrixXd m = StreakMatrix(static_cast<int>(state.range(0)));
  loopbench::loop::SequenceOptions options;
  options.max_sequences = 1;
  for (auto _ : state) benchmark::DoNotOptimize(loopbench::loop::FindSequences(m, options));
}
BENCHMARK(BM_SmithWatermanExtractOne)->Arg(2000)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
