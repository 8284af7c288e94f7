#pragma once
// One thread's staging buffer for the force sweep: the in-range contacts of a chunk of
// rows (grain pairs, then the rows' base contacts), one column per component (structure
// of arrays), so that their forces are computed in one loop the compiler vectorises.
// Column c holds entries c * kStride .. c * kStride + kCap - 1 of one buffer: with a
// stride fixed at compile time one pointer reaches every column (a pointer per column
// spills registers in the staging loop), and a stride that is not a multiple of 4 KiB
// keeps the columns' first entries out of one cache set.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "engine/pair_staging.hpp"
#include "model/vec.hpp"

namespace granseg {

template <int D>
struct StagedContacts {
  static constexpr int kSpinParts = D == 2 ? 1 : 3;
  static constexpr std::size_t kCap = 4096;  // contacts of one chunk at most
  static constexpr std::size_t kStride = kCap + 24;
  static constexpr int kD = 0, kV = D, kF = 2 * D;            // separation, v_i - v_j, force on i
  static constexpr int kSh = 3 * D, kT = 3 * D + kSpinParts;  // spins' half sum, torque per diameter
  static constexpr int kR2 = 3 * D + 2 * kSpinParts, kR = kR2 + 1, kSigma = kR2 + 2, kColumns = kR2 + 3;
  // Entries a row's base contacts fill at a time (past kCap too: kStride leaves room).
  static constexpr std::uint32_t kRowFill = 8;
  static_assert(kStride - kCap >= kStagingSlack);
  static constexpr StagingLayout kLayout{kStride, kD, kV, kSh, kR2, kSigma};

  std::vector<double> columns;
  std::vector<std::uint32_t> i, j;  // the contact's grains (j: the partner; not set for the base)

  // Column c of the buffer sc points to; a spin or torque fills kSpinParts columns from c.
  [[gnu::always_inline]] static double* column(double* sc, int c) { return sc + static_cast<std::size_t>(c) * kStride; }
  [[gnu::always_inline]] static void put_spin(double* sc, int c, std::size_t k, const Spin<D>& w) {
    if constexpr (D == 2) column(sc, c)[k] = w;
    else for (int a = 0; a < 3; ++a) column(sc, c + a)[k] = w[a];
  }
  [[gnu::always_inline]] static Spin<D> spin_at(double* sc, int c, std::size_t k) {
    Spin<D> w{};
    if constexpr (D == 2) w = column(sc, c)[k];
    else for (int a = 0; a < 3; ++a) w[a] = column(sc, c + a)[k];
    return w;
  }
  void reserve() {
    if (!j.empty()) return;
    columns.resize(kColumns * kStride);
    i.resize(kStride);
    j.resize(kStride);
  }
};

}  // namespace granseg
