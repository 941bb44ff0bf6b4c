// appearance_benchmark: the costs issue 7 bounds for the appearance detector of seed 001.
//   BM_InvertedIndexExhaustive/<words>/<images>/<offset> and BM_InvertedIndexTop/<same>: the 10
//     most similar images to one tf-idf query, through InvertedIndex::TopExhaustive (every posting
//     list of the query's words walked: the baseline) and InvertedIndex::Top (the pruned search),
//     on the same database in the same process, at 1k, 10k and 100k images.
//     The synthetic database: every image draws 150 words (the ~134 SIFT words per 320x240 frame
//     measured on the corridor) independently from a Zipf-Mandelbrot law over the vocabulary,
//     P(rank r) ~ 1 / (r + offset): exponent 1, as word frequencies in images (and text) follow.
//     offset 10 (the default, the `/10` runs) flattens the head a little: the commonest of 1000
//     words is then 2% of the draws and in 96% of the images; offset 1 (pure Zipf, the `/1` runs)
//     makes it 13% of the draws, in every image, so its idf is 0. Queries are fresh images drawn
//     the same way, not noisy copies of database images: their best scores barely stand out of
//     the bulk (10th best ~0.24 against a mean of ~0.11 at 100k), the hard case for pruning.
//     Counters per query: postings (posting entries walked), scored (images scored exactly by
//     Top), share (postings / those of the exhaustive walk), words (distinct words of the query),
//     kth (the 10th best score) and mean (the mean score over the database).
//   BM_InvertedIndexDatasetExhaustive and BM_InvertedIndexDatasetTop: the same two queries on the
//     real word vectors of rendered datasets, run only when LOOPBENCH_BOW_DATASET names their
//     folders (e.g. data/table1/office, or office:corridor:lobby): SIFT words (BowFeatureOptions
//     defaults) quantised with scenes/vocab/default.vocab, idf from the database. Every 16th frame
//     is held out as a query against all the others; Top prunes at any size here
//     (min_images_to_prune = 0). Extracting the words takes ~15 ms a frame. On office, corridor
//     and lobby (4522 images) a query holds 128 distinct words and its 10th best score is 0.62
//     against a mean of 0.12: real queries stand out of the bulk far more than the synthetic ones.
//   BM_VocabularyLoad: Vocabulary::Load of the shipped scenes/vocab/default.vocab.
//   BM_SmithWaterman/2000: the best-sequence search (forward and reverse passes) over a
//     2000 x 2000 similarity matrix with a planted streak, and the extraction of one sequence.
#include <benchmark/benchmark.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <map>
#include <memory>
#include <random>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include "slam/io/dataset.h"
#include "slam/loop/bow_features.h"
#include "slam/loop/inverted_index.h"
#include "slam/loop/smith_waterman.h"
#include "slam/loop/tfidf.h"
#include "slam/loop/vocabulary.h"

