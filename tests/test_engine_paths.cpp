// The optimised engine against its oracles: the optimised force path against the O(N^2)
// reference, trajectories that do not depend on the skin or on how steps are grouped,
// the vector drift against the grain-by-grain one, thread-count independence, and long
// rows and crowded grains.
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <numbers>
#include <string>
#include <random>
#include <vector>

#include "engine/engine.hpp"
#include "engine/state.hpp"
#include "geometry/base_profile.hpp"
#include "geometry/container.hpp"
#include "core/errors.hpp"
#include "model/normal_laws.hpp"
#include "scenario/config_parse.hpp"
#include "scenario/run_plan.hpp"
#include "scenario/scenario.hpp"
#include "support/engine_support.hpp"
namespace granseg {
namespace {

using namespace granseg::testing;

// ---------------------------------------------------------------------------
// The optimised force path (cell grid + Verlet lists, parallel) and the O(N^2)
// reference loop compute the same sums in the same order (lists are sorted by partner
// index; pairs out of range add nothing), so their forces and torques agree to the
// last bit. Checked on states reached after a few hundred steps of real dynamics.

// torques: whether the configuration makes torques (no transverse force: none).
template <int D>
void expect_paths_agree(const Config& cfg, int steps, const char* label, bool torques = true) {
  EngineParams<D> p = make_engine_params<D>(cfg, make_run_plan(cfg));
  State<D> s = make_initial_state<D>(cfg, make_run_plan(cfg), p);
  s.step = 0;  // vibrate from the start
  s.time = 0.0;
  Engine<D> e(p, s);
  {
    OneThread one;  // fast on a small system; the comparison below runs on all threads
    e.advance(steps);
  }
  e.compute_forces();
  const auto f_opt = e.state().force;
  const auto t_opt = e.state().torque;
  e.compute_forces_reference();
  const auto& f_ref = e.state().force;
  const auto& t_ref = e.state().torque;
  ASSERT_EQ(f_opt.size(), f_ref.size());
  std::size_t bit_diff = 0, touching = 0, spinning = 0;
  const double eps = 1e-12;
  for (std::size_t i = 0; i < f_ref.size(); ++i) {
    const double scale = 1.0 + norm(f_ref[i]);
    for (int k = 0; k < D; ++k) ASSERT_NEAR(f_opt[i][k], f_ref[i][k], eps * scale) << label << " grain " << i;
    if (!same_bits(f_opt[i], f_ref[i])) ++bit_diff;
    const Vec<D> grav = unit_z<D>() * (-p.g * e.state().mass(i));
    if (norm(f_ref[i] - grav) > 1e-9) ++touching;
    if constexpr (D == 2) {
      ASSERT_NEAR(t_opt[i], t_ref[i], eps * (1.0 + std::abs(t_ref[i]))) << label << " grain " << i;
      if (!same_bits(t_opt[i], t_ref[i])) ++bit_diff;
      if (t_ref[i] != 0.0) ++spinning;
    } else {
      for (int k = 0; k < 3; ++k)
        ASSERT_NEAR(t_opt[i][k], t_ref[i][k], eps * (1.0 + norm(t_ref[i]))) << label << " grain " << i;
      if (!same_bits(t_opt[i], t_ref[i])) ++bit_diff;
      if (norm2(t_ref[i]) != 0.0) ++spinning;
    }
  }
  std::printf("[measured] paths %s: %zu grains, %zu in contact, %zu with torque, %zu bitwise "
              "differences\n", label, f_ref.size(), touching, spinning, bit_diff);
  EXPECT_EQ(bit_diff, 0u) << label;
  // The configuration is a real test: most grains touch something, many have torque.
  EXPECT_GT(touching, f_ref.size() / 2) << label;
  if (torques) EXPECT_GT(spinning, f_ref.size() / 4) << label;
  else EXPECT_EQ(spinning, 0u) << label;
}

Config small_config(int dim) {
  Config c = default_config();
  c.system.dimension = dim;
  c.system.width = dim == 2 ? 30.0 : 12.0;
  c.system.depth = 6.0;
  c.system.height = 40.0;
  c.base.teeth = dim == 2 ? 4 : 2;
  c.grains.layers = dim == 2 ? 6.0 : 3.0;
  c.run.settle_cycles = 1.0;
  return c;
}

TEST(PhysicsPaths, OptimisedEqualsReference2DWalls) {
  expect_paths_agree<2>(small_config(2), 400, "2D walls");
}
TEST(PhysicsPaths, OptimisedEqualsReference2DPeriodic) {
  Config c = small_config(2);
  c.system.sides = Sides::periodic;
  expect_paths_agree<2>(c, 400, "2D periodic");
}
TEST(PhysicsPaths, OptimisedEqualsReference3DBox) {
  expect_paths_agree<3>(small_config(3), 300, "3D box");
}
TEST(PhysicsPaths, OptimisedEqualsReference3DCylinder) {
  Config c = small_config(3);
  c.system.geometry = Geometry::cylinder;
  c.system.width = 14.0;
  const EngineParams<3> p = make_engine_params<3>(c, make_run_plan(c));
  ASSERT_EQ(p.mapping, BaseMapping::radial);
  ASSERT_TRUE(p.container.cylinder);
  expect_paths_agree<3>(c, 300, "3D cylinder");
}
// The paper's 3D case: no transverse force, so the force loop takes its normal-only
// path (no pair torques stored); the reference computes the full contact anyway.
TEST(PhysicsPaths, OptimisedEqualsReference3DCylinderNormalOnly) {
  Config c = small_config(3);
  c.system.geometry = Geometry::cylinder;
  c.system.width = 14.0;
  c.contact.transverse = false;
  expect_paths_agree<3>(c, 300, "3D cylinder, normal force only", false);
}

// run_with_skin: the positions and list-rebuild counts after `steps` steps from step
// `start`, with the given skin and spatial sorting off.
template <int D>
std::pair<std::vector<Vec<D>>, StepTimings> run_with_skin(const Config& c, double skin, std::int64_t start,
                                                          std::int64_t steps) {
  EngineParams<D> p = make_engine_params<D>(c, make_run_plan(c));
  p.skin = skin;
  p.sort_every = 0;
  State<D> s = make_initial_state<D>(c, make_run_plan(c), p);
  s.step = start;
  s.time = static_cast<double>(s.step) * p.dt;
  Engine<D> e(p, s);
  e.advance(steps);
  return {e.state().pos, e.timings()};
}

// The Verlet lists are complete: with a much larger skin the lists hold many more
// (out-of-range) pairs and are rebuilt at other steps, but the in-range pairs and
// their order are the same, so whole trajectories are bitwise identical. (Spatial
// sorting is off: its cell order depends on the cell size, hence on the skin.)
TEST(PhysicsPaths, TrajectoryIndependentOfSkin) {
  OneThread one;
  Config c = small_config(2);
  c.system.sides = Sides::periodic;
  const auto [a, ta] = run_with_skin<2>(c, 0.3, -200, 1200);
  const auto [b, tb] = run_with_skin<2>(c, 1.5, -200, 1200);
  EXPECT_NE(ta.grain_rebuilds, tb.grain_rebuilds);
  // The fast grains' check kept lists the drift bound would have rebuilt (and, by the
  // comparison below, they held every pair in range).
  std::printf("[measured] 2D skin 0.3: %lld rebuilds, %lld avoided\n", static_cast<long long>(ta.grain_rebuilds),
              static_cast<long long>(ta.grain_rebuilds_avoided));
  EXPECT_GT(ta.grain_rebuilds_avoided, 0);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) ASSERT_TRUE(same_bits(a[i], b[i])) << "grain " << i;
}

// The same for spheres on tori (the radial base map) in a cylinder: the base lists use
// each grain's own slack, which must never let a ring contact go missing.
TEST(PhysicsPaths, CylinderTrajectoryIndependentOfSkin) {
  OneThread one;
  Config c = small_config(3);
  c.system.geometry = Geometry::cylinder;
  c.system.width = 14.0;
  const auto [a, ta] = run_with_skin<3>(c, 0.3, -100, 700);
  const auto [b, tb] = run_with_skin<3>(c, 1.2, -100, 700);
  EXPECT_NE(ta.base_rebuilds, tb.base_rebuilds);
  std::printf("[measured] cylinder skin 0.3: %lld rebuilds, %lld avoided\n",
              static_cast<long long>(ta.grain_rebuilds), static_cast<long long>(ta.grain_rebuilds_avoided));
  EXPECT_GT(ta.grain_rebuilds_avoided, 0);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) ASSERT_TRUE(same_bits(a[i], b[i])) << "grain " << i;
}

