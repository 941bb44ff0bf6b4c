// Corroboration of accepted circle pairs by each other (beyond seed 000, see
// CornerMatcherOptions::corroborate_circles): repeated structure yields circle pairs one period
// off that pass the angle and descriptor tests, and whose KLT tracks a fundamental matrix fits
// together with the true ones. Pairs that no other pair agrees with are dropped.
#pragma once

#include <vector>

#include "slam/loop/circle.h"

namespace loopbench::loop {

struct CirclePair;

struct CircleAgreementOptions {
  // Pair i agrees with pair j when i's similarity (centre, radius ratio, rotation_rad) takes j's
  // centre in image 1 to within agreement_px + agreement_fraction x (distance of the centres in
  // image 1) of j's centre in image 2, or the same with i and j swapped (px; the fraction allows
  // for perspective, a similarity being only local).
  double agreement_px = 3;
  double agreement_fraction = 0.1;
};

// Distance (px) in image 2 between where pair i's similarity takes pair j's image-1 centre and
// pair j's image-2 centre.
double PredictionMissPx(const CirclePair& i, const CirclePair& j);

// Indices (ascending) of the pairs to keep: the pair whose agreeing set (itself and the pairs
// that agree with it) made the most matches (num_matches), and that set; a tie goes to the larger
// set, then to the earlier pair. Matches, not pairs, are counted: pairs one period off often
// agree with each other but find few tracks. Fewer than two pairs are all kept.
std::vector<int> CorroboratedCircles(const std::vector<CirclePair>& pairs, const CircleAgreementOptions& options);

}  // namespace loopbench::loop