namespace {

using loopbench::loop::BowVector;
using loopbench::loop::InvertedIndex;
using loopbench::loop::TopSummary;

constexpr int kTopK = 10;

// Words of one image, i.i.d. from the law whose cumulative weights are `cdf`.
std::vector<int> RandomWords(std::mt19937_64& rng, const std::vector<double>& cdf, int count) {
  std::uniform_real_distribution<double> u(0, cdf.back());
  std::vector<int> words;
  for (int k = 0; k < count; ++k) words.push_back(static_cast<int>(std::lower_bound(cdf.begin(), cdf.end(), u(rng)) - cdf.begin()));
  return words;
}

struct QueryFixture {
  std::unique_ptr<InvertedIndex> index;
  std::vector<BowVector> queries;
};

// One database per (words, images, offset), shared by the exhaustive and the pruned runs.
const QueryFixture& SyntheticFixture(int num_words, int num_images, int offset) {
  static std::map<std::tuple<int, int, int>, QueryFixture> cache;
  QueryFixture& f = cache[{num_words, num_images, offset}];
  if (f.index) return f;
  std::vector<double> cdf(num_words);
  double sum = 0;
  for (int r = 0; r < num_words; ++r) cdf[r] = (sum += 1.0 / (r + offset));
  std::mt19937_64 rng(7);
  std::vector<std::vector<int>> images;
  for (int i = 0; i < num_images; ++i) images.push_back(RandomWords(rng, cdf, 150));
  const std::vector<double> idf = loopbench::loop::IdfWeights(loopbench::loop::DocumentCounts(images, num_words), images.size());
  f.index = std::make_unique<InvertedIndex>(num_words);
  for (const auto& words : images) f.index->Add(loopbench::loop::TfIdfVector(words, idf));
  for (int q = 0; q < 16; ++q) f.queries.push_back(loopbench::loop::TfIdfVector(RandomWords(rng, cdf, 150), idf));
  return f;
}

// The real word vectors of the datasets LOOPBENCH_BOW_DATASET names (folders separated by ':').
const QueryFixture* DatasetFixture() {
  static std::unique_ptr<QueryFixture> fixture;
  if (fixture) return fixture.get();
  const auto vocabulary = loopbench::loop::Vocabulary::Load(std::string(LOOPBENCH_SOURCE_DIR) + "/scenes/vocab/default.vocab");
  const loopbench::loop::BowFeatureOptions features;
  std::vector<std::vector<int>> database, queries;
  std::stringstream folders(std::getenv("LOOPBENCH_BOW_DATASET"));
  for (std::string folder; std::getline(folders, folder, ':');) {
    const auto dataset = loopbench::io::Dataset::Open(folder);
    for (int f = 0; f < dataset.num_frames(); ++f) {
      (f % 16 == 0 ? queries : database).push_back(vocabulary.Quantize(loopbench::loop::ExtractSift(dataset.Left(f), features).descriptors));
    }
  }
  const std::vector<double> idf =
      loopbench::loop::IdfWeights(loopbench::loop::DocumentCounts(database, vocabulary.num_words()), database.size());
  loopbench::loop::InvertedIndexOptions options;
  options.min_images_to_prune = 0;
  fixture = std::make_unique<QueryFixture>();
  fixture->index = std::make_unique<InvertedIndex>(vocabulary.num_words(), options);
  for (const auto& words : database) fixture->index->Add(loopbench::loop::TfIdfVector(words, idf));
  for (const auto& words : queries) fixture->queries.push_back(loopbench::loop::TfIdfVector(words, idf));
  return fixture.get();
}

void RunQueries(benchmark::State& state, const QueryFixture& f, bool pruned) {
  size_t q = 0;
  for (auto _ : state) {
    const BowVector& query = f.queries[q++ % f.queries.size()];
    auto top = pruned ? f.index->Top(query, kTopK) : f.index->TopExhaustive(query, kTopK);
    benchmark::DoNotOptimize(top);
  }
  // The work and the scores, query by query (outside the timed loop).
  double postings = 0, exhaustive = 0, scored = 0, words = 0, kth = 0, mean = 0;
  for (const auto& query : f.queries) {
    TopSummary summary, all;
    const auto top = f.index->Top(query, kTopK, &summary);
    f.index->Top(query, f.index->size(), &all);  // k >= size / 4: the exhaustive walk
    postings += static_cast<double>(pruned ? summary.postings_walked : all.postings_walked);
    exhaustive += static_cast<double>(all.postings_walked);
    scored += pruned ? summary.images_scored : 0;
    words += static_cast<double>(query.entries.size());
    kth += top.empty() ? 0.0 : top.back().second;
    const std::vector<double> scores = f.index->Scores(query);
    for (double score : scores) mean += score / static_cast<double>(scores.size());
  }
  const double n = static_cast<double>(f.queries.size());
  state.counters["images"] = f.index->size();
  state.counters["postings"] = postings / n;
  state.counters["scored"] = scored / n;
  state.counters["share"] = postings / exhaustive;
  state.counters["words"] = words / n;  // distinct words of a query
  state.counters["kth"] = kth / n;      // the 10th best score
  state.counters["mean"] = mean / n;    // the mean score over the database
}

void BM_InvertedIndexExhaustive(benchmark::State& state) {
  RunQueries(state, SyntheticFixture(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)), static_cast<int>(state.range(2))), false);
}
void BM_InvertedIndexTop(benchmark::State& state) {
  RunQueries(state, SyntheticFixture(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)), static_cast<int>(state.range(2))), true);
}
// (words, images, offset): the 1000-word vocabulary of scenes/vocab/default.vocab under both laws,
// and a 10000-word one.
void QueryArgs(benchmark::internal::Benchmark* b) {
  for (int offset : {10, 1}) {
    for (int images : {1000, 10000, 100000}) b->Args({1000, images, offset});
  }
  for (int images : {1000, 10000, 100000}) b->Args({10000, images, 10});
}
BENCHMARK(BM_InvertedIndexExhaustive)->Apply(QueryArgs)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_InvertedIndexTop)->Apply(QueryArgs)->Unit(benchmark::kMillisecond);

// Registered by main() when LOOPBENCH_BOW_DATASET is set.
void BM_InvertedIndexDatasetExhaustive(benchmark::State& state) { RunQueries(state, *DatasetFixture(), false); }
void BM_InvertedIndexDatasetTop(benchmark::State& state) { RunQueries(state, *DatasetFixture(), true); }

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

int main(int argc, char** argv) {
  if (std::getenv("LOOPBENCH_BOW_DATASET") != nullptr) {
    benchmark::RegisterBenchmark("BM_InvertedIndexDatasetExhaustive", BM_InvertedIndexDatasetExhaustive)->Unit(benchmark::kMillisecond);
    benchmark::RegisterBenchmark("BM_InvertedIndexDatasetTop", BM_InvertedIndexDatasetTop)->Unit(benchmark::kMillisecond);
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
