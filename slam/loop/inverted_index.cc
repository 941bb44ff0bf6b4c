#include "slam/loop/inverted_index.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "slam/io/error.h"

namespace loopbench::loop {
namespace {

// Rounded towards +infinity, so that a stored norm never undercuts the true one.
float RoundUp(double x) {
  float f = static_cast<float>(x);
  if (static_cast<double>(f) < x) f = std::nextafter(f, std::numeric_limits<float>::infinity());
  return f;
}

// The first ranking waits for a few images; before it, the word order is the word id.
constexpr int kFirstRankingSize = 32;

}  // namespace

void InvertedIndexOptions::Check() const {
  LB_CHECK(num_tail_cuts >= 1, "num_tail_cuts must be >= 1");
  LB_CHECK(checkpoint_mass >= 0 && checkpoint_mass <= 1, "checkpoint_mass must lie in [0, 1]");
  LB_CHECK(seeds_per_k >= 1, "seeds_per_k must be >= 1");
  LB_CHECK(num_probe_images >= 1, "num_probe_images must be >= 1");
  LB_CHECK(rescore_cost >= 0, "rescore_cost must be >= 0");
  LB_CHECK(min_images_to_prune >= 0, "min_images_to_prune must be >= 0");
}

InvertedIndex::InvertedIndex(int num_words) : InvertedIndex(num_words, InvertedIndexOptions()) {}

InvertedIndex::InvertedIndex(int num_words, const InvertedIndexOptions& options) : options_(options), postings_(num_words) {
  options_.Check();
  RankWords();
}

int InvertedIndex::Add(const BowVector& vector) {
  // Checked first, so that a bad word leaves the index as it was.
  for (const auto& entry : vector.entries) LB_CHECK(entry.first >= 0 && entry.first < num_words(), "word id out of range");
  const int image = num_images_;
  double norm2 = 0;
  for (size_t i = 0; i < vector.entries.size(); ++i) {
    const auto& [word, weight] = vector.entries[i];
    const float stored = static_cast<float>(weight);
    postings_[word].emplace_back(image, stored);
    image_words_.push_back(word);
    image_weights_.push_back(stored);
    norm2 += static_cast<double>(stored) * stored;
    if (!PrunableWeight(stored) || (i > 0 && word <= vector.entries[i - 1].first)) regular_ = false;
  }
  image_begin_.push_back(image_words_.size());
  max_image_norm_ = std::max(max_image_norm_, std::sqrt(norm2));
  ++num_images_;
  if (num_images_ >= 2 * std::max(ranked_at_size_, kFirstRankingSize / 2)) {
    RankWords();
  } else {
    AppendTailNorms(image);
  }
  return image;
}

std::vector<double> InvertedIndex::Scores(const BowVector& query) const {
  std::vector<double> scores(num_images_, 0.0);
  for (const auto& [word, weight] : query.entries) {
    LB_CHECK(word >= 0 && word < num_words(), "word id out of range");
    for (const auto& [image, image_weight] : postings_[word]) scores[image] += weight * image_weight;
  }
  return scores;
}

std::vector<std::pair<int, double>> InvertedIndex::TopExhaustive(const BowVector& query, int k) const {
  const std::vector<double> scores = Scores(query);
  std::vector<std::pair<int, double>> top;
  for (int i = 0; i < num_images_; ++i) {
    if (scores[i] > 0) top.emplace_back(i, scores[i]);
  }
  auto better = [](const auto& a, const auto& b) { return a.second != b.second ? a.second > b.second : a.first < b.first; };
  const size_t keep = std::min<size_t>(top.size(), static_cast<size_t>(std::max(0, k)));
  std::partial_sort(top.begin(), top.begin() + keep, top.end(), better);
  top.resize(keep);
  return top;
}

void InvertedIndex::RankWords() {
  const int n = num_words();
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return postings_[a].size() < postings_[b].size(); });
  rank_of_word_.assign(n, 0);
  for (int r = 0; r < n; ++r) rank_of_word_[order[r]] = r;

  // Cuts at equal shares of the postings (of the words, while there are none), so they crowd
  // where the long lists are: the end of the order, where a query stops.
  const int num_cuts = std::max(1, std::min(options_.num_tail_cuts, n));
  std::size_t total = 0;
  for (const auto& list : postings_) total += list.size();
  cut_rank_.assign(1, 0);
  std::size_t cumulative = 0;
  for (int r = 0; r < n && static_cast<int>(cut_rank_.size()) < num_cuts; ++r) {
    const std::size_t before = total > 0 ? cumulative : static_cast<std::size_t>(r);
    const std::size_t all = total > 0 ? total : static_cast<std::size_t>(n);
    const std::size_t next = cut_rank_.size();
    if (r > cut_rank_.back() && before * num_cuts >= next * all) cut_rank_.push_back(r);
    cumulative += postings_[order[r]].size();
  }
  cut_of_word_.assign(n, 0);
  for (int w = 0; w < n; ++w) {
    cut_of_word_[w] = static_cast<int>(std::upper_bound(cut_rank_.begin(), cut_rank_.end(), rank_of_word_[w]) - cut_rank_.begin()) - 1;
  }
  tail_norms_.assign(cut_rank_.size(), {});
  for (auto& norms : tail_norms_) norms.reserve(2 * static_cast<std::size_t>(num_images_));
  for (int image = 0; image < num_images_; ++image) AppendTailNorms(image);
  ranked_at_size_ = num_images_;
}

void InvertedIndex::AppendTailNorms(int image) {
  const int num_cuts = static_cast<int>(cut_rank_.size());
  std::vector<double> segment2(num_cuts, 0.0);
  for (std::size_t e = image_begin_[image]; e < image_begin_[image + 1]; ++e) {
    const double w = image_weights_[e];
    segment2[cut_of_word_[image_words_[e]]] += w * w;
  }
  double tail2 = 0;
  for (int c = num_cuts - 1; c >= 0; --c) {
    tail2 += segment2[c];
    tail_norms_[c].push_back(RoundUp(std::sqrt(tail2)));
  }
}

// Scores() adds, image by image, weight * image_weight in the query's (increasing) word order; the
// image's entries are in the same order, so both versions add the same doubles in the same order.
// A word the query weighs 0 adds +-0 there, which leaves any sum unchanged.
double InvertedIndex::ExactScore(int image, const std::vector<double>& dense_query) const {
  // Without a branch: the words the query lacks add 0 * weight = +-0 (weights are finite here).
  double score = 0.0;
  const int* words = image_words_.data();
  const float* weights = image_weights_.data();
  for (std::size_t e = image_begin_[image]; e < image_begin_[image + 1]; ++e) score += dense_query[words[e]] * weights[e];
  return score;
}

double InvertedIndex::ExactScore(int image, const BowVector& query) const {
  double score = 0.0;
  auto q = query.entries.begin();
  for (std::size_t e = image_begin_[image]; e < image_begin_[image + 1] && q != query.entries.end(); ++e) {
    while (q != query.entries.end() && q->first < image_words_[e]) ++q;
    if (q != query.entries.end() && q->first == image_words_[e]) score += q->second * image_weights_[e];
  }
  return score;
}

}  // namespace loopbench::loop
