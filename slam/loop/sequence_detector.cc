#include "slam/loop/sequence_detector.h"

#include <algorithm>
#include <cstddef>
#include <functional>
#include <map>
#include <mutex>
#include <optional>
#include <set>

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "slam/io/error.h"
#include "slam/io/json_file.h"
#include "slam/io/trajectory_io.h"
#include "slam/loop/detector_frames.h"
#include "slam/loop/frame_cache.h"
#include "slam/loop/neighbour_guided.h"
#include "slam/loop/sequence_islands.h"
#include "slam/loop/similarity_matrix.h"
#include "slam/loop/tfidf.h"
#include "slam/loop/triangle_confirmation.h"

namespace loopbench::loop {
namespace {
// The candidate of matrix cell (i, j) of sequence s: frames, sequence, p-value and score.
AppearanceCandidate SequenceCandidate(const SequenceDetectorResult& result, size_t s, int i, int j) {
  AppearanceCandidate c;
  c.query_frame = result.frames[static_cast<size_t>(i)];
  c.match_frame = result.frames[static_cast<size_t>(j)];
  c.sequence = static_cast<int>(s);
  c.p_value = result.p_values[s];
  c.score = 1.0 - c.p_value;
  return c;
}

// Each matrix row's dataset frame, inverted: dataset frame -> matrix row.
std::map<int, int> RowOfFrame(const std::vector<int>& frames) {
  std::map<int, int> row_of;
  for (size_t r = 0; r < frames.size(); ++r) row_of[frames[r]] = static_cast<int>(r);
  return row_of;
}

// Where a pair's loop pose puts the query camera, in the match camera's frame (m).
Eigen::Vector3d QueryCentreInMatch(const AppearanceCandidate& c) { return c.query_from_match.Inverse().translation; }

// The geometry's counts for diagnosis (appearance_candidates.json), whichever pose was kept.
void SetGeometryCounts(const LoopGeometryResult& g, AppearanceCandidate* c) {
  c->matches = g.matches;
  c->essential_inliers = g.essential_inliers;
  c->rms_m = g.rms_m;
  c->rotation_disagreement_deg = g.rotation_disagreement_deg;
}

constexpr const char* kLoneCornerPose =
    "corner pose agrees with no pair the SIFT geometry verified nearby (corner_pose_neighbour_pairs)";
constexpr const char* kLoneGuidedPose =
    "guided pose agrees with no pair the SIFT geometry verified nearby (corner_pose_neighbour_pairs)";
}  // namespace

std::vector<bool> FindLookAlikes(const std::vector<Sequence>& sequences, const std::vector<double>& p_values,
                                 const std::vector<int>& verified_pairs, const SequenceDetectorOptions& options) {
  LB_CHECK(p_values.size() == sequences.size() && verified_pairs.size() == sequences.size(), "one value per sequence");
  std::vector<bool> look_alike(sequences.size(), false);
  if (options.look_alike_ratio <= 0) return look_alike;
  auto passes = [&](size_t s) { return options.significance.Accepts(p_values[s]); };
  auto strength = [&](size_t s) { return sequences[s].eta / static_cast<double>(std::max<size_t>(1, sequences[s].pairs.size())); };
  // Sequences come best first (highest eta), so a stronger one has a lower index.
  for (size_t s = 0; s < sequences.size(); ++s) {
    if (!passes(s) || sequences[s].pairs.empty()) continue;
    std::set<int> queries;
    for (const auto& pair : sequences[s].pairs) queries.insert(pair.first);
    for (size_t r = 0; r < s && !look_alike[s]; ++r) {
      if (!passes(r) || look_alike[r] || verified_pairs[r] == 0) continue;
      int shared = 0;
      std::set<int> counted;
      for (const auto& pair : sequences[r].pairs) {
        if (queries.contains(pair.first) && counted.insert(pair.first).second) ++shared;
      }
      const bool overlapping = shared >= options.look_alike_overlap * static_cast<double>(queries.size());
      look_alike[s] = overlapping && strength(s) < options.look_alike_ratio * strength(r);
    }
  }
  return look_alike;
}

std::vector<bool> FindTransitiveLookAlikes(const std::vector<Sequence>& sequences, const std::vector<bool>& accepted,
                                           const std::vector<bool>& look_alike, const SequenceDetectorOptions& options) {
  LB_CHECK(accepted.size() == sequences.size() && look_alike.size() == sequences.size(), "one flag per sequence");
  std::vector<bool> rejected(sequences.size(), false);
  const int tolerance = options.look_alike_transitive_rows;
  if (tolerance <= 0 || options.look_alike_ratio <= 0) return rejected;
  auto strength = [&](size_t s) { return sequences[s].eta / static_cast<double>(std::max<size_t>(1, sequences[s].pairs.size())); };
  // Per sequence: its match rows for each query row.
  std::vector<std::map<int, std::vector<int>>> rows_of(sequences.size());
  for (size_t s = 0; s < sequences.size(); ++s) {
    for (const auto& [query, match] : sequences[s].pairs) rows_of[s][query].push_back(match);
  }
  auto near = [tolerance](const std::vector<int>& rows, int row) {
    return std::any_of(rows.begin(), rows.end(), [&](int r) { return std::abs(r - row) <= tolerance; });
  };
  // Per accepted r and look-alike l: the query rows that both take somewhere (the same for every s).
  std::map<std::pair<size_t, size_t>, std::vector<int>> shared_rows;
  for (size_t r = 0; r < sequences.size(); ++r) {
    for (size_t l = 0; l < sequences.size() && accepted[r]; ++l) {
      if (!look_alike[l]) continue;
      std::vector<int>& shared = shared_rows[{r, l}];
      for (const auto& [query, matches] : rows_of[r]) {
        if (rows_of[l].contains(query)) shared.push_back(query);
      }
    }
  }
  for (size_t s = 0; s < sequences.size(); ++s) {
    if (!accepted[s] || sequences[s].pairs.empty()) continue;
    for (size_t r = 0; r < sequences.size() && !rejected[s]; ++r) {
      if (r == s || !accepted[r] || !(strength(s) < options.look_alike_ratio * strength(r))) continue;
      for (size_t l = 0; l < sequences.size() && !rejected[s]; ++l) {
        if (!look_alike[l]) continue;
        const std::vector<int>& shared = shared_rows.at({r, l});
        if (shared.empty()) continue;
        int closed = 0;
        for (const auto& [a, b] : sequences[s].pairs) {
          closed += std::any_of(shared.begin(), shared.end(),
                                [&](int q) { return near(rows_of[r].at(q), a) && near(rows_of[l].at(q), b); });
        }
        rejected[s] = closed >= options.look_alike_overlap * static_cast<double>(sequences[s].pairs.size());
      }
    }
  }
  return rejected;
}

SequenceEvidence CountEvidence(const std::vector<AppearanceCandidate*>& tried) {
  SequenceEvidence evidence;
  for (const AppearanceCandidate* c : tried) {
    evidence.confirming_pairs += c->confirms;
    // A pair the geometry verified but that is a temporal neighbour, not a return, says nothing
    // about whether the sequence aligns: it counts neither way. Pairs without a message were
    // not tried (verify_step).
    evidence.tried_pairs += !c->message.empty() && !c->near_neighbour;
  }
  return evidence;
}

bool IsConfirmed(const SequenceEvidence& evidence, const SequenceDetectorOptions& options) {
  return evidence.confirming_pairs >= options.min_verified_pairs &&
         evidence.confirming_pairs >= options.min_verified_fraction * static_cast<double>(evidence.tried_pairs);
}

namespace {
// Two pairs `positions` apart along a sequence agree when their poses put the query camera within
// agreement_m per position of each other (in the match camera's frame) and turn it alike within
// agreement_deg: along a sequence both traversals move on, so the loop pose changes by decimetres
// from pair to pair.
bool PosesAgree(const AppearanceCandidate& a, const AppearanceCandidate& b, int positions, double agreement_m,
                double agreement_deg) {
  const double apart_m = (QueryCentreInMatch(a) - QueryCentreInMatch(b)).norm();
  const double apart_deg = geometry::RotationAngleRad(b.query_from_match.rotation.conjugate() * a.query_from_match.rotation) * 180.0 / M_PI;
  return apart_m <= agreement_m * positions && apart_deg <= agreement_deg;
}

// Pairs for which `subject` holds keep their verdict only when a pair at most `pairs` positions
// away for which `reference` holds puts the query camera within agreement_m per position of
// where this pair's pose puts it, and its rotation within agreement_deg; the others are marked
// not verified with `message`.
template <typename Subject, typename Reference>
void RejectLonePoses(std::vector<AppearanceCandidate*>& sequence, int pairs, double agreement_m, double agreement_deg,
                     Subject subject, Reference reference, const char* message) {
  const int n = static_cast<int>(sequence.size());
  std::vector<bool> agrees(sequence.size(), false);
  for (int k = 0; k < n; ++k) {
    const AppearanceCandidate& c = *sequence[k];
    if (!c.verified || !subject(c)) continue;
    for (int d = -pairs; d <= pairs && !agrees[k]; ++d) {
      if (d == 0 || k + d < 0 || k + d >= n || !reference(*sequence[k + d])) continue;
      agrees[k] = PosesAgree(c, *sequence[k + d], std::abs(d), agreement_m, agreement_deg);
    }
  }
  for (int k = 0; k < n; ++k) {
    AppearanceCandidate& c = *sequence[k];
    if (!c.verified || !subject(c) || agrees[k]) continue;
    c.verified = c.confirms = c.accepted = false;
    c.message = message;
  }
}
}  // namespace

void CheckStereoOnlyNeighbours(std::vector<AppearanceCandidate*>& sequence, const SequenceDetectorOptions& options) {
  if (options.neighbour_pairs == 0) return;
  RejectLonePoses(
      sequence, options.neighbour_pairs, options.neighbour_agreement_m, options.neighbour_agreement_deg,
      [](const AppearanceCandidate& c) { return c.stereo_only; }, [](const AppearanceCandidate& c) { return c.verified; },
      "stereo-only pose agrees with no verified neighbouring pair (neighbour_pairs)");
}

void CheckCornerPoseNeighbours(std::vector<AppearanceCandidate*>& sequence, const SequenceDetectorOptions& options) {
  // The references: pairs the SIFT geometry verified from its ratio-test matches. Both tests read
  // only them, and neither changes them, so their order does not matter.
  const auto ratio_test_verified = [](const AppearanceCandidate& c) { return c.verified && !c.corner_pose && !c.guided; };
  RejectLonePoses(
      sequence, options.corner_pose_neighbour_pairs, options.neighbour_agreement_m, options.neighbour_agreement_deg,
      [](const AppearanceCandidate& c) { return c.corner_pose; }, ratio_test_verified, kLoneCornerPose);
  RejectLonePoses(
      sequence, options.corner_pose_neighbour_pairs, options.neighbour_agreement_m, options.neighbour_agreement_deg,
      [](const AppearanceCandidate& c) { return c.guided; }, ratio_test_verified, kLoneGuidedPose);
}

Eigen::MatrixXd MaskExplainedCells(const Eigen::MatrixXd& matrix, const std::vector<std::vector<std::pair<int, int>>>& explained,
                                   const SequenceOptions& sequence) {
  const int n = static_cast<int>(matrix.rows());
  std::vector<double> valid;
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j + sequence.min_separation <= i; ++j) valid.push_back(matrix(i, j));
  }
  Eigen::MatrixXd masked = matrix;
  if (valid.empty()) return masked;
  std::nth_element(valid.begin(), valid.begin() + static_cast<std::ptrdiff_t>(valid.size() / 2), valid.end());
  const double neutral = valid[valid.size() / 2];
  const int r = sequence.block_radius;
  for (const auto& pairs : explained) {
    for (const auto& [i, j] : pairs) {
      for (int a = std::max(0, i - r); a <= std::min(n - 1, i + r); ++a) {
        for (int b = std::max(0, j - r); b <= std::min(n - 1, j + r); ++b) masked(a, b) = masked(b, a) = neutral;
      }
    }
  }
  return masked;
}

