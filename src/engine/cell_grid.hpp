#pragma once
// A uniform grid of cells, at least `cell_size` wide, over a K-dimensional box.
// Points are binned with a counting sort, so each cell lists its points in
// increasing index order: the result does not depend on thread count.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "model/vec.hpp"

namespace granseg {

template <int K>
class CellGrid {
 public:
  // periodic[a]: the grid wraps along axis a (the box length must then be exact).
  void configure(const double (&lo)[K], const double (&hi)[K], const bool (&periodic)[K],
                 double cell_size) {
    std::size_t total = 1;
    for (int a = 0; a < K; ++a) {
      lo_[a] = lo[a];
      const double len = std::max(hi[a] - lo[a], cell_size);
      n_[a] = std::max(1, static_cast<int>(std::floor(len / cell_size)));
      inv_[a] = n_[a] / len;
      periodic_[a] = periodic[a];
      total *= static_cast<std::size_t>(n_[a]);
    }
    cells_ = total;
    build_neighbour_table();
  }

  std::uint32_t cell_of(const Vec<K>& r) const {
    std::uint32_t c = 0;
    for (int a = 0; a < K; ++a) {
      int q = static_cast<int>(std::floor((r[a] - lo_[a]) * inv_[a]));
      if (periodic_[a]) q = ((q % n_[a]) + n_[a]) % n_[a];
      q = std::clamp(q, 0, n_[a] - 1);  // stragglers outside the box join the edge cells
      c = c * static_cast<std::uint32_t>(n_[a]) + static_cast<std::uint32_t>(q);
    }
    return c;
  }

  template <class PointOf>
  void bin(std::size_t count, PointOf point_of) {
    start_.assign(cells_ + 1, 0);
    top_.assign(cells_, 0);
    cell_.resize(count);
    for (std::size_t i = 0; i < count; ++i) {
      cell_[i] = cell_of(point_of(i));
      ++start_[cell_[i] + 1];
    }
    for (std::size_t c = 0; c < cells_; ++c) start_[c + 1] += start_[c];
    items_.resize(count);
    fill_.assign(start_.begin(), start_.end() - 1);
    // In ascending order, so each cell's last point written is its largest (the grid has
    // more cells than points, most of them empty: no pass over the cells for it).
    for (std::size_t i = 0; i < count; ++i) {
      const std::uint32_t c = cell_[i];
      items_[fill_[c]++] = static_cast<std::uint32_t>(i);
      top_[c] = static_cast<std::uint32_t>(i);
    }
  }

  std::size_t cells() const { return cells_; }
  std::uint32_t cell_of_item(std::size_t i) const { return cell_[i]; }
  const std::uint32_t* begin(std::uint32_t c) const { return items_.data() + start_[c]; }
  const std::uint32_t* end(std::uint32_t c) const { return items_.data() + start_[c + 1]; }
  const std::uint32_t* neighbours_begin(std::uint32_t c) const { return table_.data() + table_start_[c]; }
  const std::uint32_t* neighbours_end(std::uint32_t c) const { return table_.data() + table_start_[c + 1]; }

  // The neighbour cells again, merged into runs of consecutive cells: cells next to
  // each other along the last axis have consecutive numbers, so their points lie
  // next to each other in the binned order (slots start(first) .. start(last + 1) - 1).
  // A scan over runs has a third (3D) of the loops, and of their mispredicted exits,
  // of a scan cell by cell.
  struct Run { std::uint32_t first, last; };

