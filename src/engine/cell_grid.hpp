#pragma once
// A uniform grid of cells, at least `cell_size` wide, over a K-dimensional box.
// Points are binned with a counting sort, so each cell lists its points in
// increasing index order: the result does not depend on thread count.
//
// Cells are numbered with the last axis fastest. Along the last axis (the height, for
// the grains) the grid covers only the cells the points occupy at the bin, unless that
// axis is periodic: a bed fills a few layers of a tall container, and empty cells would
// cost memory and cache in every bin. A cell's neighbours are worked out from a table of
// its column's neighbour columns, not stored per cell, for the same reason.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <span>
#include <vector>

#include "model/vec.hpp"

namespace granseg {

template <int K>
class CellGrid {
 public:
  // Consecutive cells first .. last (along the last axis), whose points lie next to
  // each other in the binned order: slots start(first) .. start(last + 1) - 1.
  struct Run { std::uint32_t first, last; };

  // The neighbour cells of one cell (those within one step along each axis, itself
  // included, each once) as runs: one per neighbour column (at most 3^(K-1)), two where
  // a periodic last axis wraps. In no particular order.
  struct Runs {
    static constexpr int kMax = K == 1 ? 2 : K == 2 ? 6 : 18;
    Run run[kMax];
    int count = 0;
    const Run* begin() const { return run; }
    const Run* end() const { return run + count; }
  };

  // Where the cells are: enough to find a point's cell and its neighbours.
  struct Geometry {
    double lo[K]{}, inv[K]{};
    int n[K]{};          // cells along each axis (the last: the occupied ones)
    int first_last = 0;  // the first occupied cell along the last axis, of the whole box's
    int full_last = 1;   // the whole box's cells along the last axis
    bool periodic[K]{};

    // A point's cell index along axis a; points outside the grid join its edge cells
    // (an edge cell reaches on to infinity, so its neighbours are still all there are).
    int index(int a, double x) const {
      int q = static_cast<int>(std::floor((x - lo[a]) * inv[a]));
      if (periodic[a]) {
        if (q < 0 || q >= n[a]) q = ((q % n[a]) + n[a]) % n[a];
        return q;
      }
      if (a == K - 1) q = std::clamp(q, 0, full_last - 1) - first_last;
      return std::clamp(q, 0, n[a] - 1);
    }
    // The columns (cells along the first K - 1 axes) within one step of column q along
    // each of those axes, each once (a periodic axis of fewer than three cells gives
    // each of its cells once). Returns how many.
    static constexpr int kColumns = K == 1 ? 1 : K == 2 ? 3 : 9;
    int neighbour_columns(const int (&q)[K], std::uint32_t (&out)[kColumns]) const {
      int along[K][3]{}, count[K]{};
      for (int a = 0; a + 1 < K; ++a) {
        const int m = n[a];
        if (!periodic[a]) {
          for (int p = std::max(q[a] - 1, 0); p <= std::min(q[a] + 1, m - 1); ++p) along[a][count[a]++] = p;
        } else if (m < 3) {
          for (int p = 0; p < m; ++p) along[a][count[a]++] = p;
        } else {
          along[a][0] = q[a] == 0 ? m - 1 : q[a] - 1;
          along[a][1] = q[a];
          along[a][2] = q[a] == m - 1 ? 0 : q[a] + 1;
          count[a] = 3;
        }
      }
      int total = 0;
      if constexpr (K == 1) {
        out[total++] = 0;
      } else if constexpr (K == 2) {
        for (int i = 0; i < count[0]; ++i) out[total++] = static_cast<std::uint32_t>(along[0][i]);
      } else {
        static_assert(K == 3, "CellGrid: 1 to 3 axes");
        for (int i = 0; i < count[0]; ++i)
          for (int j = 0; j < count[1]; ++j) out[total++] = static_cast<std::uint32_t>(along[0][i] * n[1] + along[1][j]);
      }
      return total;
    }
    // The runs of cell q (its index along the last axis) in the given columns: one
    // stretch along the last axis per column, or two where a periodic axis wraps.
    void add_runs(int q, const std::uint32_t* columns, int count, Runs& out) const {
      const int m = n[K - 1];
      int from[2], to[2], stretches = 1;
      if (!periodic[K - 1]) {
        from[0] = std::max(q - 1, 0), to[0] = std::min(q + 1, m - 1);
      } else if (m < 3) {
        from[0] = 0, to[0] = m - 1;
      } else if (q == 0 || q == m - 1) {
        from[0] = 0, to[0] = q == 0 ? 1 : 0;
        from[1] = q == 0 ? m - 1 : m - 2, to[1] = m - 1;
        stretches = 2;
      } else {
        from[0] = q - 1, to[0] = q + 1;
      }
      for (int c = 0; c < count; ++c) {
        const std::uint32_t first = columns[c] * static_cast<std::uint32_t>(m);
        for (int k = 0; k < stretches; ++k)
          out.run[out.count++] = {first + static_cast<std::uint32_t>(from[k]), first + static_cast<std::uint32_t>(to[k])};
      }
    }
    // The runs of the cell a point at r is binned in (or would be).
    Runs runs_around(const Vec<K>& r) const {
      int q[K];
      for (int a = 0; a < K; ++a) q[a] = index(a, r[a]);
      std::uint32_t columns[kColumns];
      const int count = neighbour_columns(q, columns);
      Runs out;
      add_runs(q[K - 1], columns, count, out);
      return out;
    }
  };

