// InvertedIndex::Top: the pruned exact top-k whose scheme inverted_index.h describes.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

#include "slam/io/error.h"
#include "slam/loop/inverted_index.h"

namespace loopbench::loop {
namespace {

using Scored = std::pair<int, double>;  // (image, score)

// The order of the result: higher score first, ties to the lower index (as TopExhaustive).
bool Better(const Scored& a, const Scored& b) { return a.second != b.second ? a.second > b.second : a.first < b.first; }

// The k best images with a positive score offered so far; a heap on Better, so front() is the
// worst of them.
class BestK {
 public:
  explicit BestK(int k) : k_(static_cast<std::size_t>(k)) { items_.reserve(k_); }
  bool full() const { return items_.size() == k_; }
  double worst() const { return items_.front().second; }
  void Offer(int image, double score) {
    if (!(score > 0)) return;
    const Scored item(image, score);
    if (!full()) {
      items_.push_back(item);
      std::push_heap(items_.begin(), items_.end(), Better);
    } else if (Better(item, items_.front())) {
      std::pop_heap(items_.begin(), items_.end(), Better);
      items_.back() = item;
      std::push_heap(items_.begin(), items_.end(), Better);
    }
  }
  std::vector<Scored> Sorted() && {
    std::sort(items_.begin(), items_.end(), Better);
    return std::move(items_);
  }