  // The same lookups through raw pointers, for hot loops that copy the view into
  // thread-private variables (valid until the next bin or configure).
  struct View {
    const std::uint32_t *items, *start, *cell, *table, *table_start;
    const Run* runs;
    const std::uint32_t* run_start;
    const std::uint32_t* top;
    std::uint32_t cell_of_item(std::size_t i) const { return cell[i]; }
    const Run* runs_begin(std::uint32_t c) const { return runs + run_start[c]; }
    const Run* runs_end(std::uint32_t c) const { return runs + run_start[c + 1]; }
    // The binned order's slots of a run: items[slot] is the point in that slot.
    std::uint32_t slot_begin(const Run& r) const { return start[r.first]; }
    std::uint32_t slot_end(const Run& r) const { return start[r.last + 1]; }
    // The largest point index in a run's cells (0 when they are empty).
    std::uint32_t top_of(const Run& r) const {
      std::uint32_t t = top[r.first];
      for (std::uint32_t c = r.first + 1; c <= r.last; ++c) t = std::max(t, top[c]);
      return t;
    }
    const std::uint32_t* begin(std::uint32_t c) const { return items + start[c]; }
    const std::uint32_t* end(std::uint32_t c) const { return items + start[c + 1]; }
    const std::uint32_t* neighbours_begin(std::uint32_t c) const { return table + table_start[c]; }
    const std::uint32_t* neighbours_end(std::uint32_t c) const { return table + table_start[c + 1]; }
  };
  View view() const {
    return {items_.data(), start_.data(), cell_.data(), table_.data(), table_start_.data(),
            runs_.data(), run_start_.data(), top_.data()};
  }
  // Points in the binned order: items(k) is the point in slot k.
  const std::uint32_t* items() const { return items_.data(); }

 private:
  // For every cell, the distinct cells within one step along each axis (itself
  // included), in increasing order. Distinct matters when a periodic axis has
  // fewer than three cells.
  void build_neighbour_table() {
    table_start_.assign(cells_ + 1, 0);
    table_.clear();
    run_start_.assign(cells_ + 1, 0);
    runs_.clear();
    std::vector<std::uint32_t> list;
    for (std::size_t c = 0; c < cells_; ++c) {
      int q[K];
      std::size_t rest = c;
      for (int a = K - 1; a >= 0; --a) {
        q[a] = static_cast<int>(rest % static_cast<std::size_t>(n_[a]));
        rest /= static_cast<std::size_t>(n_[a]);
      }
      list.clear();
      int off[K];
      for (int a = 0; a < K; ++a) off[a] = -1;
      while (true) {
        bool valid = true;
        std::uint32_t idx = 0;
        for (int a = 0; a < K; ++a) {
          int p = q[a] + off[a];
          if (periodic_[a]) p = ((p % n_[a]) + n_[a]) % n_[a];
          if (p < 0 || p >= n_[a]) { valid = false; break; }
          idx = idx * static_cast<std::uint32_t>(n_[a]) + static_cast<std::uint32_t>(p);
        }
        if (valid) list.push_back(idx);
        int a = K - 1;
        while (a >= 0 && off[a] == 1) off[a--] = -1;
        if (a < 0) break;
        ++off[a];
      }
      std::sort(list.begin(), list.end());
      list.erase(std::unique(list.begin(), list.end()), list.end());
      table_.insert(table_.end(), list.begin(), list.end());
      table_start_[c + 1] = static_cast<std::uint32_t>(table_.size());
      for (std::size_t k = 0; k < list.size(); ++k) {
        if (k > 0 && list[k] == list[k - 1] + 1) runs_.back().last = list[k];
        else runs_.push_back({list[k], list[k]});
      }
      run_start_[c + 1] = static_cast<std::uint32_t>(runs_.size());
    }
  }

  double lo_[K]{}, inv_[K]{};
  int n_[K]{};
  bool periodic_[K]{};
  std::size_t cells_ = 0;
  std::vector<std::uint32_t> start_, items_, cell_, table_start_, table_;
  std::vector<Run> runs_;
  std::vector<std::uint32_t> run_start_;
  std::vector<std::uint32_t> top_;  // per cell: its largest point index (0: empty)
  std::vector<std::uint32_t> fill_;  // bin's scratch: each cell's next free slot
};

}  // namespace granseg
