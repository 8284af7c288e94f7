#pragma once
// Measurements taken during a run. Each accumulator is plain data (vectors of
// sums), so a checkpoint can store it and a restart continue it exactly.
#include <cstdint>
#include <string>
#include <vector>

#include "engine/state.hpp"

namespace granseg {

// Centre of mass of each species (x, z; the radial one in a cylinder) and the mean
// kinetic energy per grain (translation + rotation).
struct SpeciesSummary {
  double com_large_x = 0, com_small_x = 0, com_large_z = 0, com_small_z = 0;
  double com_large_r = 0, com_small_r = 0;
  double kinetic_energy = 0;
  std::size_t large = 0, small = 0;
};

template <int D>
SpeciesSummary summarise(const State<D>& s);

// Local concentration across the container: the number of grains of each species
// per unit length (2D), per unit area (3D box: per unit of x-y area; cylinder: per
// unit annulus area), averaged over the samples of one output interval.
struct ProfileAccumulator {
  int bins = 36;
  double lo = 0, hi = 180;
  double depth = 1;        // 3D box: y extent, so counts become per unit area
  bool radial = false;     // bins in r (cylinder)
  std::vector<double> large, small;  // sums over samples
  std::int64_t samples = 0;

  void reset() { large.assign(static_cast<std::size_t>(bins), 0.0); small = large; samples = 0; }
  double centre(int b) const { return lo + (b + 0.5) * (hi - lo) / bins; }
  double measure(int b) const;  // length or area of bin b
  template <int D>
  void sample(const State<D>& s);
};

// Mean horizontal velocity by height (radial velocity in a cylinder), averaged over
// the samples of one output interval: the stratified-flow profile.
struct FlowAccumulator {
  double z0 = -1.5, bin = 1.0;
  int bins = 100;
  bool radial = false;
  std::vector<double> sum_v, count;

  void reset() { sum_v.assign(static_cast<std::size_t>(bins), 0.0); count = sum_v; }
  template <int D>
  void sample(const State<D>& s);
};

// The tracked grains of trajectories.csv: chosen by id with a seeded hash, so a grain
// keeps (or never has) its tag for the whole run, feed grains included.
bool is_tracked(std::uint64_t seed, std::uint64_t id, double fraction);

}  // namespace granseg