SequenceDetectorResult DetectSequences(const std::vector<BowVector>& vectors, const std::vector<int>& frames, int num_words,
                                       const SequenceDetectorOptions& options) {
  LB_CHECK(vectors.size() == frames.size(), "one frame index per vector");
  SequenceDetectorResult result;
  result.frames = frames;
  result.similarity = SimilarityMatrix(vectors, num_words);
  Eigen::MatrixXd banded = result.similarity;
  ZeroDiagonalBand(banded, options.diagonal_band);
  result.common_mode = RemoveCommonMode(banded, options.common_mode);
  result.cleaned = StandardizeSimilarity(result.common_mode.cleaned, options.diagonal_band, options.standardize);
  result.common_mode.cleaned.resize(0, 0);
  result.sequences = FindSequences(result.cleaned, options.sequence);
  if (options.significance.enabled) result.null = ShuffleNull(result.cleaned, options.sequence, options.significance);
  for (size_t s = 0; s < result.sequences.size(); ++s) {
    const double p = options.significance.enabled ? result.null.PValue(result.sequences[s].eta) : 0.0;
    result.p_values.push_back(p);
  }
  result.look_alike.assign(result.sequences.size(), false);  // decided after the geometry
  for (size_t s = 0; s < result.sequences.size(); ++s) {
    const bool significant = options.significance.Accepts(result.p_values[s]);
    for (const auto& [i, j] : result.sequences[s].pairs) {
      AppearanceCandidate c = SequenceCandidate(result, s, i, j);
      c.significant = c.accepted = significant;
      result.candidates.push_back(c);
    }
  }
  return result;
}

