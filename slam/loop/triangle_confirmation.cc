#include "slam/loop/triangle_confirmation.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <numbers>

namespace loopbench::loop {

TriangleIndex::TriangleIndex(const std::vector<RowLoop>& accepted) {
  int rows = 0;
  for (const RowLoop& loop : accepted) rows = std::max({rows, loop.query_row + 1, loop.match_row + 1});
  links_.resize(static_cast<size_t>(rows));
  for (const RowLoop& loop : accepted) {
    links_[static_cast<size_t>(loop.query_row)].push_back({loop.match_row, loop.query_from_match});
    links_[static_cast<size_t>(loop.match_row)].push_back({loop.query_row, loop.query_from_match.Inverse()});
  }
  for (auto& links : links_) {
    std::stable_sort(links.begin(), links.end(), [](const Link& a, const Link& b) { return a.other_row < b.other_row; });
  }
}

const std::vector<TriangleIndex::Link>& TriangleIndex::LinksOf(int row) const {
  static const std::vector<Link> kNone;
  return row >= 0 && row < static_cast<int>(links_.size()) ? links_[static_cast<size_t>(row)] : kNone;
}

bool TriangleIndex::ClosesTriangle(int query_row, int match_row, const geometry::Rigid3d& query_from_match,
                                   const TriangleOptions& options) const {
  const geometry::Rigid3d match_from_query = query_from_match.Inverse();
  const double max_angle_rad = options.agreement_deg * std::numbers::pi / 180.0;
  for (int q = query_row - options.rows; q <= query_row + options.rows; ++q) {
    for (int b = match_row - options.rows; b <= match_row + options.rows; ++b) {
      // z among the rows linked to both q and b: each link of q against b's links to the same row
      // (several sequences may join the same two rows).
      const std::vector<Link>& from_b = LinksOf(b);
      for (const Link& q_link : LinksOf(q)) {
        const int z = q_link.other_row;
        if (std::abs(z - query_row) <= options.min_apart_rows || std::abs(z - match_row) <= options.min_apart_rows) continue;
        const auto [first, last] = std::equal_range(from_b.begin(), from_b.end(), q_link,
                                                    [](const Link& x, const Link& y) { return x.other_row < y.other_row; });
        if (first == last) continue;
        const geometry::Rigid3d z_from_q = q_link.this_from_other.Inverse();
        for (auto b_link = first; b_link != last; ++b_link) {
          // b_from_q through z: b_from_z * z_from_q, against the pair's own.
          const geometry::Rigid3d composed = b_link->this_from_other * z_from_q;
          const geometry::Rigid3d error = match_from_query.Inverse() * composed;
          if (error.translation.norm() <= options.agreement_m && geometry::RotationAngleRad(error.rotation) <= max_angle_rad) {
            return true;
          }
        }
      }
    }
  }
  return false;
}

}  // namespace loopbench::loop
