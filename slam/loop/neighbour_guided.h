// SequenceDetectorOptions::neighbour_guided_pairs: the pairs of accepted sequences that failed the
// geometry get a second try from a neighbouring pair's loop pose. This file picks the pairs and
// their lenders and carries a lender's pose over; the detector runs the geometry.
#pragma once

#include <vector>

#include "slam/geometry/rigid3.h"
#include "slam/loop/sequence_detector.h"

namespace loopbench::loop {

struct NeighbourGuidedRetry {
  AppearanceCandidate* candidate = nullptr;  // the pair to try again
  const AppearanceCandidate* lender = nullptr;  // the pair whose pose predicts it
  int positions = 0;                         // how far apart the two are along their sequence
};

// Per sequence with accepted_sequence[s], its candidates in the order `candidates` holds them
// (extensions left out: they follow the sequences' own pairs and have no position among them).
// A candidate is retried when the geometry ran on it (message set) and did not verify it, and it
// is neither a temporal neighbour (near_neighbour) nor a pair whose pose the view-overlap test
// rejected (view_overlap in [0, min_view_overlap)): that pose was good enough to test, and a
// lent one would put the query camera where it did. Its lender is the nearest accepted candidate
// that confirms its sequence, at most max_positions away, the earlier of two as near. Retried
// candidates never confirm, so no retry's outcome can change another's lender.
std::vector<NeighbourGuidedRetry> SelectNeighbourGuidedRetries(std::vector<AppearanceCandidate>& candidates,
                                                               const std::vector<bool>& accepted_sequence,
                                                               int max_positions, double min_view_overlap);

// The lender's loop pose moved to the retried pair's frames: query_from_lender_query (the query
// traversal's motion from the lender's query frame) * lender_query_from_lender_match *
// lender_match_from_match (the match traversal's motion to the lender's match frame).
geometry::Rigid3d CarryLoopPose(const geometry::Rigid3d& query_from_lender_query,
                                const geometry::Rigid3d& lender_query_from_lender_match,
                                const geometry::Rigid3d& lender_match_from_match);

}  // namespace loopbench::loop
