// The observers on hand-made states, against numbers worked out by hand: centres of
// mass and kinetic energy, concentration profiles of a known distribution (also per
// annulus area in a cylinder), the flow profile of a uniform shear, and the ensemble
// mean (and standard error) of hand-written run outputs.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>
#include <variant>
#include <vector>

#include "app/commands.hpp"
#include "io/atomic_file.hpp"
#include "io/csv_reader.hpp"
#include "core/errors.hpp"
#include "measure/flow_observer.hpp"
#include "measure/outlet_observer.hpp"
#include "measure/profile_observer.hpp"
#include "measure/species_summary.hpp"
#include "support/test_support.hpp"

using namespace granseg;
using namespace granseg::testing;

TEST(Observers, CentresOfMassAndKineticEnergy2D) {
  State<2> s;
  s.add(Species::large, 1.2, Vec2{{10.0, 1.0}}, 1.0);
  s.add(Species::large, 1.2, Vec2{{20.0, 3.0}}, 1.0);
  s.add(Species::small, 1.0, Vec2{{40.0, 2.0}}, 1.0);
  s.add(Species::small, 1.0, Vec2{{50.0, 4.0}}, 1.0);
  s.vel[2] = Vec2{{3.0, 4.0}};  // |v| = 5
  s.spin[3] = 2.0;
  const SpeciesSummary m = summarise(s);
  EXPECT_EQ(m.large, 2u);
  EXPECT_EQ(m.small, 2u);
  EXPECT_DOUBLE_EQ(m.com_large_x, 15.0);
  EXPECT_DOUBLE_EQ(m.com_large_z, 2.0);
  EXPECT_DOUBLE_EQ(m.com_small_x, 45.0);
  EXPECT_DOUBLE_EQ(m.com_small_z, 3.0);
  // Unit discs of density 1: m = 1, I = m d^2 / 8 = 1/8. KE = (1/2 * 25 + 1/2 * 4 / 8) / 4 grains.
  EXPECT_DOUBLE_EQ(m.kinetic_energy, (12.5 + 0.25) / 4.0);
}

TEST(Observers, RadialCentreOfMassInACylinder) {
  State<3> s;
  s.add(Species::large, 1.5, Vec3{{3.0, 4.0, 1.0}}, 1.0);     // r = 5
  s.add(Species::large, 1.5, Vec3{{-6.0, 8.0, 1.0}}, 1.0);    // r = 10
  s.add(Species::small, 1.0, Vec3{{0.0, -2.0, 1.0}}, 1.0);    // r = 2
  const SpeciesSummary m = summarise(s);
  EXPECT_DOUBLE_EQ(m.com_large_r, 7.5);
  EXPECT_DOUBLE_EQ(m.com_small_r, 2.0);
  EXPECT_DOUBLE_EQ(m.com_large_x, -1.5);
}

// The rows an observer writes for the interval ending at `frame`, as numbers.
template <int D>
std::vector<std::vector<double>> numbers_of(Observer<D>& o, const Frame<D>& frame) {
  std::vector<Row> rows;
  o.write(frame, rows);
  std::vector<std::vector<double>> out;
  for (const Row& r : rows) {
    out.emplace_back();
    for (const Cell& c : r) out.back().push_back(std::get<double>(c));
  }
  return out;
}

// A uniform spread of small grains (one per unit length) and large grains only in the
// left quarter: the profile is 1 per unit length for small everywhere, and 2 per unit
// length for large in the first bin, 0 elsewhere, whatever the number of samples.
TEST(Observers, ProfileOfAKnownDistribution) {
  State<2> s;
  for (int k = 0; k < 40; ++k) s.add(Species::small, 1.0, Vec2{{k + 0.5, 2.0}}, 1.0);
  for (int k = 0; k < 20; ++k) s.add(Species::large, 1.2, Vec2{{0.25 + 0.5 * k, 4.0}}, 1.0);
  ProfileObserver<2> p(Schedule{50, 500, false}, ProfileBins{4, 0.0, 40.0, 1.0, false});
  EXPECT_EQ(p.columns(), (std::vector<std::string>{"cycle", "x", "large", "small"}));
  const Frame<2> f{s, 500, 1.0};
  for (int n = 0; n < 3; ++n) p.sample(f);
  const auto rows = numbers_of(p, f);
  ASSERT_EQ(rows.size(), 4u);
  for (std::size_t b = 0; b < 4; ++b) {
    EXPECT_DOUBLE_EQ(rows[b][0], 1.0);
    EXPECT_DOUBLE_EQ(rows[b][1], 5.0 + 10.0 * static_cast<double>(b));
    EXPECT_DOUBLE_EQ(rows[b][2], b == 0 ? 2.0 : 0.0) << b;
    EXPECT_DOUBLE_EQ(rows[b][3], 1.0) << b;
  }
  // Writing starts the next interval: one sample of half the grains halves nothing.
  p.sample(f);
  EXPECT_DOUBLE_EQ(numbers_of(p, f)[1][3], 1.0);
}

