// SequenceDetectorOptions::island_gap_pairs: an accepted sequence's pairs fall into islands,
// runs of pairs separated by at least island_gap_pairs consecutive pairs that the geometry tried
// and did not verify. The island with the most confirming pairs is the sequence's body, which
// its acceptance speaks for; every other island must pass min_verified_pairs and
// min_verified_fraction on its own pairs, or its accepted pairs are un-accepted
// (`unconfirmed_island`). Why: Smith-Waterman bridges gaps, and a streak of repeated structure
// next to a true revisit joins its sequence: the lobby's lap 2 start against lap 1's (frames
// 520-625 against 0-45) confirms 3-7 of 21-36 pairs at every render, and at render seed 1 its 9
// accepted pairs are aliases 3.0-3.6 m off.
#pragma once

#include "slam/loop/sequence_detector.h"

namespace loopbench::loop {

// Per sequence, its islands: candidate indices (into result.candidates, extensions left out) in
// the order result.candidates holds them, from an island's first verified pair to its last.
// Pairs that were not tried (no message) or are temporal neighbours (near_neighbour) neither
// belong to an island nor split one.
std::vector<std::vector<std::vector<size_t>>> SequenceIslands(const SequenceDetectorResult& result, int gap_pairs);

// The test above on every sequence with an accepted pair; returns how many pairs it un-accepted.
int RejectUnconfirmedIslands(const SequenceDetectorOptions& options, SequenceDetectorResult* result);

}  // namespace loopbench::loop