// advance(k) starts each next step inside the last one's force sweep (the opening kick
// and drift of a grain as soon as its force is complete); that must be exactly k calls
// of step(), whose states are whole steps, on more than one thread (so that pairs cross
// the sweep's blocks) and through the settling, the spatial sort and the rebuilds.
template <class T>
bool same_array_bits(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0;
}

// Two states with the same bits in every per-grain array the step writes.
template <int D>
void expect_same_state_bits(const State<D>& a, const State<D>& b, const char* what) {
  EXPECT_TRUE(same_array_bits(a.id, b.id)) << what;
  EXPECT_TRUE(same_array_bits(a.pos, b.pos)) << what;
  EXPECT_TRUE(same_array_bits(a.vel, b.vel)) << what;
  EXPECT_TRUE(same_array_bits(a.spin, b.spin)) << what;
  EXPECT_TRUE(same_array_bits(a.force, b.force)) << what;
  EXPECT_TRUE(same_array_bits(a.torque, b.torque)) << what;
}

template <int D>
void expect_advance_equals_steps(const Config& c, std::int64_t steps, const char* what) {
  const int saved = omp_get_max_threads();
  omp_set_num_threads(2);
  EngineParams<D> p = make_engine_params<D>(c, make_run_plan(c));
  p.sort_every = 300;  // a few spatial sorts in the stretch
  Engine<D> fused(p, make_initial_state<D>(c, make_run_plan(c), p));
  Engine<D> single(p, make_initial_state<D>(c, make_run_plan(c), p));
  fused.advance(steps);
  for (std::int64_t k = 0; k < steps; ++k) single.step();
  omp_set_num_threads(saved);
  const auto& a = fused.state();
  const auto& b = single.state();
  EXPECT_EQ(a.step, b.step) << what;
  EXPECT_GT(fused.timings().grain_rebuilds, 2) << what;
  expect_same_state_bits(a, b, what);
}