// In a cylinder the bins are annuli and the profile is per unit area: grains spread
// uniformly over the disc (one per unit area, on a fine grid) give 1 in every annulus.
TEST(Observers, RadialProfileIsPerAnnulusArea) {
  State<3> s;
  const double R = 10, h = 0.1;
  for (double x = -R + h / 2; x < R; x += h)
    for (double y = -R + h / 2; y < R; y += h)
      if (x * x + y * y < R * R) s.add(Species::small, 1.0, Vec3{{x, y, 1.0}}, 1.0);
  const ProfileBins bins{5, 0.0, R, 1.0, true};
  EXPECT_DOUBLE_EQ(bins.measure(4), std::numbers::pi * (100.0 - 64.0));
  ProfileObserver<3> p(Schedule{50, 500, false}, bins);
  EXPECT_EQ(p.columns()[1], "r");
  const Frame<3> f{s, 500, 1.0};
  p.sample(f);
  const auto rows = numbers_of(p, f);
  for (std::size_t b = 0; b < 5; ++b) EXPECT_NEAR(rows[b][3] * h * h, 1.0, 0.01) << "annulus " << b;
}

// A uniform shear vx = 0.3 (z - 2): the mean velocity of each height bin is the shear
// at the mean height of the grains in it.
TEST(Observers, FlowProfileOfAUniformShear) {
  State<2> s;
  for (int k = 0; k < 200; ++k) {
    const double z = 0.05 + 0.1 * k;  // ten grains per unit height, z in (0, 20)
    s.add(Species::small, 1.0, Vec2{{5.0 + (k % 7), z}}, 1.0);
    s.vel.back() = Vec2{{0.3 * (z - 2.0), 0.0}};
  }
  FlowObserver<2> flow(Schedule{50, 500, false}, FlowBins{0.0, 1.0, 25, false});
  const Frame<2> f{s, 500, 1.0};
  flow.sample(f);
  flow.sample(f);
  const auto rows = numbers_of(flow, f);
  ASSERT_EQ(rows.size(), 20u);  // the empty bins above z = 20 are not written
  for (std::size_t b = 0; b < 20; ++b) {
    EXPECT_DOUBLE_EQ(rows[b][1], static_cast<double>(b) + 0.5);
    EXPECT_NEAR(rows[b][2], 0.3 * (static_cast<double>(b) + 0.5 - 2.0), 1e-12) << "bin " << b;
  }
}

// An observer's saved sums restore into a fresh one, which then writes the same rows; a
// block made for other bins is refused.
TEST(Observers, SavedSumsRestoreExactly) {
  State<2> s;
  for (int k = 0; k < 30; ++k) s.add(k % 3 ? Species::small : Species::large, 1.0, Vec2{{k + 0.3, 1.0 + 0.1 * k}}, 1.0);
  for (int k = 0; k < 30; ++k) s.vel[static_cast<std::size_t>(k)] = Vec2{{0.01 * k, 0.0}};
  const Frame<2> f{s, 500, 1.0};
  ProfileObserver<2> a(Schedule{50, 500, false}, ProfileBins{6, 0.0, 30.0, 1.0, false});
  FlowObserver<2> fa(Schedule{50, 500, false}, FlowBins{0.0, 0.5, 12, false});
  a.sample(f);
  fa.sample(f);
  ProfileObserver<2> b(Schedule{50, 500, false}, ProfileBins{6, 0.0, 30.0, 1.0, false});
  FlowObserver<2> fb(Schedule{50, 500, false}, FlowBins{0.0, 0.5, 12, false});
  b.restore(a.save());
  fb.restore(fa.save());
  EXPECT_EQ(numbers_of(a, f), numbers_of(b, f));
  EXPECT_EQ(numbers_of(fa, f), numbers_of(fb, f));
  ProfileObserver<2> other(Schedule{50, 500, false}, ProfileBins{7, 0.0, 30.0, 1.0, false});
  EXPECT_THROW(other.restore(a.save()), InputError);
}

