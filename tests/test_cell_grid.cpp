// The cell grid: the runs around a point (and those of a binned point, from its cell)
// must hold exactly the points binned in its cell's neighbour cells (worked out here by brute force from each point's cell indices),
// so every point within one cell width of it; their tops must be their largest points;
// and the binned order must be that of a grid over the whole box.
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <random>
#include <utility>
#include <vector>

#include "engine/cell_grid.hpp"

namespace granseg {
namespace {

// A point's cell indices in a grid of the whole box (as configure makes it), by hand.
template <int K>
std::array<int, K> whole_box_indices(const Vec<K>& p, const double (&lo)[K], const double (&hi)[K],
                                     const bool (&per)[K], double cell, int (&n)[K]) {
  std::array<int, K> q{};
  for (int a = 0; a < K; ++a) {
    const double len = std::max(hi[a] - lo[a], cell);
    n[a] = std::max(1, static_cast<int>(std::floor(len / cell)));
    int v = static_cast<int>(std::floor((p[a] - lo[a]) * (n[a] / len)));
    v = per[a] ? ((v % n[a]) + n[a]) % n[a] : std::clamp(v, 0, n[a] - 1);
    q[a] = v;
  }
  return q;
}

template <int K>
void expect_runs_are_the_neighbours(const double (&lo)[K], const double (&hi)[K], const bool (&per)[K], double cell,
                                    double fill_from, double fill_to) {
  CellGrid<K> grid;
  grid.configure(lo, hi, per, cell);
  std::mt19937 rng(7);
  // The points fill a band of the box along the last axis (a bed in its container).
  std::vector<Vec<K>> pts(500);
  for (auto& p : pts)
    for (int a = 0; a < K; ++a) {
      const double bottom = a == K - 1 ? lo[a] + fill_from * (hi[a] - lo[a]) : lo[a];
      const double top = a == K - 1 ? lo[a] + fill_to * (hi[a] - lo[a]) : hi[a];
      p[a] = std::uniform_real_distribution<double>(bottom, top)(rng);
    }
  grid.bin(pts.size(), [&](std::size_t i) { return pts[i]; });
  const auto v = grid.view();
  int n[K];
  std::vector<std::array<int, K>> q(pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i) q[i] = whole_box_indices<K>(pts[i], lo, hi, per, cell, n);

  // The binned order is the whole box's grid's: by cell indices, then by point.
  std::vector<std::uint32_t> expected(pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i) expected[i] = static_cast<std::uint32_t>(i);
  std::stable_sort(expected.begin(), expected.end(), [&](auto a, auto b) { return q[a] < q[b]; });
  ASSERT_EQ(std::vector<std::uint32_t>(grid.items(), grid.items() + pts.size()), expected);
  if (!per[K - 1] && fill_to - fill_from < 0.5) {
    int whole = 1;
    for (int a = 0; a < K; ++a) whole *= n[a];
    EXPECT_LT(grid.cells(), static_cast<std::size_t>(whole)) << "the last axis is not narrowed to the points";
  }

  // A binned point's runs, from the bin's record of its cell, are those around it.
  auto as_list = [](const auto& runs) {
    std::vector<std::pair<std::uint32_t, std::uint32_t>> out;
    for (const auto& run : runs) out.emplace_back(run.first, run.last);
    std::sort(out.begin(), out.end());
    return out;
  };
  for (std::size_t i = 0; i < pts.size(); ++i) ASSERT_EQ(as_list(v.runs_of(i)), as_list(v.runs_around(pts[i])));

  // Query points inside the box and beyond its occupied part (above the points, below
  // the box, outside along every axis).
  std::vector<Vec<K>> queries(pts.begin(), pts.begin() + 100);
  for (int k = 0; k < 200; ++k) {
    Vec<K> r;
    for (int a = 0; a < K; ++a) {
      const double span = hi[a] - lo[a];
      r[a] = std::uniform_real_distribution<double>(lo[a] - 0.3 * span, hi[a] + 0.3 * span)(rng);
    }
    queries.push_back(r);
  }
  for (const auto& r : queries) {
    std::vector<std::uint32_t> from_runs;
    for (const auto& run : v.runs_around(r)) {
      ASSERT_LE(run.first, run.last);
      ASSERT_LT(run.last, grid.cells());
      std::uint32_t largest = 0;
      for (std::uint32_t k = v.slot_begin(run); k < v.slot_end(run); ++k) {
        from_runs.push_back(grid.items()[k]);
        largest = std::max(largest, grid.items()[k]);
      }
      // A run's top is its largest point (0 when empty): the list scan skips the runs
      // whose top is not above the grain.
      ASSERT_EQ(v.top_of(run), largest);
    }
    std::sort(from_runs.begin(), from_runs.end());
    ASSERT_EQ(std::adjacent_find(from_runs.begin(), from_runs.end()), from_runs.end()) << "a point twice";
    // By brute force: the points whose whole-box cell is within one step of the query's
    // along every axis (wrapping where periodic), with the query's beyond-the-box
    // indices clamped as a point's would be.
    const auto qr = whole_box_indices<K>(r, lo, hi, per, cell, n);
    std::vector<std::uint32_t> near;
    for (std::size_t i = 0; i < pts.size(); ++i) {
      bool ok = true;
      for (int a = 0; a < K; ++a) {
        int d = std::abs(q[i][a] - qr[a]);
        if (per[a]) d = std::min(d, n[a] - d);
        // The occupied part's edge cells reach on: a query beyond them sees their points.
        if (a == K - 1 && !per[a]) {
          int qmin = n[a], qmax = -1;
          for (const auto& qq : q) qmin = std::min(qmin, qq[a]), qmax = std::max(qmax, qq[a]);
          d = std::abs(q[i][a] - std::clamp(qr[a], qmin, qmax));
        }
        ok = ok && d <= 1;
      }
      if (ok) near.push_back(static_cast<std::uint32_t>(i));
    }
    ASSERT_EQ(from_runs, near);
    // And so every point within a cell width of the query (the neighbour search's need).
    for (std::size_t i = 0; i < pts.size(); ++i) {
      double d2 = 0;
      for (int a = 0; a < K; ++a) {
        double d = pts[i][a] - r[a];
        if (per[a]) d -= (hi[a] - lo[a]) * std::nearbyint(d / (hi[a] - lo[a]));
        d2 += d * d;
      }
      if (d2 < cell * cell) {
        ASSERT_TRUE(std::binary_search(from_runs.begin(), from_runs.end(), static_cast<std::uint32_t>(i)));
      }
    }
  }

  // Binned again (fewer points, some cells emptied): no top is left from the first bin.
  grid.bin(pts.size() / 5, [&](std::size_t i) { return pts[i]; });
  const auto w = grid.view();
  for (const auto& r : queries)
    for (const auto& run : w.runs_around(r)) {
      std::uint32_t largest = 0;
      for (std::uint32_t k = w.slot_begin(run); k < w.slot_end(run); ++k) largest = std::max(largest, grid.items()[k]);
      ASSERT_EQ(w.top_of(run), largest) << "rebinned";
    }
}

TEST(CellGrid, RunsAreTheNeighbourCells2D) {
  const double lo[2] = {0, 0}, hi[2] = {10, 6};
  expect_runs_are_the_neighbours<2>(lo, hi, {false, false}, 1.3, 0, 1.0);
  expect_runs_are_the_neighbours<2>(lo, hi, {false, false}, 1.3, 0, 0.3);  // a bed low in its box
  expect_runs_are_the_neighbours<2>(lo, hi, {true, false}, 1.3, 0.4, 0.7);  // thrown up
  expect_runs_are_the_neighbours<2>(lo, hi, {true, false}, 4.0, 0, 1.0);  // two cells across: no repeats
}

TEST(CellGrid, RunsAreTheNeighbourCells3D) {
  const double lo[3] = {-5, -5, 0}, hi[3] = {5, 5, 8};
  expect_runs_are_the_neighbours<3>(lo, hi, {false, false, false}, 1.1, 0, 0.25);
  expect_runs_are_the_neighbours<3>(lo, hi, {false, true, false}, 1.1, 0.3, 0.6);
  expect_runs_are_the_neighbours<3>(lo, hi, {true, true, true}, 1.9, 0, 1.0);  // wraps along the last axis too
  expect_runs_are_the_neighbours<3>(lo, hi, {true, true, true}, 3.0, 0, 1.0);  // two cells along the last
}

// The bin shared by several threads, each its own share of the points (uneven shares, one
// of them empty), is the one-thread bin: the same binned order, cell starts, tops and
// cells, and the same narrowed geometry.
template <int K>
void expect_shared_bin_is_one_thread_bin(const double (&lo)[K], const double (&hi)[K], const bool (&per)[K],
                                         double cell, int threads) {
  std::mt19937 rng(11);
  std::vector<Vec<K>> pts(700);
  for (auto& p : pts)
    for (int a = 0; a < K; ++a)
      p[a] = std::uniform_real_distribution<double>(lo[a], a == K - 1 ? lo[a] + 0.4 * (hi[a] - lo[a]) : hi[a])(rng);
  auto point_of = [&](std::size_t i) { return pts[i]; };
  CellGrid<K> one, shared;
  one.configure(lo, hi, per, cell);
  shared.configure(lo, hi, per, cell);
  one.bin(pts.size(), point_of);
  // Share t ends at n (t + 1)^2 / T^2; with three threads or more the second is empty.
  std::vector<std::size_t> ends(static_cast<std::size_t>(threads) + 1, 0);
  for (int t = 0; t < threads; ++t)
    ends[static_cast<std::size_t>(t) + 1] =
        t == 1 && threads > 2 ? ends[1]
                              : pts.size() * static_cast<std::size_t>((t + 1) * (t + 1)) / static_cast<std::size_t>(threads * threads);
  for (int round = 0; round < 2; ++round) {  // twice: a rebin reuses the scratch
    shared.prepare_bin(pts.size(), threads);
    int team = 0;
#pragma omp parallel num_threads(threads)
    {
      const int t = omp_get_thread_num();
#pragma omp single
      team = omp_get_num_threads();
      if (team == threads)
        shared.bin_share(t, threads, ends[static_cast<std::size_t>(t)], ends[static_cast<std::size_t>(t) + 1], point_of,
                         [] {
#pragma omp barrier
                         });
    }
    ASSERT_EQ(team, threads) << "OpenMP gave a smaller team";
    ASSERT_EQ(shared.cells(), one.cells());
    const auto a = one.view(), b = shared.view();
    const std::size_t n = pts.size(), cells = one.cells();
    EXPECT_EQ(b.g.n[K - 1], a.g.n[K - 1]);
    EXPECT_EQ(b.g.first_last, a.g.first_last);
    EXPECT_EQ(std::vector<std::uint32_t>(b.items, b.items + n), std::vector<std::uint32_t>(a.items, a.items + n));
    EXPECT_EQ(std::vector<std::uint32_t>(b.start, b.start + cells + 1),
              std::vector<std::uint32_t>(a.start, a.start + cells + 1));
    EXPECT_EQ(std::vector<std::uint32_t>(b.top, b.top + cells), std::vector<std::uint32_t>(a.top, a.top + cells));
    EXPECT_EQ(std::vector<std::uint32_t>(b.cell, b.cell + n), std::vector<std::uint32_t>(a.cell, a.cell + n));
    EXPECT_EQ(std::vector<std::uint32_t>(b.column, b.column + n), std::vector<std::uint32_t>(a.column, a.column + n));
  }
}

TEST(CellGrid, SharedBinIsTheOneThreadBin) {
  const double lo2[2] = {0, 0}, hi2[2] = {30, 12};
  const double lo3[3] = {-5, -5, 0}, hi3[3] = {5, 5, 8};
  for (int threads : {2, 3, 4}) {
    expect_shared_bin_is_one_thread_bin<2>(lo2, hi2, {false, false}, 1.3, threads);
    expect_shared_bin_is_one_thread_bin<2>(lo2, hi2, {true, false}, 1.3, threads);
    expect_shared_bin_is_one_thread_bin<3>(lo3, hi3, {true, true, false}, 1.1, threads);
    expect_shared_bin_is_one_thread_bin<3>(lo3, hi3, {true, true, true}, 1.9, threads);
  }
}

}  // namespace
}  // namespace granseg