TEST(PhysicsPaths, AdvanceEqualsSteppingOneByOne) {
  const Config walls = small_config(2);
  expect_advance_equals_steps<2>(walls, 1200, "2D walls");
  Config periodic = small_config(2);
  periodic.system.sides = Sides::periodic;
  expect_advance_equals_steps<2>(periodic, 1200, "2D periodic");
  Config cyl = small_config(3);
  cyl.system.geometry = Geometry::cylinder;
  cyl.system.width = 14.0;
  expect_advance_equals_steps<3>(cyl, 700, "3D cylinder");
}

// In 2D the kick and drift run as one vector loop (walls and wraps as selects); with an
// opening in the container they run grain by grain through Container::enforce. An
// opening no grain can reach (a floor outlet left of the box) changes nothing else, so
// both must give the same bits, through wall reflections and periodic wraps.
void expect_vector_drift_equals_grain_by_grain(const Config& c, bool periodic, const char* what) {
  const int saved = omp_get_max_threads();
  omp_set_num_threads(2);
  EngineParams<2> p = make_engine_params<2>(c, make_run_plan(c));
  EngineParams<2> q = p;
  q.container.openings.push_back({2, q.container.lo[0] - 10.0, q.container.lo[0] - 5.0});
  Engine<2> vector(p, make_initial_state<2>(c, make_run_plan(c), p));
  Engine<2> by_grain(q, make_initial_state<2>(c, make_run_plan(c), q));
  const double L = p.container.length(0);
  int wraps = 0, mirrored = 0;
  std::vector<double> x_before(vector.state().size());
  for (int stretch = 0; stretch < 60; ++stretch) {
    const auto& s = vector.state();
    for (std::size_t i = 0; i < s.size(); ++i) x_before[s.id[i]] = s.pos[i][0];
    vector.advance(20);
    by_grain.advance(20);
    for (std::size_t i = 0; i < s.size(); ++i) {
      const double x = s.pos[i][0];
      if (std::abs(x - x_before[s.id[i]]) > 0.5 * L) ++wraps;
      // A centre this close to a wall has crossed it or nearly (grains move ~0.01 a step).
      if (x - p.container.lo[0] < 0.05 || p.container.hi[0] - x < 0.05) ++mirrored;
    }
  }
  omp_set_num_threads(saved);
  if (periodic) EXPECT_GT(wraps, 0) << what << ": no grain wrapped, the test shows nothing";
  else EXPECT_GT(mirrored, 0) << what << ": no grain reached a wall, the test shows nothing";
  expect_same_state_bits(vector.state(), by_grain.state(), what);
}