  // periodic[a]: the grid wraps along axis a (the box length must then be exact).
  void configure(const double (&lo)[K], const double (&hi)[K], const bool (&periodic)[K],
                 double cell_size) {
    for (int a = 0; a < K; ++a) {
      g_.lo[a] = lo[a];
      const double len = std::max(hi[a] - lo[a], cell_size);
      g_.n[a] = std::max(1, static_cast<int>(std::floor(len / cell_size)));
      g_.inv[a] = g_.n[a] / len;
      g_.periodic[a] = periodic[a];
    }
    g_.full_last = g_.n[K - 1];
    g_.first_last = 0;
    cells_ = cell_count(g_);
    // Each column's neighbour columns, a fixed number of slots per column.
    const std::size_t columns = cells_ / static_cast<std::size_t>(g_.n[K - 1]);
    column_nbrs_.assign(columns * Geometry::kColumns, 0);
    column_nbr_count_.assign(columns, 0);
    for (std::size_t col = 0; col < columns; ++col) {
      int q[K]{};
      std::size_t rest = col;
      for (int a = K - 2; a >= 0; --a) {
        q[a] = static_cast<int>(rest % static_cast<std::size_t>(g_.n[a]));
        rest /= static_cast<std::size_t>(g_.n[a]);
      }
      std::uint32_t out[Geometry::kColumns];
      const int count = g_.neighbour_columns(q, out);
      std::copy(out, out + count, column_nbrs_.begin() + static_cast<std::ptrdiff_t>(col * Geometry::kColumns));
      column_nbr_count_[col] = static_cast<std::uint8_t>(count);
    }
  }

  // Bins points 0 .. count - 1 on this thread.
  template <class PointOf>
  void bin(std::size_t count, PointOf point_of) {
    prepare_bin(count, 1);
    bin_share(0, 1, 0, count, point_of, [] {});
  }

  // The same bin shared by `threads` threads, each binning its own share of the points
  // (a bin on one thread would keep the others waiting through it). Call prepare_bin on one thread first, then bin_share on every
  // thread t of the `threads` (at most as many as prepared) with its share, points
  // lo .. hi - 1 (the shares in thread order, together 0 .. count - 1), and barrier() a
  // barrier of all of them. The result is the one-thread bin's, bit for bit. Returns at a
  // barrier, with the grid complete.
  void prepare_bin(std::size_t count, int threads) {
    cell_.resize(count);
    column_.resize(count);  // kept for runs_of, which would otherwise divide to find it
    items_.resize(count);
    shares_.resize(static_cast<std::size_t>(threads));
  }