void ExtendAcceptedSequences(const std::vector<bool>& accepted_sequence,
                             const std::function<void(AppearanceCandidate&)>& verify, const SequenceDetectorOptions& options,
                             SequenceDetectorResult* result_ptr) {
  SequenceDetectorResult& result = *result_ptr;
  const size_t num_sequences = result.sequences.size();
  LB_CHECK(accepted_sequence.size() == num_sequences && result.p_values.size() == num_sequences, "one flag per sequence");
  const int rows = static_cast<int>(result.frames.size());
  // One chain per accepted sequence and direction; the chains are independent (each reads the
  // detector's candidates and verifies its own pairs), so they run in parallel, each into its
  // own list, and the lists are appended in sequence and direction order.
  std::vector<std::pair<size_t, int>> chains;
  for (size_t s = 0; s < num_sequences && options.extend_pairs > 0; ++s) {
    if (result.sequences[s].pairs.empty() || !accepted_sequence[s]) continue;
    for (const int direction : {-1, 1}) chains.emplace_back(s, direction);
  }
  std::vector<std::vector<AppearanceCandidate>> chain_pairs(chains.size());
  tbb::parallel_for(std::size_t{0}, chains.size(), [&](std::size_t chain) {
    const auto [s, direction] = chains[chain];
    std::vector<AppearanceCandidate>& extensions = chain_pairs[chain];
    const Sequence& sequence = result.sequences[s];
    std::set<int> rows_used;
    for (const auto& pair : sequence.pairs) rows_used.insert(pair.first);
    const int column_step = sequence.reversed ? -1 : 1;
    auto [i, j] = direction < 0 ? sequence.pairs.front() : sequence.pairs.back();
    // The pair the extension continues from: the end pair (for a corner pose's agreement).
    const AppearanceCandidate* previous = nullptr;
    for (const AppearanceCandidate& c : result.candidates) {
      if (c.sequence == static_cast<int>(s) && c.query_frame == result.frames[static_cast<size_t>(i)] &&
          c.match_frame == result.frames[static_cast<size_t>(j)]) {
        previous = &c;
      }
    }
    if (previous == nullptr || !previous->accepted) return;
    AppearanceCandidate last = *previous;
    int last_step = -1;  // the step of `last` (the end pair: before the first step, k = 0)
    int failures = 0;    // consecutive pairs that did not verify
    for (int k = 0; k < options.extend_pairs; ++k) {
      i += direction;
      // At the matrix's edge the path runs on along the query images only.
      if (j + direction * column_step >= 0 && j + direction * column_step < rows) j += direction * column_step;
      if (i < 0 || i >= rows || i - j < options.sequence.min_separation || rows_used.contains(i)) break;
      AppearanceCandidate c = SequenceCandidate(result, s, i, j);
      c.significant = true;  // its sequence was accepted
      c.extension = true;
      verify(c);
      if (c.verified && (c.corner_pose || c.guided) &&
          !PosesAgree(c, last, k - last_step, options.neighbour_agreement_m, options.neighbour_agreement_deg)) {
        c.verified = c.confirms = false;
        c.message = c.corner_pose ? kLoneCornerPose : kLoneGuidedPose;
      }
      c.accepted = c.verified;
      extensions.push_back(c);
      if (!c.verified) {
        if (++failures > options.extend_max_gap) break;
        continue;
      }
      failures = 0;
      last = c;
      last_step = k;
    }
  });
  for (const auto& pairs : chain_pairs) result.candidates.insert(result.candidates.end(), pairs.begin(), pairs.end());
}

