// The inverted index of seed 001's similarity: for every word the images that contain it and
// their weight, so a query touches only the images sharing a word with it.
//
// Top(query, k) returns exactly the ranking TopExhaustive (and so Scores()) gives, with the same
// scores bit for bit, without walking every posting list the query touches (the appearance issue
// asks for a query that grows sub-linearly with the database). The pruning (inverted_index_top.cc):
//   * words are ranked rarest first by the length of their posting lists; the query's words are
//     accumulated in that order into partial scores, so the short, heavy (high-idf) lists go first;
//   * once the words before a cut are done, what the rest can add to image d is at most
//     ||q_rest|| * ||d_tail|| (Cauchy-Schwarz), d_tail = d's weights on the words ranked at or after
//     the cut. Every image keeps that tail norm at `num_tail_cuts` ranks; common words carry little
//     tf-idf weight in both vectors, so both norms are small;
//   * the query stops accumulating when the images whose partial + bound can still reach the k-th
//     exact score found so far are predicted to cost less to score exactly than the next list; only
//     those images are scored exactly, from a forward copy of their vectors, adding the same
//     products in the same (word) order as Scores(). A rounding margin keeps every bound above the
//     double score it bounds, so ties at the k-th score are never lost.
// Impact-ordered lists with a threshold-algorithm or MaxScore stop prune little on tf-idf vectors
// of ~115 words out of 1000: on the benchmark's 100k-image database the per-list maximum weights
// of a query sum to ~2.9 against a 10th score of ~0.24, and even told the true 10th score and
// free to stop at the best word, a MaxScore split walks 56% of the postings; this bound, 29%.
// Memory: the forward copy doubles the 8 bytes per (image, word) of the lists, and the tail norms
// add 4 bytes per image per cut. Top never writes to the index: concurrent queries are safe.
#pragma once

#include <cstddef>
#include <utility>
#include <vector>

#include "slam/loop/tfidf.h"

namespace loopbench::loop {

struct InvertedIndexOptions {
  // Word ranks at which every image keeps its tail norm (4 bytes per image per cut). The cuts split
  // the postings into equal shares, so they crowd where the common words are; a query's bound uses
  // the last cut before its first word not accumulated. 16, 32 and 64 ran equally fast.
  int num_tail_cuts = 16;
  // Share of the query's squared norm accumulated before the best partial scores are scored
  // exactly for a first k-th score. Of 0.3 .. 0.9, 0.8 gave the fastest queries on the benchmark:
  // earlier partial scores pick worse seeds, later ones leave less to prune.
  double checkpoint_mass = 0.8;
  // Images scored exactly at that checkpoint: seeds_per_k * k best partial scores (2: as fast as
  // 4 or 8 and half the exact scores).
  int seeds_per_k = 2;
  // Images sampled, in runs of 64 consecutive ones for the cache, to predict how many candidates
  // stopping now would leave.
  int num_probe_images = 512;
  // Cost of scoring one image exactly, in posting steps (one step: one image's weight of one
  // word added to its partial score); the stop rule compares the predicted candidates times this
  // with the next list's length. An exact score reads ~115 words, a cache miss away.
  double rescore_cost = 100;
  // Below this many images Top scores exhaustively: the bookkeeping costs about what it saves
  // (at 1000 images both take ~0.02 ms on the benchmark).
  int min_images_to_prune = 1000;

  void Check() const;
};

// Non-zero weights within this magnitude keep float products of two of them normal.
inline constexpr double kMinPrunedWeight = 0x1p-40;
inline constexpr double kMaxPrunedWeight = 0x1p40;
inline bool PrunableWeight(double weight) {
  const double magnitude = weight < 0 ? -weight : weight;
  return weight == 0 || (magnitude >= kMinPrunedWeight && magnitude <= kMaxPrunedWeight);
}

// What one Top query did, for benchmarks and tests.
struct TopSummary {
  bool pruned = false;               // false: answered by TopExhaustive
  int num_query_words = 0;
  int words_accumulated = 0;         // whose posting lists were walked (all of them when exhaustive)
  std::size_t postings_walked = 0;   // posting entries added to partial scores
  int images_scored = 0;             // scored exactly from the forward copy
};

class InvertedIndex {
 public:
  explicit InvertedIndex(int num_words);
  InvertedIndex(int num_words, const InvertedIndexOptions& options);

  // Adds an image; returns its index (0, 1, 2, ... in the order of Add).
  int Add(const BowVector& vector);

  // Cosine similarity of `query` to every image added so far (size() values); weights are stored
  // as float, so scores agree with CosineSimilarity to ~1e-7.
  std::vector<double> Scores(const BowVector& query) const;

  // The `k` most similar images with a positive score, best first (ties: lower index first),
  // through the pruned search above. Same images and same scores as TopExhaustive; it falls back
  // to it below min_images_to_prune images, for k >= size() / 4, for vectors outside BowVector's
  // contract (unsorted or repeated words, non-finite weights, or a non-zero weight outside
  // 2^-40 .. 2^40 in magnitude, where float partial sums could underflow), and when fewer than k
  // of the best partial scores turn out positive (fewer than about k images share a word).
  std::vector<std::pair<int, double>> Top(const BowVector& query, int k, TopSummary* summary = nullptr) const;

  // The same ranking from Scores(): every posting list of the query's words, walked in full.
  // The reference Top is tested against, and the benchmark's baseline.
  std::vector<std::pair<int, double>> TopExhaustive(const BowVector& query, int k) const;

  int size() const { return num_images_; }
  int num_words() const { return static_cast<int>(postings_.size()); }
  const InvertedIndexOptions& options() const { return options_; }

 private:
  // Ranks the words by posting-list length, places the cuts and recomputes every tail norm; Add
  // calls it whenever the database has doubled, so the work is O(1) per posting over all adds.
  void RankWords();
  void AppendTailNorms(int image);
  // The exact score of one image, as Scores() computes it: through `dense_query[w]` (the query's
  // weight of word w), or by merging with the query's entries when a dense copy is too large.
  double ExactScore(int image, const std::vector<double>& dense_query) const;
  double ExactScore(int image, const BowVector& query) const;

  InvertedIndexOptions options_;
  std::vector<std::vector<std::pair<int, float>>> postings_;  // word -> (image, weight)
  int num_images_ = 0;

  // The forward copy: image i's words and weights at [image_begin_[i], image_begin_[i + 1]).
  std::vector<int> image_words_;
  std::vector<float> image_weights_;
  std::vector<std::size_t> image_begin_ = {0};
  // False once an added vector breaks BowVector's contract; Top then stays exhaustive.
  bool regular_ = true;
  double max_image_norm_ = 0;  // of the stored (float) weights, for the rounding margin

  std::vector<int> rank_of_word_;     // 0 = shortest posting list (at the last RankWords)
  std::vector<int> cut_of_word_;      // the last cut at or before the word's rank
  std::vector<int> cut_rank_;         // up to num_tail_cuts ranks, increasing, cut_rank_[0] = 0
  std::vector<std::vector<float>> tail_norms_;  // [cut][image], rounded up
  int ranked_at_size_ = 0;
};

}  // namespace loopbench::loop
