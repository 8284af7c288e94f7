#pragma once
// What the drift (engine/integrator.hpp) tells the neighbour lists (engine/neighbours.hpp)
// about how far the grains have moved since the lists were built, and what the lists give
// the drift to measure that from.
#include <algorithm>
#include <cstdint>
#include <limits>
#include <vector>

#include "model/vec.hpp"

namespace granseg {

// One thread's share of a drift: the largest squared displacement from the guess of the
// bed's common motion (dc), the largest base-frame displacement over the grain's slack,
// squared (db), the displacements' bounding box, the first grain in a bad state and
// whether any grain left through an opening.
struct alignas(64) DriftTally {
  double dc = 0, db = 0;
  double lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};
  std::int64_t first_bad = std::numeric_limits<std::int64_t>::max();
  bool any_exit = false;

  // Combined with another thread's (max and min: exact in any order).
  void add(const DriftTally& t) {
    dc = std::max(dc, t.dc);
    db = std::max(db, t.db);
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::min(lo[a], t.lo[a]);
      hi[a] = std::max(hi[a], t.hi[a]);
    }
    first_bad = std::min(first_bad, t.first_bad);
    any_exit = any_exit || t.any_exit;
  }
};

// One thread's fast grains: those more than half a skin from the guess of the common
// motion, ascending (the only ones that can have come a skin closer to a partner their
// lists lack). On a cache line of its own: each thread pushes onto its own during a sweep.
struct alignas(64) FastList {
  std::vector<std::uint32_t> grains;
};

// The lists' side of a drift: the positions at the last builds (grain frame and base
// frame), each grain's base-frame slack as 1 / slack^2, the guess of the common motion
// and half the skin, squared. have_refs is false while the lists are to be rebuilt anyway.
template <int D>
struct DriftRefs {
  bool have_refs = false;
  Vec<D> centre{};
  double half_skin2 = 0;
  const Vec<D>* grain_ref = nullptr;
  const Vec<D>* base_ref = nullptr;
  const double* base_inv_slack2 = nullptr;
};

}  // namespace granseg