TEST(PhysicsPaths, VectorDriftEqualsGrainByGrain) {
  expect_vector_drift_equals_grain_by_grain(small_config(2), false, "2D walls");
  Config periodic = small_config(2);
  periodic.system.sides = Sides::periodic;
  expect_vector_drift_equals_grain_by_grain(periodic, true, "2D periodic");
}

// ---------------------------------------------------------------------------
// Thread-count independence: each grain's force is summed by one thread in a fixed
// order and the random numbers are counter-based, so 1, 2 and 4 threads give bitwise
// identical trajectories; the same seed twice is identical, another seed differs.

std::vector<Vec2> run_default_2d(std::uint64_t seed, int threads, int steps, std::int64_t* team_steps = nullptr) {
  Config c = default_config();
  c.system.width = 30.0;
  c.base.teeth = 4;
  c.run.cycles = 2.0;
  c.run.settle_cycles = 1.0;  // 500 settling steps, then vibration (and a spatial sort at 0)
  c.run.seed = seed;
  const int saved = omp_get_max_threads();
  omp_set_num_threads(threads);
  EngineParams<2> p = make_engine_params<2>(c, make_run_plan(c));
  Engine<2> e(p, make_initial_state<2>(c, make_run_plan(c), p));
  e.advance(steps);
  omp_set_num_threads(saved);
  if (team_steps) *team_steps = e.timings().team_steps;
  // By grain id: the arrays are permuted by the spatial sort.
  std::vector<Vec2> out(e.state().size());
  for (std::size_t i = 0; i < out.size(); ++i) out[e.state().id[i]] = e.state().pos[i];
  return out;
}

TEST(PhysicsDeterminism, ThreadCountAndSeed) {
  const int steps = 2000;
  const auto t0 = std::chrono::steady_clock::now();
  const auto one = run_default_2d(1, 1, steps);
  const auto t1 = std::chrono::steady_clock::now();
  const auto two = run_default_2d(1, 2, steps);
  const auto t2 = std::chrono::steady_clock::now();
  const auto four = run_default_2d(1, 4, steps);
  const auto t3 = std::chrono::steady_clock::now();
  const auto again = run_default_2d(1, 1, steps);
  auto secs = [](auto a, auto b) { return std::chrono::duration<double>(b - a).count(); };
  std::printf("[measured] determinism: %zu grains, %d steps: %.2f s (1 thread), %.2f s (2), "
              "%.2f s (4)\n", one.size(), steps, secs(t0, t1), secs(t1, t2), secs(t2, t3));
  ASSERT_EQ(one.size(), two.size());
  ASSERT_EQ(one.size(), four.size());
  for (std::size_t i = 0; i < one.size(); ++i) {
    ASSERT_TRUE(same_bits(one[i], two[i])) << "1 vs 2 threads, grain " << i;
    ASSERT_TRUE(same_bits(one[i], four[i])) << "1 vs 4 threads, grain " << i;
    ASSERT_TRUE(same_bits(one[i], again[i])) << "same seed twice, grain " << i;
  }
  const auto other = run_default_2d(2, 1, steps);
  std::size_t differ = 0;
  for (std::size_t i = 0; i < std::min(one.size(), other.size()); ++i)
    if (!same_bits(one[i], other[i])) ++differ;
  EXPECT_GT(differ, one.size() / 2);
}

// The tests run with OMP_WAIT_POLICY=passive (tests/CMakeLists.txt), under which advance
// opens a region per parallel part; with active waiting and a processor per thread it runs
// all steps in one region (engine/team.hpp). That path gives the same bits too.
TEST(PhysicsDeterminism, OneRegionForAllStepsGivesTheSameBits) {
  if (omp_get_num_procs() < 2) GTEST_SKIP() << "one processor: no team of two threads";
  const char* was = std::getenv("OMP_WAIT_POLICY");
  const std::string saved = was ? was : "";
  setenv("OMP_WAIT_POLICY", "active", 1);  // read by the engine at each advance, not by OpenMP again
  std::int64_t team_steps = 0;
  const int steps = 1500;
  const auto two = run_default_2d(1, 2, steps, &team_steps);
  if (was) setenv("OMP_WAIT_POLICY", saved.c_str(), 1);
  else unsetenv("OMP_WAIT_POLICY");
  EXPECT_EQ(team_steps, steps);
  const auto one = run_default_2d(1, 1, steps, &team_steps);
  EXPECT_EQ(team_steps, 0);
  ASSERT_EQ(one.size(), two.size());
  for (std::size_t i = 0; i < one.size(); ++i) ASSERT_TRUE(same_bits(one[i], two[i])) << "grain " << i;
}