void AcceptTriangleConfirmed(const std::vector<bool>& verified_pair, const std::vector<SequenceEvidence>& evidence,
                             const std::vector<bool>& geometry_run, const SequenceDetectorOptions& options,
                             std::vector<bool>* accepted_sequence_ptr, SequenceDetectorResult* result_ptr) {
  SequenceDetectorResult& result = *result_ptr;
  std::vector<bool>& accepted_sequence = *accepted_sequence_ptr;
  const size_t num_sequences = result.sequences.size();
  LB_CHECK(verified_pair.size() <= result.candidates.size() && evidence.size() == num_sequences &&
               geometry_run.size() == num_sequences && accepted_sequence.size() == num_sequences,
           "one flag per candidate and per sequence");
  if (options.triangle_min_pairs == 0) return;
  const std::map<int, int> row_of = RowOfFrame(result.frames);
  // Only the loops of sequences accepted before this test: a sequence accepted here closes no
  // other, so one weak link cannot carry a chain.
  std::vector<RowLoop> accepted_loops;
  for (const AppearanceCandidate& c : result.candidates) {
    if (c.accepted && accepted_sequence[static_cast<size_t>(c.sequence)]) {
      accepted_loops.push_back({row_of.at(c.query_frame), row_of.at(c.match_frame), c.query_from_match});
    }
  }
  const TriangleIndex index(accepted_loops);
  TriangleOptions triangle;
  triangle.rows = options.triangle_rows;
  triangle.min_apart_rows = options.sequence.min_separation;
  triangle.agreement_m = options.triangle_agreement_m;
  triangle.agreement_deg = options.triangle_agreement_deg;
  std::vector<int> closed(num_sequences, 0);
  for (size_t k = 0; k < verified_pair.size(); ++k) {
    AppearanceCandidate& c = result.candidates[k];
    const size_t s = static_cast<size_t>(c.sequence);
    // Candidates: significant sequences with the geometry's evidence, enough confirming pairs
    // of their own, not accepted and not a look-alike.
    if (!geometry_run[s] || accepted_sequence[s] || result.look_alike[s] || !c.confirms ||
        evidence[s].confirming_pairs < options.min_verified_pairs) {
      continue;
    }
    c.triangle = index.ClosesTriangle(row_of.at(c.query_frame), row_of.at(c.match_frame), c.query_from_match, triangle);
    closed[s] += c.triangle;
  }
  for (size_t s = 0; s < num_sequences; ++s) {
    if (closed[s] >= options.triangle_min_pairs) accepted_sequence[s] = true;
  }
  for (size_t k = 0; k < verified_pair.size(); ++k) {
    AppearanceCandidate& c = result.candidates[k];
    if (closed[static_cast<size_t>(c.sequence)] >= options.triangle_min_pairs) c.accepted = verified_pair[k];
  }
}

