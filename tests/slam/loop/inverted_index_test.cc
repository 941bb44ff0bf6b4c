#include "slam/loop/inverted_index.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>

namespace loopbench::loop {
namespace {

using Ranking = std::vector<std::pair<int, double>>;

constexpr int kNumWords = 1000;

// Words of one image drawn Zipf-like over the vocabulary (rank r with weight 1 / (r + 10), as
// the appearance benchmark draws them): a few words lie in most images, as SIFT words do.
std::vector<int> ZipfWords(std::mt19937_64& rng, int num_words, int count) {
  std::vector<double> cdf(num_words);
  double sum = 0;
  for (int r = 0; r < num_words; ++r) cdf[r] = (sum += 1.0 / (r + 10));
  std::uniform_real_distribution<double> u(0, sum);
  std::vector<int> words;
  for (int i = 0; i < count; ++i) words.push_back(static_cast<int>(std::lower_bound(cdf.begin(), cdf.end(), u(rng)) - cdf.begin()));
  return words;
}

struct Database {
  std::vector<double> idf;
  std::vector<BowVector> images;
};

Database ZipfDatabase(std::uint64_t seed, int num_images, int num_words = kNumWords) {
  std::mt19937_64 rng(seed);
  std::vector<std::vector<int>> words;
  for (int i = 0; i < num_images; ++i) words.push_back(ZipfWords(rng, num_words, 150));
  Database db;
  db.idf = IdfWeights(DocumentCounts(words, num_words), words.size());
  for (const auto& w : words) db.images.push_back(TfIdfVector(w, db.idf));
  return db;
}

// The ranking straight from Scores(): positive scores, best first, ties to the lower index.
Ranking RankingFromScores(const InvertedIndex& index, const BowVector& query, int k) {
  const std::vector<double> scores = index.Scores(query);
  Ranking all;
  for (int i = 0; i < index.size(); ++i) {
    if (scores[i] > 0) all.emplace_back(i, scores[i]);
  }
  std::stable_sort(all.begin(), all.end(), [](const auto& a, const auto& b) { return a.second > b.second; });
  all.resize(std::min<std::size_t>(all.size(), static_cast<std::size_t>(std::max(0, k))));
  return all;
}

// Pruning on small databases too, so that the tests reach it.
InvertedIndexOptions AlwaysPrune() {
  InvertedIndexOptions options;
  options.min_images_to_prune = 0;
  return options;
}

InvertedIndex Build(const std::vector<BowVector>& images, const InvertedIndexOptions& options, int num_words = kNumWords) {
  InvertedIndex index(num_words, options);
  for (const auto& image : images) index.Add(image);
  return index;
}

TEST(InvertedIndexTop, EqualsScoresRankingOnZipfDatabases) {
  int pruned = 0, queries = 0;
  for (std::uint64_t seed : {1u, 2u, 3u, 4u}) {
    const Database db = ZipfDatabase(seed, 3000);
    const InvertedIndex index = Build(db.images, AlwaysPrune());
    std::mt19937_64 rng(100 + seed);
    for (int q = 0; q < 6; ++q) {
      const BowVector query = TfIdfVector(ZipfWords(rng, kNumWords, 150), db.idf);
      for (int k : {1, 5, 50, 3001}) {
        TopSummary summary;
        const Ranking top = index.Top(query, k, &summary);
        // Same images, same order and the same doubles (not merely close ones).
        EXPECT_EQ(top, RankingFromScores(index, query, k)) << "seed " << seed << " query " << q << " k " << k;
        EXPECT_EQ(top, index.TopExhaustive(query, k));
        ++queries;
        pruned += summary.pruned;
      }
    }
  }
  // k = 1, 5 and 50 of 3000 images take the pruned path; k > size falls back.
  EXPECT_EQ(pruned, queries * 3 / 4);
}

TEST(InvertedIndexTop, QueryThatIsAnImageFindsItFirst) {
  const Database db = ZipfDatabase(5, 3000);
  const InvertedIndex index = Build(db.images, AlwaysPrune());
  for (int i : {0, 1234, 2999}) {
    const Ranking top = index.Top(db.images[i], 5);
    ASSERT_FALSE(top.empty());
    EXPECT_EQ(top[0].first, i);
    EXPECT_NEAR(top[0].second, 1.0, 1e-6);
    EXPECT_EQ(top, RankingFromScores(index, db.images[i], 5));
  }
}

TEST(InvertedIndexTop, WalksFewerPostingsThanExhaustive) {
  const Database db = ZipfDatabase(6, 20000);
  const InvertedIndex index(Build(db.images, InvertedIndexOptions()));
  std::mt19937_64 rng(60);
  std::size_t walked = 0, exhaustive = 0;
  for (int q = 0; q < 8; ++q) {
    const BowVector query = TfIdfVector(ZipfWords(rng, kNumWords, 150), db.idf);
    TopSummary summary;
    EXPECT_EQ(index.Top(query, 10, &summary), RankingFromScores(index, query, 10));
    EXPECT_TRUE(summary.pruned);
    EXPECT_LT(summary.words_accumulated, summary.num_query_words);
    EXPECT_LT(summary.images_scored, 2000);
    walked += summary.postings_walked;
    TopSummary all;
    index.Top(query, index.size(), &all);  // k >= size / 4: the exhaustive walk
    EXPECT_FALSE(all.pruned);
    EXPECT_EQ(all.words_accumulated, all.num_query_words);
    exhaustive += all.postings_walked;
  }
  // On this database the bound leaves about a third of the postings (benchmark: 0.3 at 100k).
  EXPECT_LT(walked, exhaustive / 2);
}

TEST(InvertedIndexTop, TiesGoToTheLowerIndex) {
  // 300 distinct vectors, each added 10 times in shuffled order: every score comes in groups of
  // 10 equal doubles, so k = 5 and k = 15 cut through a group.
  const Database distinct = ZipfDatabase(7, 300);
  std::vector<int> order;
  for (int copy = 0; copy < 10; ++copy) {
    for (int i = 0; i < 300; ++i) order.push_back(i);
  }
  std::mt19937_64 rng(70);
  std::shuffle(order.begin(), order.end(), rng);
  std::vector<BowVector> images;
  for (int i : order) images.push_back(distinct.images[i]);
  const InvertedIndex index = Build(images, AlwaysPrune());
  for (int source : {0, 17, 299}) {
    const BowVector& query = distinct.images[source];
    for (int k : {5, 15}) {
      TopSummary summary;
      const Ranking top = index.Top(query, k, &summary);
      EXPECT_TRUE(summary.pruned);
      EXPECT_EQ(top, RankingFromScores(index, query, k));
      // The first 10 are the copies of the query itself, in index order.
      std::vector<int> copies;
      for (int i = 0; i < static_cast<int>(order.size()); ++i) {
        if (order[i] == source) copies.push_back(i);
      }
      for (int r = 0; r < std::min(k, 10); ++r) EXPECT_EQ(top[r].first, copies[r]) << r;
      for (int r = 1; r < std::min(k, 10); ++r) EXPECT_EQ(top[r].second, top[0].second);
    }
  }
}

TEST(InvertedIndexTop, TiesSurviveTheFloatPartialScores) {
  // Every list accumulated (no stop) and nothing learnt first: the bounds are the float partial
  // scores themselves, which round either side of the double scores they bound. A tie at the k-th
  // score is kept only through the rounding margin.
  InvertedIndexOptions options = AlwaysPrune();
  options.checkpoint_mass = 0;
  options.seeds_per_k = 1;
  options.rescore_cost = 1e30;
  const Database distinct = ZipfDatabase(14, 200);
  std::vector<int> order;
  for (int copy = 0; copy < 10; ++copy) {
    for (int i = 0; i < 200; ++i) order.push_back(i);
  }
  std::mt19937_64 rng(140);
  std::shuffle(order.begin(), order.end(), rng);
  std::vector<BowVector> images;
  for (int i : order) images.push_back(distinct.images[i]);
  const InvertedIndex index = Build(images, options);
  for (int source = 0; source < 40; ++source) {
    for (int k : {5, 15, 25}) {
      TopSummary summary;
      EXPECT_EQ(index.Top(distinct.images[source], k, &summary), RankingFromScores(index, distinct.images[source], k)) << source << " " << k;
      EXPECT_TRUE(summary.pruned);
      EXPECT_EQ(summary.words_accumulated, summary.num_query_words);
    }
  }
}

TEST(InvertedIndexTop, EmptyQueryAndEmptyIndex) {
  const Database db = ZipfDatabase(8, 3000);
  const InvertedIndex index = Build(db.images, AlwaysPrune());
  EXPECT_TRUE(index.Top(BowVector(), 5).empty());
  BowVector zero_weights;
  zero_weights.entries = {{3, 0.0}, {40, 0.0}};
  EXPECT_TRUE(index.Top(zero_weights, 5).empty());
  EXPECT_TRUE(index.Top(db.images[0], 0).empty());

  const InvertedIndex empty(kNumWords, AlwaysPrune());
  EXPECT_EQ(empty.size(), 0);
  EXPECT_TRUE(empty.Top(db.images[0], 5).empty());
  BowVector out_of_range;
  out_of_range.entries = {{kNumWords, 1.0}};
  EXPECT_THROW(empty.Top(out_of_range, 5), std::logic_error);
  EXPECT_THROW(index.Top(out_of_range, 5), std::logic_error);

  // A rejected image leaves the index as it was.
  InvertedIndex growing = Build({db.images.begin(), db.images.begin() + 1500}, AlwaysPrune());
  BowVector bad = db.images[1500];
  bad.entries.push_back({kNumWords, 0.1});
  EXPECT_THROW(growing.Add(bad), std::logic_error);
  EXPECT_EQ(growing.size(), 1500);
  EXPECT_EQ(growing.Add(db.images[1500]), 1500);
  EXPECT_EQ(growing.Top(db.images[1500], 10), RankingFromScores(growing, db.images[1500], 10));
}

TEST(InvertedIndexTop, ImagesAddedAfterAQuery) {
  const Database db = ZipfDatabase(9, 6000);
  InvertedIndex index(kNumWords, AlwaysPrune());
  std::mt19937_64 rng(90);
  std::vector<BowVector> queries;
  for (int q = 0; q < 4; ++q) queries.push_back(TfIdfVector(ZipfWords(rng, kNumWords, 150), db.idf));
  // 1500 -> 1501 (no re-ranking of the words) -> 6000 (re-ranked at 2048 and 4096 images).
  for (int i = 0; i < 1500; ++i) index.Add(db.images[i]);
  for (int target : {1501, 6000}) {
    for (const auto& query : queries) EXPECT_EQ(index.Top(query, 10), RankingFromScores(index, query, 10)) << index.size();
    const Ranking before = index.Top(queries[0], 10);
    while (index.size() < target) index.Add(db.images[index.size()]);
    const Ranking after = index.Top(queries[0], 10);
    EXPECT_EQ(after, RankingFromScores(index, queries[0], 10)) << index.size();
    // The added images compete: the 10th score cannot fall.
    EXPECT_GE(after.back().second, before.back().second);
  }
  // The newest image is found by its own vector.
  EXPECT_EQ(index.Top(db.images[5999], 1), (Ranking{{5999, index.Scores(db.images[5999])[5999]}}));
}

TEST(InvertedIndexTop, SignedUnnormalisedWeights) {
  // Cauchy-Schwarz holds for any vectors: weights of either sign and any norm stay exact.
  std::mt19937_64 rng(11);
  std::normal_distribution<double> gauss(0.0, 3.0);
  auto random_vector = [&] {
    BowVector v;
    for (int w : ZipfWords(rng, kNumWords, 60)) v.entries.emplace_back(w, 0.0);
    std::sort(v.entries.begin(), v.entries.end());
    v.entries.erase(std::unique(v.entries.begin(), v.entries.end(), [](const auto& a, const auto& b) { return a.first == b.first; }), v.entries.end());
    for (auto& entry : v.entries) entry.second = gauss(rng);
    return v;
  };
  std::vector<BowVector> images;
  for (int i = 0; i < 3000; ++i) images.push_back(random_vector());
  const InvertedIndex index = Build(images, AlwaysPrune());
  for (int q = 0; q < 10; ++q) {
    const BowVector query = random_vector();
    for (int k : {1, 5, 50}) {
      TopSummary summary;
      EXPECT_EQ(index.Top(query, k, &summary), RankingFromScores(index, query, k)) << q << " " << k;
      EXPECT_TRUE(summary.pruned);
    }
  }
}

TEST(InvertedIndexTop, LargeVocabularyMergesInsteadOfADenseQuery) {
  const int num_words = 100000;  // beyond the dense query copy
  const Database db = ZipfDatabase(12, 3000, num_words);
  const InvertedIndex index = Build(db.images, AlwaysPrune(), num_words);
  std::mt19937_64 rng(120);
  for (int q = 0; q < 4; ++q) {
    const BowVector query = TfIdfVector(ZipfWords(rng, num_words, 150), db.idf);
    TopSummary summary;
    EXPECT_EQ(index.Top(query, 5, &summary), RankingFromScores(index, query, 5));
    EXPECT_TRUE(summary.pruned);
  }
}

TEST(InvertedIndexTop, VectorsOutsideTheContractFallBack) {
  const Database db = ZipfDatabase(13, 3000);
  InvertedIndex index = Build(db.images, AlwaysPrune());
  // An unsorted query (Scores adds in its order): exhaustive, same ranking.
  BowVector reversed = db.images[3];
  std::reverse(reversed.entries.begin(), reversed.entries.end());
  TopSummary summary;
  EXPECT_EQ(index.Top(reversed, 5, &summary), RankingFromScores(index, reversed, 5));
  EXPECT_FALSE(summary.pruned);
  index.Top(db.images[3], 5, &summary);
  EXPECT_TRUE(summary.pruned);
  // Weights so small that float products would underflow: exhaustive, same ranking.
  BowVector tiny = db.images[3];
  for (auto& entry : tiny.entries) entry.second *= 1e-30;
  EXPECT_EQ(index.Top(tiny, 5, &summary), RankingFromScores(index, tiny, 5));
  EXPECT_FALSE(summary.pruned);
  EXPECT_FALSE(index.Top(tiny, 5).empty());
  // An image with a repeated word: the whole index stays exhaustive from then on.
  BowVector repeated;
  repeated.entries = {{5, 0.5}, {5, 0.5}, {9, 0.7}};
  index.Add(repeated);
  EXPECT_EQ(index.Top(db.images[3], 5, &summary), RankingFromScores(index, db.images[3], 5));
  EXPECT_FALSE(summary.pruned);
}

TEST(InvertedIndexTop, DefaultOptionsAreValidAndBadOnesThrow) {
  InvertedIndexOptions options;
  EXPECT_NO_THROW(options.Check());
  options.num_tail_cuts = 0;
  EXPECT_THROW(options.Check(), std::logic_error);
  options = InvertedIndexOptions();
  options.checkpoint_mass = 1.5;
  EXPECT_THROW(InvertedIndex(10, options), std::logic_error);
}

}  // namespace
}  // namespace loopbench::loop
