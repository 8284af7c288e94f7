#pragma once
// Centre of mass of each species (x, z; and the distance from the axis, r, for a
// cylinder) and the mean kinetic energy per grain (translation and rotation).
#include <cstddef>

#include "engine/state.hpp"

namespace granseg {

struct SpeciesSummary {
  double com_large_x = 0, com_small_x = 0, com_large_z = 0, com_small_z = 0;
  double com_large_r = 0, com_small_r = 0;
  double kinetic_energy = 0;
  std::size_t large = 0, small = 0;
};

template <int D>
SpeciesSummary summarise(const State<D>& s);

extern template SpeciesSummary summarise<2>(const State<2>&);
extern template SpeciesSummary summarise<3>(const State<3>&);

}  // namespace granseg
