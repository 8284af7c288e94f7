// The cell grid's neighbour runs: merged runs of consecutive cells must cover exactly
// the neighbour cells, each once, their slots must hold exactly those cells' points, and
// their tops must be their largest points.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <vector>

#include "engine/cell_grid.hpp"

namespace granseg {
namespace {

template <int K>
void expect_runs_match_table(const double (&lo)[K], const double (&hi)[K], const bool (&per)[K], double cell) {
  CellGrid<K> grid;
  grid.configure(lo, hi, per, cell);
  std::mt19937 rng(7);
  std::vector<Vec<K>> pts(500);
  for (auto& p : pts)
    for (int a = 0; a < K; ++a) p[a] = std::uniform_real_distribution<double>(lo[a], hi[a])(rng);
  grid.bin(pts.size(), [&](std::size_t i) { return pts[i]; });
  const auto v = grid.view();
  for (std::uint32_t c = 0; c < grid.cells(); ++c) {
    std::vector<std::uint32_t> from_table(grid.neighbours_begin(c), grid.neighbours_end(c));
    std::vector<std::uint32_t> from_runs;
    for (auto* r = v.runs_begin(c); r != v.runs_end(c); ++r) {
      ASSERT_LE(r->first, r->last);
      for (std::uint32_t x = r->first; x <= r->last; ++x) from_runs.push_back(x);
    }
    ASSERT_EQ(from_runs, from_table) << "cell " << c;
    std::vector<std::uint32_t> pts_table, pts_runs;
    for (auto cn : from_table) pts_table.insert(pts_table.end(), grid.begin(cn), grid.end(cn));
    for (auto* r = v.runs_begin(c); r != v.runs_end(c); ++r)
      for (std::uint32_t k = v.slot_begin(*r); k < v.slot_end(*r); ++k) pts_runs.push_back(grid.items()[k]);
    std::sort(pts_table.begin(), pts_table.end());
    std::sort(pts_runs.begin(), pts_runs.end());
    ASSERT_EQ(pts_runs, pts_table) << "cell " << c;
    // A run's top is its largest point (0 when empty): the list scan skips the runs whose
    // top is not above the grain.
    for (auto* r = v.runs_begin(c); r != v.runs_end(c); ++r) {
      std::uint32_t largest = 0;
      for (std::uint32_t k = v.slot_begin(*r); k < v.slot_end(*r); ++k) largest = std::max(largest, grid.items()[k]);
      ASSERT_EQ(v.top_of(*r), largest) << "cell " << c;
    }
  }
  // Binned again (fewer points, some cells emptied): no top is left from the first bin.
  grid.bin(pts.size() / 5, [&](std::size_t i) { return pts[i]; });
  const auto w = grid.view();
  for (std::uint32_t c = 0; c < grid.cells(); ++c)
    for (auto* r = w.runs_begin(c); r != w.runs_end(c); ++r) {
      std::uint32_t largest = 0;
      for (std::uint32_t k = w.slot_begin(*r); k < w.slot_end(*r); ++k) largest = std::max(largest, grid.items()[k]);
      ASSERT_EQ(w.top_of(*r), largest) << "rebinned, cell " << c;
    }
}

TEST(CellGrid, RunsCoverTheNeighbourCells2D) {
  const double lo[2] = {0, 0}, hi[2] = {10, 6};
  expect_runs_match_table<2>(lo, hi, {false, false}, 1.3);
  expect_runs_match_table<2>(lo, hi, {true, false}, 1.3);
  expect_runs_match_table<2>(lo, hi, {true, false}, 4.0);  // two cells across: no repeats
}

TEST(CellGrid, RunsCoverTheNeighbourCells3D) {
  const double lo[3] = {-5, -5, 0}, hi[3] = {5, 5, 4};
  expect_runs_match_table<3>(lo, hi, {false, false, false}, 1.1);
  expect_runs_match_table<3>(lo, hi, {false, true, false}, 1.1);
  expect_runs_match_table<3>(lo, hi, {true, true, true}, 1.9);  // wraps along the last axis too
}

}  // namespace
}  // namespace granseg