  template <class PointOf, class Barrier>
  void bin_share(int t, int threads, std::size_t lo, std::size_t hi, PointOf point_of, Barrier barrier) {
    const auto team = std::span<Share>(shares_.data(), static_cast<std::size_t>(threads));
    Share& mine = shares_[static_cast<std::size_t>(t)];
    // 1. The share's extent along the last axis (the last axis's cells are narrowed to
    // the points'). The geometry is read here, before any thread changes it.
    Geometry g = g_;
    if (!g.periodic[K - 1] && lo < hi) {
      double x_lo = point_of(lo)[K - 1], x_hi = x_lo;
      for (std::size_t i = lo + 1; i < hi; ++i) {
        const double x = point_of(i)[K - 1];
        x_lo = std::min(x_lo, x);
        x_hi = std::max(x_hi, x);
      }
      mine.x_lo = x_lo;
      mine.x_hi = x_hi;
    }
    mine.empty = lo >= hi;
    barrier();
    // 2. The same narrowed geometry on every thread, from all the extents; each thread's
    // points' cells and its count of points in each cell.
    if (!g.periodic[K - 1]) narrow_last_axis(g, team);
    const std::size_t cells = cell_count(g);
    if (t == 0) {
      g_ = g;
      cells_ = cells;
      start_.resize(cells + 1);
      top_.resize(cells);
    }
    std::vector<std::uint32_t>& count_in = mine.count;
    count_in.assign(cells, 0);
    const auto m = static_cast<std::uint32_t>(g.n[K - 1]);
    for (std::size_t i = lo; i < hi; ++i) {
      const Vec<K> r = point_of(i);
      std::uint32_t col = 0;  // the cell is col * m + its index along the last axis
      for (int a = 0; a + 1 < K; ++a)
        col = col * static_cast<std::uint32_t>(g.n[a]) + static_cast<std::uint32_t>(g.index(a, r[a]));
      column_[i] = col;
      cell_[i] = col * m + static_cast<std::uint32_t>(g.index(K - 1, r[K - 1]));
      ++count_in[cell_[i]];
    }
    barrier();
    // 3. Each thread adds up a stretch of the cells; then it works out their starts and,
    // in each, where each thread's points go (thread by thread: each cell lists its
    // points in ascending order). The counts become those places.
    const std::size_t c_lo = cells * static_cast<std::size_t>(t) / static_cast<std::size_t>(threads);
    const std::size_t c_hi = cells * static_cast<std::size_t>(t + 1) / static_cast<std::size_t>(threads);
    std::uint32_t total = 0;
    for (const Share& other : team)
      for (std::size_t c = c_lo; c < c_hi; ++c) total += other.count[c];
    mine.stretch_total = total;
    barrier();
    std::uint32_t at = 0;
    for (int u = 0; u < t; ++u) at += team[static_cast<std::size_t>(u)].stretch_total;
    for (std::size_t c = c_lo; c < c_hi; ++c) {
      start_[c] = at;
      for (Share& other : team) {
        const std::uint32_t here = other.count[c];
        other.count[c] = at;
        at += here;
      }
      top_[c] = 0;
    }
    if (t == threads - 1) start_[cells] = at;
    barrier();
    // 4. Each thread places its points. The point that fills a cell's last slot is its
    // largest (the cell's points are placed in ascending order), so exactly one thread
    // writes each occupied cell's top.
    for (std::size_t i = lo; i < hi; ++i) {
      const std::uint32_t c = cell_[i];
      const std::uint32_t slot = count_in[c]++;
      items_[slot] = static_cast<std::uint32_t>(i);
      if (slot + 1 == start_[c + 1]) top_[c] = static_cast<std::uint32_t>(i);
    }
    barrier();
  }