void RejectPoseJumps(const SequenceDetectorOptions& options, SequenceDetectorResult* result_ptr) {
  if (options.pose_jump_rows == 0) return;
  SequenceDetectorResult& result = *result_ptr;
  const std::map<int, int> row_of = RowOfFrame(result.frames);
  // The accepted pairs with their rows and query camera centre, each computed once: the test
  // compares every pair with every other of its sequence.
  struct AcceptedPair {
    size_t candidate;
    int sequence, query_row, match_row;
    Eigen::Vector3d query_centre;
  };
  std::vector<AcceptedPair> accepted;
  for (size_t k = 0; k < result.candidates.size(); ++k) {
    const AppearanceCandidate& c = result.candidates[k];
    if (c.accepted) {
      accepted.push_back({k, c.sequence, row_of.at(c.query_frame), row_of.at(c.match_frame), QueryCentreInMatch(c)});
    }
  }
  // Every verdict reads the accepted set as it was before this test, so the order of the
  // candidates does not matter.
  std::vector<size_t> jumps;
  for (const AcceptedPair& pair : accepted) {
    bool has_neighbour = false, agrees = false;
    for (const AcceptedPair& other : accepted) {
      if (other.candidate == pair.candidate || other.sequence != pair.sequence) continue;
      const int dq = std::abs(other.query_row - pair.query_row), db = std::abs(other.match_row - pair.match_row);
      if (dq > options.pose_jump_rows || db > options.pose_jump_rows || dq + db == 0) continue;
      has_neighbour = true;
      if ((pair.query_centre - other.query_centre).norm() <= options.pose_jump_m * (dq + db)) {
        agrees = true;
        break;
      }
    }
    if (has_neighbour && !agrees) jumps.push_back(pair.candidate);
  }
  for (const size_t k : jumps) {
    result.candidates[k].accepted = false;
    result.candidates[k].pose_jump = true;
  }
}

