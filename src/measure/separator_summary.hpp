#pragma once
// The separator's steady state from outlets.csv rows (cycle, outlet, small, large) over
// cycles > from_cycle: per outlet the throughput (grains per cycle), the share of large
// grains (NaN if nothing left there) and the recovery of each species through it
// (grains of that species out of it / grains of it fed meanwhile); per species the
// recovery through the outlet richest in that species (NaN if no outlet delivered).
#include <cmath>
#include <cstddef>
#include <vector>

namespace granseg {

struct SeparatorSummary {
  std::vector<double> throughput, large_share, recovery_of_large, recovery_of_small;
  double recovery_large = NAN, recovery_small = NAN;
  double cycles = 0;
};

SeparatorSummary summarise_outlets(const std::vector<std::vector<double>>& rows, std::size_t outlets,
                                   double from_cycle, double to_cycle, double fed_small, double fed_large);

}  // namespace granseg