  std::size_t cells() const { return cells_; }
  // Points in the binned order: items()[k] is the point in slot k.
  const std::uint32_t* items() const { return items_.data(); }

  // The same lookups through raw pointers and a copy of the geometry, for hot loops
  // that copy the view into thread-private variables (valid until the next bin or
  // configure).
  struct View {
    Geometry g;
    const std::uint32_t *items, *start, *top, *cell, *column, *column_nbrs;
    const std::uint8_t* column_nbr_count;
    Runs runs_around(const Vec<K>& r) const { return g.runs_around(r); }
    // The runs of binned point i's cell (as runs_around its position, from the bin's
    // record of its cell).
    Runs runs_of(std::size_t i) const {
      const std::uint32_t col = column[i];
      Runs out;
      g.add_runs(static_cast<int>(cell[i] - col * static_cast<std::uint32_t>(g.n[K - 1])),
                 column_nbrs + static_cast<std::size_t>(col) * Geometry::kColumns, column_nbr_count[col], out);
      return out;
    }
    // The binned order's slots of a run: items[slot] is the point in that slot.
    std::uint32_t slot_begin(const Run& r) const { return start[r.first]; }
    std::uint32_t slot_end(const Run& r) const { return start[r.last + 1]; }
    // The largest point index in a run's cells (0 when they are empty).
    std::uint32_t top_of(const Run& r) const {
      std::uint32_t t = top[r.first];
      for (std::uint32_t c = r.first + 1; c <= r.last; ++c) t = std::max(t, top[c]);
      return t;
    }
  };
  View view() const {
    return {g_, items_.data(), start_.data(), top_.data(), cell_.data(), column_.data(), column_nbrs_.data(),
            column_nbr_count_.data()};
  }

 private:
  // One binning thread's extent along the last axis and counts per cell (then its next
  // free slot in each), on lines of their own.
  struct alignas(64) Share {
    double x_lo = 0, x_hi = 0;
    bool empty = true;
    std::uint32_t stretch_total = 0;  // points in the thread's stretch of cells
    std::vector<std::uint32_t> count;
  };

  static std::size_t cell_count(const Geometry& g) {
    std::size_t total = 1;
    for (int a = 0; a < K; ++a) total *= static_cast<std::size_t>(g.n[a]);
    return total;
  }

  // g's last axis's cells narrowed to those from the lowest point's to the highest's,
  // from the shares' extents (the cell of each point is the one the whole box's grid
  // gives it, so the binned order is that grid's).
  static void narrow_last_axis(Geometry& g, std::span<const Share> team) {
    g.first_last = 0;
    g.n[K - 1] = g.full_last;
    bool any = false;
    double x_lo = 0, x_hi = 0;
    for (const Share& sh : team) {
      if (sh.empty) continue;
      x_lo = any ? std::min(x_lo, sh.x_lo) : sh.x_lo;
      x_hi = any ? std::max(x_hi, sh.x_hi) : sh.x_hi;
      any = true;
    }
    int q_lo = 0, q_hi = 0;
    if (any) {
      q_lo = g.index(K - 1, x_lo);  // index is monotonic in x, so these bound every point's
      q_hi = g.index(K - 1, x_hi);
    }
    g.first_last = q_lo;
    g.n[K - 1] = q_hi - q_lo + 1;
  }

  Geometry g_;
  std::size_t cells_ = 0;
  std::vector<std::uint32_t> start_, items_, cell_, column_;
  std::vector<std::uint32_t> column_nbrs_;    // per column: its neighbour columns (kColumns slots)
  std::vector<std::uint8_t> column_nbr_count_;  // per column: how many of its slots are used
  std::vector<std::uint32_t> top_;   // per cell: its largest point index (0: empty)
  std::vector<Share> shares_;        // the bin's scratch, one per thread
};

}  // namespace granseg
