#pragma once
// The largest overlap of a force pass, as a share of the pair's mean diameter sigma.
#include <algorithm>

namespace granseg {

// Raises max_overlap to the overlap of a contact at distance r. The division is done
// only for a contact that may beat the current largest (a few per step), not for each.
[[gnu::always_inline]] inline void note_overlap(double r, double sigma, double& max_overlap) {
  if (sigma - r > max_overlap * sigma) max_overlap = std::max(max_overlap, 1.0 - r / sigma);
}

}  // namespace granseg
