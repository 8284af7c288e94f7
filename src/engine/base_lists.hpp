#pragma once
// The grain-base neighbour lists, in the base's frame, where the base grains never move:
// grain i's base partners within its reach (the interaction range plus the skin) are
// nbr()[start(i) .. start(i + 1) - 1], compressed rows like the grain lists', and rows()
// lists the grains that have any, ascending. A grain's list stays complete until the
// grain itself has moved a full skin in the base frame (not half: its partners do not
// move), and a grain above the base's reach may move that much further: each grain's
// allowed move (its slack) is recorded as 1 / slack^2 for the drift to measure against.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "engine/cell_grid.hpp"
#include "engine/state.hpp"
#include "engine/thread_blocks.hpp"
#include "geometry/base_map.hpp"
#include "geometry/base_profile.hpp"

namespace granseg {

template <int D>
class BaseLists {
 public:
  // The base grains binned in the profile plane, in cells `reach` wide (the largest
  // grain's range plus the skin); period > 0: the profile is periodic in s.
  void configure(const BaseProfile& base, double period, double reach);

  // Rebuilds every grain's list with the base at height zb; each thread its share of the
  // grains (by the blocks).
  void build(const State<D>& s, const ThreadBlocks& blocks, const BaseProfile& base, BaseMapping mapping,
             double period, double zb, double cf, double skin);

  const std::uint32_t* start() const { return start_.data(); }
  const std::uint32_t* nbr() const { return nbr_.data(); }
  const std::vector<std::uint32_t>& rows() const { return rows_; }
  std::size_t pairs() const { return start_.empty() ? 0 : start_.back(); }
  // The most partners a grain may have (rows are first built at this width; it doubles
  // when a row overflows).
  std::size_t row_cap() const { return static_cast<std::size_t>(cap_); }
  // Base-frame positions at the last build, and each grain's 1 / slack^2.
  const Vec<D>* ref() const { return ref_.data(); }
  const double* inv_slack2() const { return inv_slack2_.data(); }

 private:
  struct alignas(64) Tally { std::uint32_t rows = 0, pairs = 0; };
  template <class Map>
  bool scan(const State<D>& s, const ThreadBlocks& blocks, const BaseProfile& base, const Map& map, double zb,
            double cf, double skin);
  void compress(std::size_t n, const ThreadBlocks& blocks);

  CellGrid<2> grid_;
  int cap_ = D == 2 ? 16 : 24;
  std::vector<std::uint32_t> start_, nbr_, scratch_;  // scratch_: rows at width cap_ during a build
  std::vector<std::uint32_t> rows_;
  std::vector<Tally> tally_;  // per thread during a build: its share's rows with partners, and partners
  std::vector<Vec<D>> ref_;
  std::vector<double> inv_slack2_;
};

extern template class BaseLists<2>;
extern template class BaseLists<3>;

}  // namespace granseg
