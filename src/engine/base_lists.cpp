#include "engine/base_lists.hpp"

#include <omp.h>

#include <algorithm>
#include <atomic>

#include "engine/list_rows.hpp"
#include "engine/parallel.hpp"

namespace granseg {

template <int D>
void BaseLists<D>::configure(const BaseProfile& base, double period, double reach) {
  if (base.size() == 0) return;
  const double smin = *std::min_element(base.s.begin(), base.s.end());
  const double smax = *std::max_element(base.s.begin(), base.s.end());
  const double zmin = *std::min_element(base.z.begin(), base.z.end());
  const double zmax = base.top();
  double lo[2] = {period > 0 ? 0.0 : smin - reach, zmin - reach};
  double hi[2] = {period > 0 ? period : smax + reach, zmax + reach};
  bool per[2] = {period > 0, false};
  grid_.configure(lo, hi, per, reach);
  grid_.bin(base.size(), [&](std::size_t k) { return Vec<2>{{base.s[k], base.z[k]}}; });
}

namespace {

// A base-frame position (the base zb higher).
template <int D>
Vec<D> base_frame(Vec<D> r, double zb) {
  r[D - 1] -= zb;
  return r;
}

}  // namespace

// Each thread's share of the rows at width cap_ into scratch_; false if a row overflowed.
template <int D>
template <class Map>
bool BaseLists<D>::scan(const State<D>& s, const ThreadBlocks& blocks, const BaseProfile& base, const Map& map,
                        double zb, double cf, double skin) {
  const auto cap = static_cast<std::size_t>(cap_);
  const std::int64_t n = static_cast<std::int64_t>(s.size());
  const double top = base.top();
  std::atomic<bool> overflow{false};
  on_threads([&] {
    const auto [lo, hi] = blocks.this_threads_share(n);
    bool over = false;
    std::uint32_t rows = 0, pairs = 0;
    std::vector<std::uint32_t> found;  // a row's candidates
    const double* const base_s = base.s.data();
    const double* const base_z = base.z.data();
    const auto bgrid = grid_.view();
    for (std::int64_t ii = lo; ii < hi; ++ii) {
      const auto i = static_cast<std::size_t>(ii);
      ref_[i] = base_frame(s.pos[i], zb);
      const double reach = cf * 0.5 * (s.diameter[i] + base.diameter) + skin;
      const Vec<2> q = map.profile(s.pos[i], zb);
      const double slack = skin + std::max(0.0, q[1] - (top + reach));
      inv_slack2_[i] = 1.0 / (slack * slack);
      std::uint32_t count = 0;
      if (q[1] < top + reach) {
        const auto runs = bgrid.runs_around(q);
        std::size_t candidates_here = 0;
        for (const auto& run : runs) candidates_here += bgrid.slot_end(run) - bgrid.slot_begin(run);
        if (found.size() < candidates_here) found.resize(2 * candidates_here);
        // Each candidate written, kept or not without a branch (as in the grain lists).
        for (const auto& run : runs) {
          for (std::uint32_t slot = bgrid.slot_begin(run); slot < bgrid.slot_end(run); ++slot) {
            const std::uint32_t k = bgrid.items[slot];
            const double dsv = map.ds(q[0], base_s[k]);
            const double dz = q[1] - base_z[k];
            found[count] = k;
            count += static_cast<std::uint32_t>(dsv * dsv + dz * dz < reach * reach);
          }
        }
        if (count > cap) {
          over = true;
          count = 0;
        }
        std::uint32_t* row = scratch_.data() + i * cap;
        std::copy(found.begin(), found.begin() + count, row);
        sort_row(row, row + count);
      }
      start_[i + 1] = count;
      rows += count > 0 ? 1 : 0;
      pairs += count;
    }
    tally_[static_cast<std::size_t>(omp_get_thread_num())] = {rows, pairs};
    if (over) overflow.store(true, std::memory_order_relaxed);
  });
  return !overflow.load();
}

// The rows of consecutive grains next to each other (the force sweep reads them in
// order; rows at a fixed stride, mostly empty, would cost a cache miss each in a large
// bed). Each thread moves its own share.
template <int D>
void BaseLists<D>::compress(std::size_t n, const ThreadBlocks& blocks) {
  std::uint32_t rows = 0, pairs = 0;
  for (const auto& t : tally_) rows += t.rows, pairs += t.pairs;
  rows_.resize(rows);
  nbr_.resize(pairs);
  const auto cap = static_cast<std::size_t>(cap_);
  on_threads([&] {
    const auto me = static_cast<std::size_t>(omp_get_thread_num());
    std::uint32_t row_at = 0, at = 0;  // after the earlier shares' rows and pairs
    for (std::size_t u = 0; u < me; ++u) row_at += tally_[u].rows, at += tally_[u].pairs;
    for (auto [ii, ii_end] = blocks.this_threads_share(static_cast<std::int64_t>(n)); ii < ii_end; ++ii) {
      const auto i = static_cast<std::size_t>(ii);
      const std::uint32_t count = start_[i + 1];
      if (count > 0) rows_[row_at++] = static_cast<std::uint32_t>(i);
      std::copy(scratch_.begin() + static_cast<std::ptrdiff_t>(i * cap),
                scratch_.begin() + static_cast<std::ptrdiff_t>(i * cap + count), nbr_.begin() + at);
      at += count;
      start_[i + 1] = at;
    }
  });
}

template <int D>
void BaseLists<D>::build(const State<D>& s, const ThreadBlocks& blocks, const BaseProfile& base,
                         BaseMapping mapping, double period, double zb, double cf, double skin) {
  const std::size_t n = s.size();
  ref_.resize(n);
  start_.resize(n + 1);
  start_[0] = 0;
  inv_slack2_.resize(n);
  if (base.size() == 0) {
    std::fill(start_.begin(), start_.end(), 0u);
    std::fill(inv_slack2_.begin(), inv_slack2_.end(), 0.0);
    for (std::size_t i = 0; i < n; ++i) ref_[i] = base_frame(s.pos[i], zb);
    return;
  }
  tally_.assign(thread_count(), Tally{});
  while (true) {
    scratch_.resize(n * static_cast<std::size_t>(cap_));
    bool fits = false;
    with_base_map<D>(mapping, period, [&](const auto map) { fits = scan(s, blocks, base, map, zb, cf, skin); });
    if (fits) break;
    cap_ *= 2;
  }
  compress(n, blocks);
}

template class BaseLists<2>;
template class BaseLists<3>;

}  // namespace granseg
