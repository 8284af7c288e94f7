// The force sweep's pair staging: the vector version (where the build has AVX2; 2D)
// must keep exactly the pairs, in the order, and write exactly the bits that the
// one-at-a-time version does; those must be the pairs a direct test with the container's
// minimum image keeps, with its separation, r^2, sigma, v_i - v_j and spins' half sum.
#include <gtest/gtest.h>

#include <cstring>
#include <random>
#include <vector>

#include "engine/pair_staging.hpp"
#include "geometry/container.hpp"
#include "support/kernel_box.hpp"

namespace granseg {
namespace {

constexpr std::size_t kStride = 301;  // room for the slots of a trial and the slack
constexpr StagingLayout kLayout{kStride, 0, 3, 6, 9, 10};  // room for 3D's columns

struct Staging {
  std::vector<std::uint32_t> i = std::vector<std::uint32_t>(kStride), j = std::vector<std::uint32_t>(kStride);
  std::vector<double> sc = std::vector<double>(11 * kStride);
  double at(int column, std::uint32_t k) const { return sc[static_cast<std::size_t>(column) * kStride + k]; }
};

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

template <int D, bool Periodic>
void expect_same_staging() {
  constexpr int kSpinParts = D == 2 ? 1 : 3;
  auto part = [](const Spin<D>& w, int a) {
    if constexpr (D == 2) return a == 0 ? w : 0.0;
    else return w[a];
  };
  const Container<D> box = testing::kernel_test_box<D>(Periodic);
  std::mt19937 rng(17);
  auto uniform = [&](double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); };
  const std::uint32_t grains = 120;
  std::vector<Vec<D>> pos(grains), vel(grains);
  std::vector<Spin<D>> spin(grains);
  std::vector<double> diam(grains);
  for (std::uint32_t k = 0; k < grains; ++k) {
    for (int a = 0; a < D; ++a) {
      pos[k][a] = uniform(box.lo[a], box.hi[a]);
      vel[k][a] = uniform(-1.0, 1.0);
    }
    if constexpr (D == 2) spin[k] = uniform(-2.0, 2.0);
    else for (int a = 0; a < 3; ++a) spin[k][a] = uniform(-2.0, 2.0);
    diam[k] = uniform(0.8, 2.4);
  }
  const double cf = 1.12;
  int kept_total = 0, crossing_total = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const auto slots = static_cast<std::uint32_t>(rng() % 40);  // tails of every length
    std::vector<std::uint32_t> owner(slots), nbr(slots);
    std::vector<std::uint32_t> expected_i, expected_j;
    for (std::uint32_t p = 0; p < slots; ++p) {
      const auto i = static_cast<std::uint32_t>(rng() % grains), j = static_cast<std::uint32_t>(rng() % grains);
      const bool crossing = rng() % 8 == 0;
      owner[p] = i | (crossing ? kSlotCrossing : 0u);
      nbr[p] = j;
      const double range = cf * 0.5 * (diam[i] + diam[j]);
      crossing_total += crossing;
      if (!crossing && norm2(box.separation(pos[i], pos[j])) < range * range) {
        expected_i.push_back(i);
        expected_j.push_back(j);
      }
    }
    Staging scalar, vector;
    const std::uint32_t m_scalar = stage_slots_scalar<kLayout, Periodic>(
        0, slots, owner.data(), nbr.data(), pos.data(), diam.data(), cf, box, scalar.i.data(), scalar.j.data(),
        scalar.sc.data());
    const std::uint32_t m = stage_slots<kLayout, Periodic>(0, slots, owner.data(), nbr.data(), pos.data(), diam.data(),
                                                           cf, box, vector.i.data(), vector.j.data(), vector.sc.data());
    stage_motion<kLayout, true>(m_scalar, scalar.i.data(), scalar.j.data(), vel.data(), spin.data(), diam.data(),
                                scalar.sc.data());
    ASSERT_EQ(m_scalar, expected_i.size()) << "trial " << trial;
    ASSERT_EQ(m, expected_i.size()) << "trial " << trial;
    kept_total += static_cast<int>(m);
    for (std::uint32_t k = 0; k < m; ++k) {
      EXPECT_EQ(scalar.i[k], expected_i[k]);
      EXPECT_EQ(scalar.j[k], expected_j[k]);
      EXPECT_EQ(vector.i[k], expected_i[k]);
      EXPECT_EQ(vector.j[k], expected_j[k]);
      const std::uint32_t i = expected_i[k], j = expected_j[k];
      const Vec<D> d = box.separation(pos[i], pos[j]), v = vel[i] - vel[j];
      for (int a = 0; a < D; ++a) {
        EXPECT_EQ(scalar.at(kLayout.d + a, k), d[a]);
        EXPECT_EQ(scalar.at(kLayout.v + a, k), v[a]);
      }
      EXPECT_EQ(scalar.at(kLayout.r2, k), norm2(d));
      EXPECT_EQ(scalar.at(kLayout.sigma, k), 0.5 * (diam[i] + diam[j]));
      const Spin<D> spin_half = (spin[i] * diam[i] + spin[j] * diam[j]) * 0.5;
      for (int a = 0; a < kSpinParts; ++a) EXPECT_EQ(scalar.at(kLayout.spin_half + a, k), part(spin_half, a));
      // The vector path: the same bits in every column it writes.
      std::vector<int> columns{kLayout.r2, kLayout.sigma};
      for (int a = 0; a < D; ++a) columns.push_back(kLayout.d + a);
      for (int c : columns) EXPECT_TRUE(same_bits(vector.at(c, k), scalar.at(c, k))) << "column " << c << " entry " << k;
    }
  }
  EXPECT_GT(kept_total, 150);  // the test saw kept pairs, not only empty runs
  EXPECT_GT(crossing_total, 50);
}

TEST(PairStaging, TwoDimensionsWalls) { expect_same_staging<2, false>(); }
TEST(PairStaging, TwoDimensionsPeriodic) { expect_same_staging<2, true>(); }
TEST(PairStaging, ThreeDimensionsWalls) { expect_same_staging<3, false>(); }
TEST(PairStaging, ThreeDimensionsPeriodic) { expect_same_staging<3, true>(); }

}  // namespace
}  // namespace granseg
