#pragma once
// The grain-grain neighbour lists: half lists in compressed rows. Row i holds the
// partners j > i within the interaction range plus the skin, sorted, in slots
// start(i) .. start(i + 1) - 1 of nbr(); each slot also records its row's grain
// (owner(), with kSlotCrossing set on the row's crossing tail), so the force sweep walks
// a chunk's pairs in one loop.
//
// The crossing pairs are those whose partner lies in a later thread block
// (engine/thread_blocks.hpp): the sweep computes them before the blocks are swept and
// adds them from a buffer, at place q of cross_index(i) .. cross_index(i + 1) - 1 for
// the lower partner i, and as lower_crossing() entries, sorted by the higher partner,
// for the higher one.
//
// Each thread scans its own share of the rows into its own buffer, then copies it into
// place, so the arrays are as large as the lists. The scan goes over runs of neighbour
// cells (consecutive along the last axis: one stretch of a copy of the positions in the
// grid's binned order), skips a run whose largest grain index is below the row's (the
// spatial sort numbers grains cell by cell), and tests the candidates several at a time
// (engine/candidate_test.hpp). The rows do not depend on the thread count.
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "engine/candidate_test.hpp"
#include "engine/cell_grid.hpp"
#include "engine/drift_tally.hpp"
#include "engine/pair_staging.hpp"
#include "engine/state.hpp"
#include "engine/thread_blocks.hpp"
#include "geometry/container.hpp"

namespace granseg {

template <int D>
class GrainLists {
 public:
  // A crossing pair seen from its higher partner j (i the lower one, q its place in the
  // pair buffer).
  struct LowerCross { std::uint32_t j, q, i; };

  // The grid over the box, cells at least `cell_size` (the largest range plus the skin) wide.
  void configure(const Container<D>& box, double cell_size);

  // Rebuilds the lists of the state's grains for the blocks (which must be sized for
  // the current threads), with reach cf (d_i + d_j) / 2 + skin. Records the positions.
  void build(const State<D>& s, const ThreadBlocks& blocks, double cf, double skin, const Container<D>& box);

  // Whether the lists still hold every pair in range, although the drift bound says
  // some pair may have come a skin closer: that needs a fast grain (more than half a
  // skin from the common motion `centre`), so only the fast grains are checked: their
  // slow partners are within one cell of r_i - centre in the grid of the build, the fast
  // ones pairwise. Too many fast grains: false. Only the rebuilds' timing depends on it.
  bool still_complete(const State<D>& s, std::span<const FastList> fast, std::size_t fast_count,
                      const Vec<D>& centre, double cf, const Container<D>& box) const;

  // The grains' order cell by cell (for the spatial sort of the state).
  std::vector<std::uint32_t> cell_order(const State<D>& s);

  const std::uint32_t* start() const { return start_.data(); }
  const std::uint32_t* nbr() const { return nbr_.data(); }
  const std::uint32_t* owner() const { return owner_.data(); }
  const std::uint32_t* cross_index() const { return cross_index_.data(); }
  const LowerCross* lower_crossing() const { return lower_cross_.data(); }
  // Block b's grains are the higher partners of lower_crossing() entries
  // lower_block()[b] .. lower_block()[b + 1] - 1.
  const std::uint32_t* lower_block() const { return lower_block_.data(); }
  std::size_t crossing_pairs() const { return cross_index_.empty() ? 0 : cross_index_.back(); }
  std::size_t pairs() const { return start_.empty() ? 0 : start_.back(); }
  std::size_t longest_row() const { return max_row_; }
  // Positions at the last build.
  const Vec<D>* ref() const { return ref_.data(); }

 private:
  // One thread's rows during a build (and each slot's row), and their totals; the
  // capacity is kept for the next build.
  struct alignas(64) ScanBuffer {
    std::vector<std::uint32_t> rows, owners;
    std::uint32_t pairs = 0, crossing = 0, longest = 0;
  };
  void scan_share(const State<D>& s, const ThreadBlocks& blocks, const CandidateQuery<D>& query);

  CellGrid<D> grid_;
  SlotColumns<D> slots_;  // the grains in the grid's binned order, during a build
  std::vector<ScanBuffer> scan_;
  std::vector<std::uint32_t> start_, nbr_, owner_;
  std::size_t max_row_ = 0;
  // Per grain: during the scan its crossing count, then the first slot of its crossing tail.
  std::vector<std::uint32_t> cross_slot_;
  std::vector<std::uint32_t> cross_index_;
  std::vector<LowerCross> lower_cross_;
  std::vector<std::uint32_t> lower_block_;
  std::vector<Vec<D>> ref_;
};

extern template class GrainLists<2>;
extern template class GrainLists<3>;

}  // namespace granseg
