// The list build's candidate test: the vector version (where the build has AVX-512 or AVX2)
// must pick exactly the slots the one-at-a-time version picks, and both exactly the
// partners a direct test with the container's minimum image finds.
#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "engine/candidate_test.hpp"
#include "geometry/container.hpp"
#include "support/kernel_box.hpp"

namespace granseg {
namespace {

template <int D>
void expect_same_partners(bool periodic_x) {
  const Container<D> box = testing::kernel_test_box<D>(periodic_x);
  std::mt19937 rng(11);
  auto uniform = [&](double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); };
  SlotColumns<D> slots;
  const std::uint32_t n = 203;  // not a multiple of 8: runs end mid-vector
  slots.resize(n);
  for (std::uint32_t k = 0; k < n; ++k) {
    for (int a = 0; a < D; ++a) slots.r[a][k] = uniform(box.lo[a], box.hi[a]);
    slots.d[k] = uniform(0.8, 1.6);
    slots.index[k] = static_cast<std::uint32_t>(rng() % 400);
  }
  CandidateQuery<D> q;
  q.half_cf = 0.5 * 1.12;
  q.skin = 0.3;
  q.box = &box;
  int kept_total = 0;
  for (int trial = 0; trial < 300; ++trial) {
    for (int a = 0; a < D; ++a) q.r[a] = uniform(box.lo[a], box.hi[a]);
    q.d = uniform(0.8, 1.6);
    q.i = static_cast<std::uint32_t>(rng() % 400);
    const auto k0 = static_cast<std::uint32_t>(rng() % n);
    const auto k1 = std::min<std::uint32_t>(n, k0 + static_cast<std::uint32_t>(rng() % 40));
    std::vector<std::uint32_t> expected;
    for (std::uint32_t k = k0; k < k1; ++k) {
      Vec<D> rk;
      for (int a = 0; a < D; ++a) rk[a] = slots.r[a][k];
      const double reach = q.half_cf * (q.d + slots.d[k]) + q.skin;
      if (slots.index[k] > q.i && norm2(box.separation(q.r, rk)) < reach * reach) expected.push_back(slots.index[k]);
    }
    std::vector<std::uint32_t> scalar(k1 - k0 + kCandidateSlack), vector(k1 - k0 + kCandidateSlack);
    scalar.resize(candidates_scalar(slots, k0, k1, q, scalar.data()));
    vector.resize(candidates(slots, k0, k1, q, vector.data()));
    EXPECT_EQ(scalar, expected) << "trial " << trial;
    EXPECT_EQ(vector, expected) << "trial " << trial;
    kept_total += static_cast<int>(expected.size());
  }
  EXPECT_GT(kept_total, 50);   // the test saw partners, not only empty runs
}

TEST(CandidateTest, TwoDimensionsWalls) { expect_same_partners<2>(false); }
TEST(CandidateTest, TwoDimensionsPeriodic) { expect_same_partners<2>(true); }
TEST(CandidateTest, ThreeDimensionsWalls) { expect_same_partners<3>(false); }
TEST(CandidateTest, ThreeDimensionsPeriodic) { expect_same_partners<3>(true); }

}  // namespace
}  // namespace granseg