// ---------------------------------------------------------------------------
// Spheres of diameter `big` at the given centres (the first grains), then n unit spheres on
// a shell around each (a Fibonacci lattice), their centres `gap` beyond contact: each big
// sphere's row lists its shell.

State<3> shelled_spheres(const std::vector<Vec3>& centres, double big, int n, double gap) {
  State<3> s;
  for (const Vec3& c : centres) s.add(Species::large, big, c, 1.0);
  const double shell = 0.5 * (big + 1.0) + gap;
  const double golden = kPi * (3.0 - std::sqrt(5.0));
  for (const Vec3& c : centres)
    for (int k = 0; k < n; ++k) {
      const double z = 1.0 - 2.0 * (k + 0.5) / n, rho = std::sqrt(1.0 - z * z);
      s.add(Species::small, 1.0,
            c + Vec3{{shell * rho * std::cos(golden * k), shell * rho * std::sin(golden * k), shell * z}}, 1.0);
    }
  return s;
}

EngineParams<3> shell_params(double big) {
  EngineParams<3> p;
  p.g = 0.0;
  p.max_diameter = big;
  p.container = make_box<3>({-60.0, -60.0, -60.0}, {60.0, 60.0, 60.0},
                            {Boundary::walls, Boundary::walls, Boundary::walls});
  return p;
}

// Rows too long for 16 of them to fit the staging buffer (4096 contacts): 14 diameter-10
// spheres, rows 0 - 13, each touching 300 unit spheres, so 16 rows would stage about 4200
// contacts. The sweep stages 4096 / (300 + 24) = 12 rows at a time instead, and the forces
// are still the reference's, bit for bit (all grains moving and spinning, transverse force on).
// One thread: with more, the rows' tails in later blocks go through the crossing buffers.
TEST(PhysicsPaths, LongRowsStageFewerRowsAndAgree) {
  OneThread one;
  EngineParams<3> p = shell_params(10.0);
  p.law = LinearLaw{1000.0};
  p.damping = {5.0, 5.0, 0.5, true};
  std::vector<Vec3> centres;
  for (int k = 0; k < 14; ++k)
    centres.push_back(Vec3{{-21.0 + 14.0 * (k % 4), -14.0 + 14.0 * ((k / 4) % 3), -7.0 + 14.0 * (k / 12)}});
  State<3> s = shelled_spheres(centres, 10.0, 300, -0.05);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (std::size_t i = 0; i < s.size(); ++i) {
    s.vel[i] = Vec3{{u(rng), u(rng), u(rng)}};
    s.spin[i] = Vec3{{u(rng), u(rng), u(rng)}};
  }
  Engine<3> e(p, s);
  const auto f_opt = e.state().force;
  const auto t_opt = e.state().torque;
  e.compute_forces_reference();
  std::size_t touching = 0, differ = 0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (!same_bits(f_opt[i], e.state().force[i]) || !same_bits(t_opt[i], e.state().torque[i])) ++differ;
    if (norm2(e.state().force[i]) > 0) ++touching;
  }
  EXPECT_EQ(differ, 0u);
  EXPECT_EQ(touching, s.size());
}

// A grain with more list partners than one force pass holds: a clear error, not a write
// past the staging buffers. 4500 unit spheres around a diameter-40 one, about 1.09 apart.
TEST(PhysicsFaults, TooManyNeighboursIsAClearError) {
  try {
    Engine<3> e(shell_params(40.0), shelled_spheres({Vec3{}}, 40.0, 4500, 0.05));
    FAIL() << "no error for a row of 4500 partners";
  } catch (const InstabilityError& err) {
    EXPECT_NE(std::string(err.what()).find("a grain has 4500 neighbours"), std::string::npos) << err.what();
  }
}

}  // namespace
}  // namespace granseg