 private:
  std::size_t k_;
  std::vector<Scored> items_;
};

struct QueryWord {
  int word;
  float weight;  // what the partial sums use
  double exact_weight;
};

// Beyond this vocabulary a dense copy of the query costs more than merging it with each image.
constexpr int kMaxDenseWords = 1 << 16;

// Partial score of an image already scored exactly: no bound can bring it back.
constexpr float kScored = -std::numeric_limits<float>::infinity();

// Images are scanned in blocks whose maximum (or any-passes flag) vectorises; only the rare
// blocks that hold a hit are looked at image by image.
constexpr int kBlock = 64;

// The `count` images with the largest partial scores not yet scored exactly (fewer if fewer), in
// no order. With at least `count` blocks, the count-th largest block maximum t bounds the count-th
// largest partial score from below (count blocks each hold one image >= t), so only the blocks
// reaching t are searched.
std::vector<int> LargestPartials(const std::vector<float>& partial, int count) {
  const int n = static_cast<int>(partial.size());
  if (count <= 0 || n == 0) return {};
  count = std::min(count, n);
  const int block = std::clamp(n / count, 1, kBlock);
  const int num_blocks = (n + block - 1) / block;
  std::vector<float> block_max(num_blocks);
  for (int b = 0; b < num_blocks; ++b) {
    const int end = std::min(n, (b + 1) * block);
    float m = kScored;
    for (int i = b * block; i < end; ++i) m = partial[i] > m ? partial[i] : m;
    block_max[b] = m;
  }
  std::vector<float> sorted = block_max;
  std::nth_element(sorted.begin(), sorted.begin() + (count - 1), sorted.end(), std::greater<>());
  const float t = sorted[count - 1];
  std::vector<std::pair<float, int>> hits;
  for (int b = 0; b < num_blocks; ++b) {
    if (block_max[b] < t) continue;
    for (int i = b * block; i < std::min(n, (b + 1) * block); ++i) {
      if (partial[i] >= t && partial[i] != kScored) hits.emplace_back(partial[i], i);
    }
  }
  const std::size_t keep = std::min<std::size_t>(hits.size(), static_cast<std::size_t>(count));
  if (keep < hits.size()) std::nth_element(hits.begin(), hits.begin() + keep, hits.end(), std::greater<>());
  std::vector<int> images;
  for (std::size_t h = 0; h < keep; ++h) images.push_back(hits[h].second);
  return images;
}

// (bound, image) for every image in [begin, end) whose partial + rest * tail reaches `threshold`,
// with the bound in double. The block filter runs in float, `slack` below the threshold.
void CollectCandidates(const std::vector<float>& partial, const float* tail, double rest, double threshold, double slack, int begin,
                       int end, std::vector<std::pair<double, int>>& out) {
  const float rest_f = static_cast<float>(rest);
  const float threshold_f = static_cast<float>(threshold - slack);
  for (int b = begin; b < end; b += kBlock) {
    const int block_end = std::min(end, b + kBlock);
    bool any = false;
    for (int i = b; i < block_end; ++i) any |= partial[i] + rest_f * tail[i] >= threshold_f;
    if (!any) continue;
    for (int i = b; i < block_end; ++i) {
      const double bound = partial[i] + rest * tail[i];
      if (bound >= threshold) out.emplace_back(bound, i);
    }
  }
}

}  // namespace

std::vector<Scored> InvertedIndex::Top(const BowVector& query, int k, TopSummary* out) const {
  TopSummary local;
  TopSummary& summary = out != nullptr ? *out : local;
  summary = TopSummary();
  bool regular_query = true;
  for (std::size_t i = 0; i < query.entries.size(); ++i) {
    const auto& [word, weight] = query.entries[i];
    LB_CHECK(word >= 0 && word < num_words(), "word id out of range");
    if (!PrunableWeight(weight) || (i > 0 && word <= query.entries[i - 1].first)) regular_query = false;
  }
  summary.num_query_words = static_cast<int>(query.entries.size());
  if (k <= 0) return {};
  auto exhaustive = [&] {
    summary.pruned = false;
    summary.words_accumulated = summary.num_query_words;
    for (const auto& entry : query.entries) summary.postings_walked += postings_[entry.first].size();
    return TopExhaustive(query, k);
  };
  const int n = num_images_;
  if (!regular_ || !regular_query || n < options_.min_images_to_prune || 4 * static_cast<std::int64_t>(k) >= n) return exhaustive();

  std::vector<QueryWord> words;
  for (const auto& [word, weight] : query.entries) {
    if (weight != 0) words.push_back({word, static_cast<float>(weight), weight});
  }
  std::sort(words.begin(), words.end(), [&](const QueryWord& a, const QueryWord& b) { return rank_of_word_[a.word] < rank_of_word_[b.word]; });
  const std::size_t m = words.size();
  // rest2[j]: the query's squared norm on words[j..m), summed from the end (no cancellation).
  std::vector<double> rest2(m + 1, 0.0);
  for (std::size_t j = m; j-- > 0;) rest2[j] = rest2[j + 1] + words[j].exact_weight * words[j].exact_weight;
  if (rest2[0] == 0) return {};  // every weight 0: no score is positive
  // Every |partial| and bound is at most |q| max|d|. A float partial sum of up to m products (of
  // float query weights) lies within (m + 2) 2^-24 of that of the true partial score; twice it,
  // plus slack for the double rounding of the bound and the exact score, covers every error.
  const double scale = std::sqrt(rest2[0]) * max_image_norm_;
  const double margin = (2.0 * static_cast<double>(m) + 8) * 0x1p-24 * scale;
  // A bound evaluated in float errs by a few 2^-24 of 2 scale more.
  const double float_slack = 0x1p-20 * scale;

  std::vector<double> dense_query;
  if (num_words() <= kMaxDenseWords) {
    dense_query.assign(num_words(), 0.0);
    for (const auto& [word, weight] : query.entries) dense_query[word] = weight;
  }
  auto exact = [&](int image) { return dense_query.empty() ? ExactScore(image, query) : ExactScore(image, dense_query); };

  std::vector<float> partial(n, 0.0f);
  std::size_t j = 0;
  auto accumulate = [&](const QueryWord& q) {
    for (const auto& [image, weight] : postings_[q.word]) partial[image] += q.weight * weight;
    summary.postings_walked += postings_[q.word].size();
  };
  const double checkpoint_rest2 = (1.0 - options_.checkpoint_mass) * rest2[0];
  while (j < m && rest2[j] > checkpoint_rest2) accumulate(words[j++]);

  // A first k-th score: the best partial scores, scored exactly.
  BestK best(k);
  const int num_seeds = static_cast<int>(std::min<std::int64_t>(n, static_cast<std::int64_t>(options_.seeds_per_k) * k));
  for (int image : LargestPartials(partial, num_seeds)) {
    best.Offer(image, exact(image));
    partial[image] = kScored;
    ++summary.images_scored;
  }
  // Fewer than k of the best partial scores are positive: the database barely shares words with
  // the query, and the exhaustive walk is cheap.
  if (!best.full()) return exhaustive();

  // Accumulate further while the images that could still beat the k-th score (predicted from the
  // probes) would cost more to score exactly than the next, longer, list costs to walk.
  const int num_probe_blocks = std::max(1, std::min(n, options_.num_probe_images) / kBlock);
  const int num_probes = num_probe_blocks * std::min(n, kBlock);
  while (j < m) {
    const double rest = std::sqrt(rest2[j]);
    const float* tail = tail_norms_[cut_of_word_[words[j].word]].data();
    const float rest_f = static_cast<float>(rest);
    const float threshold_f = static_cast<float>(best.worst() - margin - float_slack);
    int alive = 0;
    for (int b = 0; b < num_probe_blocks; ++b) {
      const int begin = static_cast<int>(static_cast<std::int64_t>(b) * n / num_probe_blocks);
      const int end = std::min(n, begin + kBlock);
      for (int i = begin; i < end; ++i) alive += partial[i] + rest_f * tail[i] >= threshold_f;
    }
    const double predicted = static_cast<double>(alive) * n / num_probes;
    if (predicted * options_.rescore_cost <= static_cast<double>(postings_[words[j].word].size())) break;
    accumulate(words[j++]);
  }
  summary.words_accumulated = static_cast<int>(j);

  // Every image whose partial score plus the Cauchy-Schwarz bound on the words not accumulated
  // (all ranked at or after the cut) reaches the k-th score is a candidate; they are scored
  // exactly, best bound first, until the next bound falls below the k-th score.
  const double rest = std::sqrt(rest2[j]);
  const float* tail = tail_norms_[j < m ? cut_of_word_[words[j].word] : 0].data();
  std::vector<std::pair<double, int>> candidates;
  CollectCandidates(partial, tail, rest, best.worst() - margin, float_slack, 0, n, candidates);
  std::sort(candidates.begin(), candidates.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  for (const auto& [bound, image] : candidates) {
    if (bound < best.worst() - margin) break;
    best.Offer(image, exact(image));
    ++summary.images_scored;
  }
  summary.pruned = true;
  return std::move(best).Sorted();
}

}  // namespace loopbench::loop