SequenceDetectorResult DetectAppearanceLoops(const io::Dataset& dataset, const Vocabulary& vocabulary,
                                             const SequenceDetectorOptions& options, std::vector<int> frames,
                                             const AppearanceProgress& progress) {
  options.Check();
  const DetectorFrames images(dataset, options.max_image_width_px);
  if (frames.empty()) {
    for (int f = 0; f < images.num_frames(); f += options.frame_step) frames.push_back(f);
  }
  tbb::task_arena arena(options.threads > 0 ? options.threads : tbb::task_arena::automatic);
  // Progress reports, one at a time from whichever worker finished an item.
  std::mutex progress_mutex;
  int words_done = 0, pairs_done = 0, pairs_total = 0;
  auto report = [&](const char* stage, int* done, int total) {
    if (!progress) return;
    const std::lock_guard<std::mutex> lock(progress_mutex);
    ++*done;
    progress(stage, *done, std::max(total, *done));
  };
  std::vector<std::vector<int>> words(frames.size());
  arena.execute([&] {
    tbb::parallel_for(std::size_t{0}, frames.size(), [&](std::size_t k) {
      words[k] = vocabulary.Quantize(ExtractSift(images.Left(frames[k]), options.features).descriptors);
      report("words", &words_done, static_cast<int>(frames.size()));
    });
  });
  const std::vector<double> idf = options.idf == "vocabulary"
                                      ? vocabulary.IdfWeights()
                                      : IdfWeights(DocumentCounts(words, vocabulary.num_words()), words.size());
  std::vector<BowVector> vectors;
  for (const auto& w : words) vectors.push_back(TfIdfVector(w, idf));
  SequenceDetectorResult result = DetectSequences(vectors, frames, vocabulary.num_words(), options);
  // Geometry of the accepted pairs; stereo features and grid depth computed once per frame, with
  // the geometry's stereo matcher for both.
  FrameCache<StereoFeatures> features([&](int f) {
    return ExtractStereoFeatures(images.Left(f), images.Right(f), images.rig(), options.geometry);
  });
  FrameCache<GridDepth> grid_depths([&](int f) {
    return EstimateGridDepth(images.Left(f), images.Right(f), images.rig(), features::StereoMatchOptions{}, options.view_overlap);
  });
  LoopGeometryOptions pair_geometry = options.geometry;
  pair_geometry.min_essential_inliers = std::min(options.geometry.min_essential_inliers, options.confirmed_min_essential_inliers);
  pair_geometry.min_aligned_inliers = std::min(options.geometry.min_aligned_inliers, options.confirmed_min_aligned_inliers);
  // The tests of a verified pair's pose after the geometry (view overlap, near_revisit_s): a
  // failure clears verified and sets the message.
  auto test_pose = [&](AppearanceCandidate& c) {
    const double apart_s = (c.query_frame - c.match_frame) / images.frame_rate_hz();
    if (c.verified && options.min_view_overlap > 0) {
      const GridDepth& query_grid = grid_depths.Get(c.query_frame);
      const ViewOverlapEstimate overlap = OverlapFromGridDepth(query_grid, images.rig().camera, c.query_from_match.Inverse(),
                                                               options.view_overlap, &grid_depths.Get(c.match_frame));
      c.view_overlap = overlap.overlap;
      if (overlap.overlap < options.min_view_overlap) {
        c.verified = false;
        c.message = "view overlap below min_view_overlap";
      }
    }
    if (c.verified && apart_s < options.near_revisit_s && c.query_from_match.translation.norm() <= options.near_min_displacement_m) {
      c.verified = false;
      c.near_neighbour = true;
      c.message = "closer than near_revisit_s in time and near_min_displacement_m in space: a neighbour, not a return";
    }
  };
  auto verify = [&](AppearanceCandidate& c) {
    const double apart_s = (c.query_frame - c.match_frame) / images.frame_rate_hz();
    if (apart_s <= options.min_time_apart_s) {
      // Not a loop by the dataset's definition whatever the geometry says: a temporal neighbour,
      // which counts neither for nor against its sequence (CountEvidence).
      c.verified = c.confirms = c.accepted = false;
      c.near_neighbour = true;
      c.message = "not more than min_time_apart_s apart";
      report("geometry", &pairs_done, pairs_total);
      return;
    }
    const LoopGeometryResult g = EstimateLoopGeometry(images.rig().camera, features.Get(c.match_frame), features.Get(c.query_frame), pair_geometry);
    c.verified = g.success;
    c.query_from_match = g.query_from_match;
    c.inliers = g.aligned_inliers;
    // Where the SIFT geometry fails, the corner matcher's pose (corner_loop_pose.h); it never
    // confirms a sequence and must agree with a neighbour the SIFT geometry verified.
    std::string corner_message;
    if (!g.success && options.corner_pose.enabled) {
      const CornerLoopPose corner =
          EstimateCornerLoopPose(images.Left(c.match_frame), images.Right(c.match_frame), images.Left(c.query_frame),
                                 images.rig(), options.corner_pose,
                                 static_cast<std::uint64_t>(c.query_frame) * 1000003u + static_cast<std::uint64_t>(c.match_frame));
      if (corner.success) {
        c.verified = c.corner_pose = true;
        c.query_from_match = corner.query_from_match;
        c.inliers = corner.inliers;
      }
      corner_message = corner.message;
    }
    test_pose(c);
    // The counts only gate the same computation, so the geometry's own verdict follows from them.
    // Guided pairs, like corner poses, never confirm: on a look-alike place (the office's exit
    // room, built from the office's textures) they verify pairs that the ratio test cannot, which
    // lifted its false sequence over min_verified_fraction (16 false loops).
    c.guided = g.success && g.guided;
    c.confirms = c.verified && !c.corner_pose && !c.guided && g.essential_inliers >= options.geometry.min_essential_inliers &&
                 g.aligned_inliers >= options.geometry.min_aligned_inliers;
    c.accepted = c.verified;
    c.stereo_only = g.stereo_only;
    if (c.message.empty()) {
      // The verdict of whichever geometry gave the pose; where both failed, both reasons.
      c.message = c.corner_pose ? corner_message : corner_message.empty() ? g.message : g.message + "; " + corner_message;
    }
    SetGeometryCounts(g, &c);
    // The extension's pairs come after the rounds' total: the total is at least what is done.
    report("geometry", &pairs_done, pairs_total);
  };
  const size_t num_sequences = result.sequences.size();
  std::vector<bool> geometry_run(num_sequences, false);
  std::vector<SequenceEvidence> evidence(num_sequences);
  auto confirmed = [&](size_t s) { return geometry_run[s] && IsConfirmed(evidence[s], options); };
  size_t explained_before = 0;  // confirmed sequences masked in the current null
  for (int round = 0;; ++round) {
    // The geometry of every significant sequence not verified yet (every verify_step-th pair).
    bool verified_new = false;
    std::vector<std::vector<AppearanceCandidate*>> tried(num_sequences);
    for (size_t s = 0; s < num_sequences; ++s) {
      if (geometry_run[s] || !options.significance.Accepts(result.p_values[s])) continue;
      geometry_run[s] = verified_new = true;
      int index = 0;
      for (AppearanceCandidate& c : result.candidates) {
        if (c.sequence != static_cast<int>(s)) continue;
        if (index++ % options.verify_step != 0) {
          c.accepted = false;
          continue;
        }
        tried[s].push_back(&c);
      }
    }
    std::vector<AppearanceCandidate*> round_pairs;
    for (const auto& pairs : tried) round_pairs.insert(round_pairs.end(), pairs.begin(), pairs.end());
    // Each pair's geometry reads only its two frames and writes only its own candidate, so all
    // of the round's pairs run at once; what combines them follows in sequence order.
    pairs_total += static_cast<int>(round_pairs.size());
    arena.execute([&] {
      tbb::parallel_for(std::size_t{0}, round_pairs.size(), [&](std::size_t k) { verify(*round_pairs[k]); });
    });
    for (size_t s = 0; s < num_sequences; ++s) {
      if (tried[s].empty()) continue;
      CheckStereoOnlyNeighbours(tried[s], options);
      CheckCornerPoseNeighbours(tried[s], options);
      evidence[s] = CountEvidence(tried[s]);
    }
    if (!verified_new || !options.significance.enabled || round >= options.significance.step_down_rounds) break;
    // Step down: the null of the sequences still waiting is the matrix without the loops already
    // confirmed (SignificanceOptions::step_down_rounds).
    std::vector<std::vector<std::pair<int, int>>> explained;
    for (size_t s = 0; s < num_sequences; ++s) {
      if (confirmed(s)) explained.push_back(result.sequences[s].pairs);
    }
    // No loop confirmed since the last null: the mask, and so the null, would be the same.
    if (explained.size() == explained_before) break;
    explained_before = explained.size();
    const Eigen::MatrixXd masked = MaskExplainedCells(result.cleaned, explained, options.sequence);
    result.null = ShuffleNull(masked, options.sequence, options.significance);
    ++result.step_down_rounds;
    bool newly_significant = false;
    for (size_t s = 0; s < num_sequences; ++s) {
      if (geometry_run[s]) continue;
      result.p_values[s] = result.null.PValue(result.sequences[s].eta);
      newly_significant = newly_significant || options.significance.Accepts(result.p_values[s]);
    }
    for (AppearanceCandidate& c : result.candidates) {
      const size_t s = static_cast<size_t>(c.sequence);
      if (geometry_run[s]) continue;
      c.p_value = result.p_values[s];
      c.score = 1.0 - c.p_value;
      c.significant = c.accepted = options.significance.Accepts(c.p_value);
    }
    if (!newly_significant) break;
  }
  // What the geometry accepted, for the sequences a third pass may still accept
  // (AcceptTriangleConfirmed, below).
  std::vector<bool> verified_pair(result.candidates.size());
  for (size_t k = 0; k < result.candidates.size(); ++k) verified_pair[k] = result.candidates[k].accepted;
  // Look-alikes are judged once the geometry is known: only a sequence with a verified pair
  // can claim the query frames (the strongest appearance match may be a shifted streak on a
  // repetitive texture that no geometry confirms).
  // Pairs tried: those the geometry ran on (verify_step skips the others; they carry no message).
  for (AppearanceCandidate& c : result.candidates) {
    if (!confirmed(static_cast<size_t>(c.sequence))) c.accepted = false;
  }
  std::vector<int> confirming_pairs;
  for (const SequenceEvidence& e : evidence) confirming_pairs.push_back(e.confirming_pairs);
  result.look_alike = FindLookAlikes(result.sequences, result.p_values, confirming_pairs, options);
  std::vector<bool> accepted_sequence(num_sequences);
  for (size_t s = 0; s < num_sequences; ++s) accepted_sequence[s] = confirmed(s) && !result.look_alike[s];
  // The transitive test judges the sequences accepted so far against the direct look-alikes.
  const std::vector<bool> transitive = FindTransitiveLookAlikes(result.sequences, accepted_sequence, result.look_alike, options);
  for (size_t s = 0; s < num_sequences; ++s) {
    if (!transitive[s]) continue;
    result.look_alike[s] = true;
    accepted_sequence[s] = false;
  }
  for (AppearanceCandidate& c : result.candidates) {
    if (!result.look_alike[static_cast<size_t>(c.sequence)]) continue;
    c.look_alike = true;
    c.accepted = false;
  }
  AcceptTriangleConfirmed(verified_pair, evidence, geometry_run, options, &accepted_sequence, &result);
  arena.execute([&] { ExtendAcceptedSequences(accepted_sequence, verify, options, &result); });
  // SequenceDetectorOptions::neighbour_guided_pairs. Each retry reads its lender (which confirms,
  // and no retry does) and writes only its own candidate, so all run at once.
  const std::vector<NeighbourGuidedRetry> retries = SelectNeighbourGuidedRetries(
      result.candidates, accepted_sequence, options.neighbour_guided_pairs, options.min_view_overlap);
  LoopGeometryOptions retry_geometry = pair_geometry;
  retry_geometry.guided_radius_px = options.neighbour_guided_radius_px;
  // The 5-point geometry only: the stereo fallback's 3-point RANSAC over pairs chosen near a
  // prediction found poses 20 deg from it (the office's frame 1280 against 245, 2.2 m off).
  retry_geometry.stereo_fallback_hypotheses = 0;
  pairs_total += static_cast<int>(retries.size());
  auto retry = [&](const NeighbourGuidedRetry& r) {
    AppearanceCandidate& c = *r.candidate;
    const AppearanceCandidate& lender = *r.lender;
    // `to_from_from`: one traversal's motion between two of its frames (identity for one frame).
    auto motion = [&](int from, int to) -> std::optional<geometry::Rigid3d> {
      if (from == to) return geometry::Rigid3d::Identity();
      const LoopGeometryResult g = EstimateLoopGeometry(images.rig().camera, features.Get(from), features.Get(to), pair_geometry);
      if (!g.success) return std::nullopt;
      return g.query_from_match;
    };
    const std::optional<geometry::Rigid3d> query_from_lender_query = motion(lender.query_frame, c.query_frame);
    const std::optional<geometry::Rigid3d> lender_match_from_match = motion(c.match_frame, lender.match_frame);
    const std::string before = c.message;
    if (!query_from_lender_query || !lender_match_from_match) {
      c.message = before + "; neighbour-guided: no motion between its frames and its lender's";
      report("geometry", &pairs_done, pairs_total);
      return;
    }
    AppearanceCandidate predicted = c;
    predicted.query_from_match = CarryLoopPose(*query_from_lender_query, lender.query_from_match, *lender_match_from_match);
    const LoopGeometryResult g = EstimateGuidedLoopGeometry(images.rig().camera, features.Get(c.match_frame),
                                                            features.Get(c.query_frame), predicted.query_from_match, retry_geometry);
    AppearanceCandidate trial = c;
    trial.query_from_match = g.query_from_match;
    if (!g.success) {
      c.message = before + "; neighbour-guided: " + g.message;
    } else if (!PosesAgree(trial, predicted, r.positions, options.neighbour_agreement_m, options.neighbour_agreement_deg)) {
      // Against the carried pose, not the lender's own: where a traversal turns, the loop pose's
      // rotation changes by more than neighbour_agreement_deg in a few positions.
      c.message = before + "; neighbour-guided: its pose disagrees with the one its lender predicts";
    } else {
      trial.verified = true;
      trial.message.clear();
      test_pose(trial);
      if (!trial.verified) {
        c.view_overlap = trial.view_overlap;
        c.message = before + "; neighbour-guided: " + trial.message;
      } else {
        c = trial;
        c.verified = c.accepted = c.guided = c.neighbour_guided = true;
        c.confirms = c.corner_pose = false;
        c.stereo_only = g.stereo_only;
        c.inliers = g.aligned_inliers;
        SetGeometryCounts(g, &c);
        c.message = g.message + " (neighbour-guided)";
      }
    }
    report("geometry", &pairs_done, pairs_total);
  };
  arena.execute([&] {
    tbb::parallel_for(std::size_t{0}, retries.size(), [&](std::size_t k) { retry(retries[k]); });
  });
  RejectPoseJumps(options, &result);
  RejectUnconfirmedIslands(options, &result);
  return result;
}