// The outlets observer counts each exit once, by outlet and species, per interval.
TEST(Observers, OutletsCountExitsPerInterval) {
  State<2> s;
  OutletObserver<2> o(Schedule{0, 5, true}, 2);
  const std::vector<GrainExit> exits{{0, Species::large, 7}, {1, Species::small, 8}, {0, Species::large, 9}};
  o.on_step(Frame<2>{s, 3, 0.0, 0.0, exits});
  const auto rows = numbers_of(o, Frame<2>{s, 5, 0.01});
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0], (std::vector<double>{0.01, 0, 0, 2}));
  EXPECT_EQ(rows[1], (std::vector<double>{0.01, 1, 1, 0}));
  EXPECT_EQ(numbers_of(o, Frame<2>{s, 10, 0.02})[0][3], 0.0);  // a new interval
}

// The ensemble mean is the mean of the runs, row by row, with the standard error of the
// mean; the key columns are copied, not averaged.
TEST(Observers, EnsembleMeanIsTheMeanOfTheRuns) {
  TempDir tmp("granseg-observers");
  const std::vector<std::string> series = {
      "cycle,time,com_large_x,com_small_x\n0,0,40,50\n10,25,30,52\n",
      "cycle,time,com_large_x,com_small_x\n0,0,44,50\n10,25,34,56\n",
      "cycle,time,com_large_x,com_small_x\n0,0,42,50\n10,25,35,54\n"};
  std::vector<fs::path> runs;
  for (std::size_t k = 0; k < series.size(); ++k) {
    runs.push_back(tmp / ("run-0" + std::to_string(k + 1)));
    fs::create_directories(runs.back());
    write_file_atomic(runs.back() / "series.csv", series[k]);
    write_file_atomic(runs.back() / "profiles.csv", "cycle,x,large,small\n10,5," + std::to_string(k) + ",1\n");
  }
  average_runs(runs, tmp / "mean");
  const NumericTable m = read_numeric_csv(tmp / "mean" / "series.csv");
  ASSERT_EQ(m.rows.size(), 2u);
  const int lx = m.column("com_large_x"), lse = m.column("com_large_x_se"), sx = m.column("com_small_x");
  ASSERT_GE(lx, 0);
  ASSERT_GE(lse, 0);
  const auto& r1 = m.rows[1];
  EXPECT_DOUBLE_EQ(r1[0], 10);
  EXPECT_DOUBLE_EQ(r1[1], 25);
  EXPECT_DOUBLE_EQ(r1[static_cast<std::size_t>(lx)], 33.0);
  EXPECT_DOUBLE_EQ(r1[static_cast<std::size_t>(sx)], 54.0);
  // Sample standard deviation of 30, 34, 35 is sqrt(7); the standard error sqrt(7 / 3).
  EXPECT_NEAR(r1[static_cast<std::size_t>(lse)], std::sqrt(7.0 / 3.0), 1e-12);
  EXPECT_DOUBLE_EQ(m.rows[0][static_cast<std::size_t>(lse)], std::sqrt(4.0 / 3.0));
  EXPECT_DOUBLE_EQ(m.rows[1][static_cast<std::size_t>(m.column("runs"))], 3.0);
  const NumericTable p = read_numeric_csv(tmp / "mean" / "profiles.csv");
  ASSERT_EQ(p.rows.size(), 1u);
  EXPECT_DOUBLE_EQ(p.rows[0][static_cast<std::size_t>(p.column("large"))], 1.0);  // (0 + 1 + 2) / 3
}
