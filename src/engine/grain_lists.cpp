#include "engine/grain_lists.hpp"

#include <fmt/format.h>
#include <omp.h>

#include <algorithm>
#include <atomic>

#include "core/errors.hpp"
#include "engine/list_rows.hpp"
#include "engine/parallel.hpp"

namespace granseg {

template <int D>
void GrainLists<D>::configure(const Container<D>& box, double cell_size) {
  double lo[D], hi[D];
  bool per[D];
  for (int a = 0; a < D; ++a) {
    lo[a] = box.lo[a];
    hi[a] = box.hi[a];
    per[a] = box.periodic(a);
  }
  grid_.configure(lo, hi, per, cell_size);
}

template <int D>
std::vector<std::uint32_t> GrainLists<D>::cell_order(const State<D>& s) {
  grid_.bin(s.size(), [&](std::size_t i) { return s.pos[i]; });
  const std::uint32_t* const binned = grid_.items();
  return std::vector<std::uint32_t>(binned, binned + s.size());
}

// The calling thread's rows (its share) into its scan buffer, each slot's row beside
// them: every candidate is written and the row's end advanced only for those in reach
// with j > i (a branch on that test would mispredict often). The row lengths go to
// start_[i + 1], the crossing counts to cross_slot_[i].
template <int D>
void GrainLists<D>::scan_share(const State<D>& s, const ThreadBlocks& blocks, const CandidateQuery<D>& query_in) {
  const auto me = static_cast<std::size_t>(omp_get_thread_num());
  const auto [lo, hi] = blocks.this_threads_share(static_cast<std::int64_t>(s.size()));
  const auto grid = grid_.view();
  const Vec<D>* const pos = s.pos.data();
  const double* const diam = s.diameter.data();
  std::uint32_t* const start = start_.data();
  std::uint32_t* const crossing = cross_slot_.data();
  const std::uint32_t* const block_start = blocks.starts().data();
  const std::size_t nblocks = blocks.count();
  CandidateQuery<D> query = query_in;
  // The buffers live on this thread's stack while they grow (no false sharing of vector
  // headers); their capacity is kept for the next build.
  std::vector<std::uint32_t> mine, its_owners;
  mine.swap(scan_[me].rows);
  its_owners.swap(scan_[me].owners);
  std::size_t used = 0;  // mine's size is its capacity; its first `used` entries are rows
  std::uint32_t crossing_here = 0, longest = 0;
  // The block of row lo (the shares are the blocks unless the team is smaller).
  std::size_t blk = static_cast<std::size_t>(std::upper_bound(blocks.starts().begin(), blocks.starts().end(),
                                                              static_cast<std::uint32_t>(lo)) -
                                             blocks.starts().begin()) - 1;
  for (std::int64_t ii = lo; ii < hi; ++ii) {
    const auto i = static_cast<std::uint32_t>(ii);
    while (blk + 1 < nblocks && i >= block_start[blk + 1]) ++blk;
    const std::uint32_t block_hi = block_start[blk + 1];
    const std::size_t row = used;
    query.r = pos[i];
    query.d = diam[i];
    query.i = i;
    const auto runs = grid.runs_of(i);  // the cell it was binned in, and its neighbours
    // Room for every candidate (the test writes each and keeps it or not).
    std::size_t candidates_here = 0;
    for (const auto& run : runs) candidates_here += grid.slot_end(run) - grid.slot_begin(run);
    const std::size_t need = row + candidates_here + kCandidateSlack;
    if (need > mine.size()) {
      mine.resize(std::max(2 * mine.size(), need));
      its_owners.resize(mine.size());
    }
    std::uint32_t* const out = mine.data() + row;
    std::size_t count = 0;
    // Most runs hold only lower partners (skipped whole) or only higher ones; in the
    // others the lower ones are tested too and fail on j > i.
    for (const auto& run : runs) {
      if (grid.top_of(run) <= i) continue;
      count += candidates(slots_, grid.slot_begin(run), grid.slot_end(run), query, out + count);
    }
    // Sorted by partner: the force sum then has one order whichever list it came from
    // (after a restart the lists are rebuilt from scratch).
    sort_row(out, out + count);
    std::size_t own = count;  // the row's partners in its own block
    while (own > 0 && out[own - 1] >= block_hi) --own;
    crossing[i] = static_cast<std::uint32_t>(count - own);
    crossing_here += crossing[i];
    // The slots' row, eight at a time (one store; the next row writes over the rest).
    std::uint32_t* const owner_out = its_owners.data() + row;
    for (std::size_t k = 0; k < count; k += kCandidateSlack)
      for (std::size_t l = 0; l < kCandidateSlack; ++l) owner_out[k + l] = i;
    for (std::size_t k = own; k < count; ++k) owner_out[k] |= kSlotCrossing;
    used = row + count;
    start[i + 1] = static_cast<std::uint32_t>(count);
    longest = std::max(longest, static_cast<std::uint32_t>(count));
  }
  mine.swap(scan_[me].rows);
  its_owners.swap(scan_[me].owners);
  scan_[me].pairs = static_cast<std::uint32_t>(used);
  scan_[me].crossing = crossing_here;
  scan_[me].longest = longest;
}

template <int D>
void GrainLists<D>::build(const State<D>& s, const ThreadBlocks& blocks, double cf, double skin,
                          const Container<D>& box) {
  const std::size_t n = s.size();
  if (n > kSlotOwnerMask)
    throw InputError(fmt::format("{} grains: the neighbour lists take at most {} grains", n, kSlotOwnerMask));
  ref_.resize(n);
  cross_slot_.resize(n);
  start_.resize(n + 1);  // the scan writes every row's count after the first entry
  start_[0] = 0;
  cross_index_.resize(n + 1);
  scan_.resize(thread_count());
  slots_.resize(n);
  grid_.prepare_bin(n, static_cast<int>(thread_count()));
  CandidateQuery<D> query;
  query.half_cf = cf * 0.5;
  query.skin = skin;
  query.box = &box;
  on_threads([&] {
    const auto me = static_cast<std::size_t>(omp_get_thread_num());
    const auto team = static_cast<std::size_t>(omp_get_num_threads());
    // Each thread bins, copies and scans its share (in proportion to its measured speed):
    // the grains it drifted last, their positions in its cache.
    const auto [lo, hi] = blocks.this_threads_share(static_cast<std::int64_t>(n));
    std::copy(s.pos.begin() + lo, s.pos.begin() + hi, ref_.begin() + lo);
    grid_.bin_share(omp_get_thread_num(), omp_get_num_threads(), static_cast<std::size_t>(lo),
                    static_cast<std::size_t>(hi), [&](std::size_t i) { return s.pos[i]; },
                    [] { threads_barrier(); });
    // The grains copied into the grid's binned order, so that a run of cells is one
    // stretch of memory.
    const auto grid = grid_.view();
    for (std::int64_t k = lo; k < hi; ++k) {  // the same share of the slots
      const std::uint32_t j = grid.items[k];
      for (int a = 0; a < D; ++a) slots_.r[a][static_cast<std::size_t>(k)] = s.pos[j][a];
      slots_.d[static_cast<std::size_t>(k)] = s.diameter[j];
      slots_.index[static_cast<std::size_t>(k)] = j;
    }
    threads_barrier();
    scan_share(s, blocks, query);
    threads_barrier();
    // The rows' places (each share's after the earlier shares'), and the crossing
    // pairs' places in the pair buffer.
    std::uint32_t at = 0, x_at = 0;
    for (std::size_t u = 0; u < me; ++u) at += scan_[u].pairs, x_at += scan_[u].crossing;
    if (me == 0) {
      std::uint32_t pairs = 0, crossing_pairs = 0, longest_row = 0;
      for (std::size_t u = 0; u < team; ++u) {
        pairs += scan_[u].pairs;
        crossing_pairs += scan_[u].crossing;
        longest_row = std::max(longest_row, scan_[u].longest);
      }
      max_row_ = longest_row;
      nbr_.resize(pairs);
      owner_.resize(pairs);
      lower_cross_.resize(crossing_pairs);
      cross_index_[n] = crossing_pairs;
    }
    std::uint32_t* const start = start_.data();
    const std::uint32_t first_slot = at;
    for (std::int64_t ii = lo; ii < hi; ++ii) {
      const auto i = static_cast<std::size_t>(ii);
      at += start[i + 1];
      start[i + 1] = at;
    }
    threads_barrier();
    const auto used = static_cast<std::ptrdiff_t>(scan_[me].pairs);
    std::copy(scan_[me].rows.begin(), scan_[me].rows.begin() + used, nbr_.begin() + first_slot);
    std::copy(scan_[me].owners.begin(), scan_[me].owners.begin() + used, owner_.begin() + first_slot);
    // The pairs that cross from one block into a later one, seen from both partners.
    std::uint32_t* const crossing = cross_slot_.data();
    for (std::int64_t ii = lo; ii < hi; ++ii) {
      const auto i = static_cast<std::uint32_t>(ii);
      const std::uint32_t p = start[i + 1] - crossing[i];
      crossing[i] = p;
      cross_index_[i] = x_at;
      for (std::uint32_t q = p; q < start[i + 1]; ++q, ++x_at) lower_cross_[x_at] = {nbr_[q], x_at, i};
    }
  });
  // By higher partner, then by lower partner (q ascends with it).
  std::sort(lower_cross_.begin(), lower_cross_.end(),
            [](const LowerCross& x, const LowerCross& y) { return x.j != y.j ? x.j < y.j : x.q < y.q; });
  const std::size_t nblocks = blocks.count();
  lower_block_.resize(nblocks + 1);
  for (std::size_t b = 0; b <= nblocks; ++b)
    lower_block_[b] = static_cast<std::uint32_t>(
        std::lower_bound(lower_cross_.begin(), lower_cross_.end(), blocks.start(b),
                         [](const LowerCross& x, std::uint32_t j) { return x.j < j; }) -
        lower_cross_.begin());
}

template <int D>
bool GrainLists<D>::still_complete(const State<D>& s, std::span<const FastList> fast, std::size_t fast_count,
                                   const Vec<D>& centre, double cf, const Container<D>& box) const {
  const std::size_t n = s.size();
  if (fast_count == 0 || fast_count > std::max<std::size_t>(64, n / 128)) return fast_count == 0;
  const auto grid = grid_.view();
  const std::uint32_t* const items = grid_.items();
  // Each thread takes the fast grains it drifted (their state, and most of their
  // neighbours', is in its cache). Any thread that finds a missing pair says so, and the
  // others stop at their next grain: the answer is the same. The flag has a cache line of
  // its own: the others read it at every grain.
  struct alignas(64) Flag { std::atomic<bool> v{false}; } missing;
  with_min_image(box, [&](const auto sep) {
    // Whether pair (a, b), in range now, is listed (row min(a, b) is sorted).
    auto listed = [&](std::uint32_t a, std::uint32_t b) {
      const std::uint32_t lo = std::min(a, b), hi = std::max(a, b);
      return std::binary_search(nbr_.data() + start_[lo], nbr_.data() + start_[lo + 1], hi);
    };
    auto in_range = [&](std::uint32_t a, std::uint32_t b) {
      const double sigma = 0.5 * (s.diameter[a] + s.diameter[b]);
      return norm2(sep(s.pos[a], s.pos[b])) < range_squared(cf, sigma);
    };
    on_threads([&] {
      const auto team = static_cast<std::size_t>(omp_get_num_threads());
      const std::size_t lists = fast.size();
      bool complete = true;
      for (auto u = static_cast<std::size_t>(omp_get_thread_num()); u < lists && complete; u += team) {
        const auto& mine = fast[u].grains;
        for (std::size_t f = 0; f < mine.size() && complete; ++f) {
          const std::uint32_t i = mine[f];
          for (const auto& run : grid.runs_around(s.pos[i] - centre)) {
            if (!complete) break;
            for (std::uint32_t k = grid.slot_begin(run); k < grid.slot_end(run); ++k) {
              const std::uint32_t j = items[k];
              if (j != i && in_range(i, j) && !listed(i, j)) {
                complete = false;
                break;
              }
            }
          }
          // Pairwise, with the fast grains after it in the lists' order.
          auto with = [&](std::uint32_t j) {
            if (in_range(i, j) && !listed(i, j)) complete = false;
          };
          for (std::size_t g = f + 1; g < mine.size() && complete; ++g) with(mine[g]);
          for (std::size_t w = u + 1; w < lists && complete; ++w)
            for (const std::uint32_t j : fast[w].grains) with(j);
          if (!complete) missing.v.store(true, std::memory_order_relaxed);
          else complete = !missing.v.load(std::memory_order_relaxed);
        }
      }
    });
  });
  return !missing.v.load();
}

template class GrainLists<2>;
template class GrainLists<3>;

}  // namespace granseg