nlohmann::json CandidateDiagnosticsJson(const SequenceDetectorResult& result) {
  nlohmann::json candidates = nlohmann::json::array();
  for (const AppearanceCandidate& c : result.candidates) {
    candidates.push_back({{"query_frame", c.query_frame},
                          {"match_frame", c.match_frame},
                          {"sequence", c.sequence},
                          {"p_value", c.p_value},
                          {"significant", c.significant},
                          {"look_alike", c.look_alike},
                          {"verified", c.verified},
                          {"accepted", c.accepted},
                          {"matches", c.matches},
                          {"essential_inliers", c.essential_inliers},
                          {"aligned_inliers", c.inliers},
                          {"rms_m", c.rms_m},
                          {"rotation_disagreement_deg", c.rotation_disagreement_deg},
                          {"query_from_match", io::TumPoseValues(c.query_from_match)},
                          {"view_overlap", c.view_overlap},
                          {"confirms", c.confirms},
                          {"stereo_only", c.stereo_only},
                          {"near_neighbour", c.near_neighbour},
                          {"corner_pose", c.corner_pose},
                          {"guided", c.guided},
                          {"extension", c.extension},
                          {"neighbour_guided", c.neighbour_guided},
                          {"triangle", c.triangle},
                          {"pose_jump", c.pose_jump},
                          {"unconfirmed_island", c.unconfirmed_island},
                          {"message", c.message}});
  }
  return {{"candidates", candidates}};
}

nlohmann::json LoopsJson(const SequenceDetectorResult& result, const std::string& detector_name) {
  nlohmann::json candidates = nlohmann::json::array();
  for (const AppearanceCandidate& c : result.candidates) {
    nlohmann::json candidate = {{"query_frame", c.query_frame},
                                {"match_frame", c.match_frame},
                                {"detector", detector_name},
                                {"score", c.score},
                                {"verified", c.verified},
                                {"accepted", c.accepted},
                                {"inliers", c.inliers}};
    // The loop pose, for eval to score against the ground truth (eval/README.md): only a
    // verified pair has one.
    if (c.verified) candidate["match_from_query"] = io::TumPoseValues(c.query_from_match.Inverse());
    candidates.push_back(std::move(candidate));
  }
  return {{"schema", "loopbench.loops/1"}, {"candidates", candidates}};
}

}  // namespace loopbench::loop
