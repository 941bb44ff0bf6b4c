// Evidence for an appearance sequence from outside it: a pair (q, b) of frames is closed by a
// third frame z when accepted loops join z to q and to b and their poses compose to the pair's
// own (SequenceDetectorOptions::triangle_min_pairs). A robot that passes a place three times
// links every pass to the others, so a true revisit that its own pairs confirm too weakly
// (bridges where the path crosses, 30 deg yaw offsets) is still seen from the third pass; a
// look-alike place is not the same place as either pass, so no accepted pair of loops
// composes to it, as long as the loops used are accepted ones.
#pragma once

#include <vector>

#include "slam/geometry/rigid3.h"

namespace loopbench::loop {

// An accepted loop between two matrix rows: query_from_match maps points of the match row's
// camera into the query row's.
struct RowLoop {
  int query_row = 0;
  int match_row = 0;
  geometry::Rigid3d query_from_match;
};

struct TriangleOptions {
  // A pair's rows may be matched within this many rows by the loops that close it (the loops
  // lie on other sequences' paths, which rarely pass through the very same rows).
  int rows = 2;
  // z must be more than this many rows from both q and b: a third pass, not a neighbour.
  int min_apart_rows = 10;
  // The pair's pose and the composition through z must put the query camera within agreement_m
  // of each other (in the match camera's frame) and turn it alike within agreement_deg.
  double agreement_m = 1.0;
  double agreement_deg = 10.0;
};

// The loops of `accepted`, indexed by row for ClosesTriangle.
class TriangleIndex {
 public:
  explicit TriangleIndex(const std::vector<RowLoop>& accepted);
  // Whether some z closes (query_row, match_row) with pose query_from_match (see the top).
  bool ClosesTriangle(int query_row, int match_row, const geometry::Rigid3d& query_from_match,
                      const TriangleOptions& options) const;

 private:
  struct Link {
    int other_row;
    geometry::Rigid3d this_from_other;
  };
  std::vector<std::vector<Link>> links_;  // per row, sorted by other_row
  const std::vector<Link>& LinksOf(int row) const;
};

}  // namespace loopbench::loop
