#pragma once
// Counts the grains that leave through each outlet, by species: per output interval
// (outlets.csv) and in total (the mass balance and the steady-state summary).
#include <array>
#include <cmath>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "engine/state.hpp"

namespace granseg {

struct OutletTally {
  // [outlet][0 small, 1 large]
  std::vector<std::array<std::uint64_t, 2>> interval, total;

  explicit OutletTally(std::size_t outlets = 0) : interval(outlets, {0, 0}), total(outlets, {0, 0}) {}
  void record(int outlet, Species s) {
    const auto k = static_cast<std::size_t>(outlet);
    const std::size_t sp = s == Species::large ? 1 : 0;
    ++interval[k][sp];
    ++total[k][sp];
  }
  void reset_interval() { for (auto& c : interval) c = {0, 0}; }
  std::uint64_t out(std::size_t species) const {
    std::uint64_t n = 0;
    for (const auto& c : total) n += c[species];
    return n;
  }
  // As named counters for a checkpoint, and back.
  std::vector<std::pair<std::string, double>> counters() const;
  void restore(const std::vector<std::pair<std::string, double>>& counters);
};

// The separator's steady state from outlets.csv rows (cycle, outlet, small, large)
// over cycles >= from_cycle: per outlet the throughput (grains per cycle), the share of
// large grains (NaN if nothing left there) and the recovery of each species through it
// (grains of that species out of it / grains of it fed meanwhile); per species the
// recovery through the outlet richest in that species (NaN if no outlet delivered).
struct SeparatorSummary {
  std::vector<double> throughput, large_share, recovery_of_large, recovery_of_small;
  double recovery_large = NAN, recovery_small = NAN;
  double cycles = 0;
};
SeparatorSummary summarise_outlets(const std::vector<std::vector<double>>& rows, std::size_t outlets,
                                   double from_cycle, double to_cycle, double fed_small, double fed_large);

}  // namespace granseg
