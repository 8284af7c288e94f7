#pragma once
// The box the vector-kernel tests (candidate test, pair staging) draw grains in: walls on
// every side of [-3, 4.5]^D, or a periodic x, so that both forms of the minimum image run.
#include "geometry/container.hpp"

namespace granseg::testing {

template <int D>
Container<D> kernel_test_box(bool periodic_x) {
  Container<D> box;
  for (int a = 0; a < D; ++a) {
    box.lo[a] = -3.0;
    box.hi[a] = 4.5;
    box.kind[a] = Boundary::walls;
  }
  if (periodic_x) box.kind[0] = Boundary::periodic;
  return box;
}

}  // namespace granseg::testing
