// The engine against analytic results (each test names the result it checks):
// restitution of a damped linear spring, energy conservation, sliding -> rolling,
// lift-off at Gamma = 1, settling drag, the base motion and the paper's sawtooth. Every
// engine is built directly from EngineParams and a State, as the scenario does.
// Measured numbers are printed as "[measured] ...".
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
// Head-on collision, linear law: the coefficient of restitution of a damped spring.
//
// The relative coordinate x = r_1 - r_2 of two discs of mass m (reduced mass
// m* = m/2) obeys m* x'' = k (sigma - x) - gamma_n x' while x < sigma (the engine does
// not clip the damped normal force at zero, so the contact lasts exactly half a damped
// period). With zeta = gamma_n / (2 sqrt(k m*)), the overlap is a damped oscillation
// that leaves at the speed e times the approach speed,
//   e = exp(-pi zeta / sqrt(1 - zeta^2)).
// k = 1e4, gamma_n = 10, m = 1: zeta = 0.0707107, e = 0.800354.

double measured_restitution(double dt, double k, double gamma_n) {
  EngineParams<2> p;
  p.law = LinearLaw{k};
  p.damping = {gamma_n, 0.0, 0.0, false};
  p.g = 0.0;
  p.dt = dt;
  p.max_diameter = 1.0;
  p.container = make_box<2>({0.0, 0.0}, {20.0, 10.0}, {Boundary::walls, Boundary::walls});
  State<2> s;
  // Gap 0.1 + dt/2 at closing speed 1: the contact starts mid-step for every dt.
  const double gap = 0.1 + 0.5 * dt;
  s.add(Species::small, 1.0, Vec2{{10.0 - 0.5 - 0.5 * gap, 5.0}}, 1.0);
  s.add(Species::small, 1.0, Vec2{{10.0 + 0.5 + 0.5 * gap, 5.0}}, 1.0);
  s.vel[0] = Vec2{{0.5, 0.0}};
  s.vel[1] = Vec2{{-0.5, 0.0}};
  Engine<2> e(p, s);
  const double v_before = e.state().vel[1][0] - e.state().vel[0][0];  // closing speed, 1
  const auto steps = static_cast<std::int64_t>(std::llround(0.4 / dt));
  e.advance(steps);
  const auto& st = e.state();
  // Apart again (no force), and the motion stayed on the x axis.
  EXPECT_GT(st.pos[1][0] - st.pos[0][0], 1.0);
  EXPECT_EQ(st.vel[0][1], 0.0);
  const double v_after = st.vel[1][0] - st.vel[0][0];
  // Momentum is conserved exactly up to rounding (equal and opposite forces).
  EXPECT_NEAR(st.vel[0][0] + st.vel[1][0], 0.0, 1e-12);
  return -v_after / v_before;
}

TEST(PhysicsCollision, LinearRestitutionMatchesDampedSpring) {
  OneThread one;
  const double k = 1e4, gamma_n = 10.0, mstar = 0.5;
  const double zeta = gamma_n / (2.0 * std::sqrt(k * mstar));
  const double e_exact = std::exp(-kPi * zeta / std::sqrt(1.0 - zeta * zeta));
  ASSERT_NEAR(e_exact, 0.800354, 1e-6);
  // Within 1% at dt = 1e-4 (about 220 steps per contact).
  const double e4 = measured_restitution(1e-4, k, gamma_n);
  std::printf("[measured] restitution dt=1e-4: e=%.6f analytic=%.6f rel.err=%.3e\n", e4, e_exact,
              std::abs(e4 - e_exact) / e_exact);
  EXPECT_NEAR(e4 / e_exact, 1.0, 0.01);
  // Convergence. The damping force switches on and off discontinuously at the contact's
  // start and end, so the O(dt) error has a part that depends on where in a step the
  // contact ends; at dt = 4e-4, 2e-4, 1e-4, 5e-5 that phase varies and the error is not
  // monotone (measured 4.3e-3, 7.1e-4, 9.5e-4, 2.3e-4). With dt a whole fraction of the
  // contact time pi / omega_d (and the start mid-step) both phases are fixed and
  // halving dt must shrink the error, three times, at first order.
  const double omega_d = std::sqrt(k / mstar) * std::sqrt(1.0 - zeta * zeta);
  const double t_contact = kPi / omega_d;
  double err[4], dts[4];
  for (int q = 0; q < 4; ++q) {
    dts[q] = t_contact / (56.0 * std::pow(2.0, q));  // ~4e-4, 2e-4, 1e-4, 5e-5
    const double e = measured_restitution(dts[q], k, gamma_n);
    err[q] = std::abs(e - e_exact) / e_exact;
    std::printf("[measured] restitution dt=%.4e (T_c/%d): e=%.6f analytic=%.6f rel.err=%.3e\n",
                dts[q], 56 << q, e, e_exact, err[q]);
  }
  EXPECT_LT(err[2], 0.01);
  for (int q = 0; q + 1 < 4; ++q) EXPECT_LT(err[q + 1], err[q]) << "dt " << dts[q + 1];
  EXPECT_GT(err[2] / err[3], 1.5);  // first order: about 2 per halving
}

// ---------------------------------------------------------------------------
// Energy conservation: WCA grains with no damping, friction, gravity or base conserve
//   E = sum m v^2 / 2 + sum_pairs U(r),  U = 4 eps [(s/r)^12 - (s/r)^6] + eps (r < rc)
// (U is the potential of the WCA force: -dU/dr = F, U(rc) = 0). Velocity Verlet keeps
// |E(t) - E(0)| / E(0) bounded, with no secular drift.
//
// Measured: in a periodic box the error is second order in dt (2.2e-5, 5.9e-6, 1.9e-6
// at dt = 0.002, 0.001, 0.0005 over 20 time units); with reflecting walls it is first
// order (3.4e-4, 1.7e-4, 2.8e-5, 1.4e-5 at dt = 0.002 ... 0.00025), in jumps: the
// mirror reflection moves a grain by up to 2 v dt in the middle of a step, which
// changes the potential energy when the grain is touching another one at the wall.
// So the walled tests use dt = 0.0005.

template <int D>
double total_energy(const State<D>& s, const Container<D>& box) {
  double e = 0;
  const double rc = WcaLaw::kCutoff;
  for (std::size_t i = 0; i < s.size(); ++i) {
    e += 0.5 * s.mass(i) * norm2(s.vel[i]);
    for (std::size_t j = i + 1; j < s.size(); ++j) {
      const double sigma = 0.5 * (s.diameter[i] + s.diameter[j]);
      const double r = norm(box.separation(s.pos[i], s.pos[j]));
      if (r >= rc * sigma) continue;
      const double s6 = std::pow(sigma / r, 6);
      e += 4.0 * (s6 * s6 - s6) + 1.0;
    }
  }
  return e;
}

// Grains on a jittered cubic lattice of per_side^D sites in [0, L]^D with random
// sizes in [0.9, 1] and velocity components uniform in [-vmax, vmax].
template <int D>
State<D> random_gas(int per_side, double L, std::uint64_t seed, double vmax) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  State<D> s;
  const double a = L / per_side;  // lattice spacing, > 1.1 so no initial overlap
  int idx[D]{};
  while (true) {
    Vec<D> r;
    for (int k = 0; k < D; ++k) r[k] = (idx[k] + 0.5) * a + (u(rng) - 0.5) * (a - 1.1);
    s.add(Species::small, 0.9 + 0.1 * u(rng), r, 1.0);
    for (int k = 0; k < D; ++k) s.vel.back()[k] = vmax * (2.0 * u(rng) - 1.0);
    int k = 0;
    while (k < D && ++idx[k] == per_side) idx[k++] = 0;
    if (k == D) break;
  }
  return s;
}

template <int D>
double energy_error(int per_side, double L, Boundary kind_all, double dt, std::int64_t steps,
                    int samples, std::uint64_t seed = 7) {
  EngineParams<D> p;
  p.law = WcaLaw{1.0};
  p.damping = {0.0, 0.0, 0.0, false};
  p.g = 0.0;
  p.dt = dt;
  p.max_diameter = 1.0;
  double lo[D], hi[D];
  Boundary kind[D];
  for (int a = 0; a < D; ++a) { lo[a] = 0.0; hi[a] = L; kind[a] = kind_all; }
  p.container = make_box<D>(lo, hi, kind);
  Engine<D> e(p, random_gas<D>(per_side, L, seed, 1.0));
  const double e0 = total_energy(e.state(), p.container);
  double worst = 0;
  for (int q = 0; q < samples; ++q) {
    e.advance(steps / samples);
    worst = std::max(worst, std::abs(total_energy(e.state(), p.container) - e0) / e0);
  }
  for (const auto& r : e.state().pos)
    for (int a = 0; a < D; ++a) EXPECT_TRUE(r[a] >= 0.0 && r[a] <= L) << "escaped";
  // The grains did move through many neighbour-list rebuilds (so they collided).
  EXPECT_GT(e.timings().grain_rebuilds, 100);
  std::printf("[measured] energy %dD %s: %zu grains, dt=%g, %lld steps, max |dE|/E0 = %.3e\n", D,
              kind_all == Boundary::walls ? "walls" : "periodic", e.state().size(), dt,
              static_cast<long long>(steps), worst);
  return worst;
}

TEST(PhysicsEnergy, WcaGasConservesEnergy2D) {
  OneThread one;
  // 15 x 15 = 225 discs in a 30 x 30 walled box (area fraction ~0.18), 1e5 steps. The
  // energy moves in jumps, each when a wall mirrors a grain that touches another (see
  // the 3D walls test; with periodic sides the same gas keeps it to 2.0e-6), so the
  // largest error is a random walk's extreme and depends on the trajectory: gases 7..12
  // gave 2.9e-5 .. 9.4e-5, and a trial change of rounding alone (1 / r reused in the WCA
  // law) moved gas 7 to 1.03e-4. One gas against 1e-4 would test luck; the mean of four,
  // and each below 2e-4, test the integrator and the walls (gases 7..10: mean 5.0e-5;
  // 7.0e-5 with that trial rounding).
  double sum = 0;
  for (std::uint64_t seed = 7; seed < 11; ++seed) {
    const double err = energy_error<2>(15, 30.0, Boundary::walls, 0.0005, 100000, 100, seed);
    EXPECT_LT(err, 2e-4) << "gas " << seed;
    sum += err;
  }
  EXPECT_LT(sum / 4, 1e-4);
}

TEST(PhysicsEnergy, WcaGasConservesEnergy3D) {
  OneThread one;
  // 4^3 = 64 spheres in a periodic 8^3 box (volume fraction ~0.06), 1e5 steps, four
  // gases: the integrator and the 3D force path alone (measured 1.9e-6 for gas 7).
  for (std::uint64_t seed = 7; seed < 11; ++seed)
    EXPECT_LT(energy_error<3>(4, 8.0, Boundary::periodic, 0.0005, 100000, 100, seed), 1e-5) << "gas " << seed;
}

TEST(PhysicsEnergy, ReflectingWallsCostLittleEnergy3D) {
  OneThread one;
  // The same gases between reflecting walls, over the same time (50). A wall mirrors a
  // grain's centre and reverses its half-step velocity; if the grain touches another
  // at that moment, the kicks on either side of the mirror no longer match and the
  // energy jumps by O(v F dt). Measured means over gases 7..10 (periodic: ~3e-6):
  // 2.0e-4 at dt = 5e-4 (single gases 8.9e-5 .. 4.2e-4), 9.6e-5 at 2.5e-4, 6.5e-5 at
  // 1.25e-4. The jumps are rare and uneven, so the check is on means: small, and
  // falling with dt.
  auto mean_error = [](double dt) {
    double sum = 0;
    for (std::uint64_t seed = 7; seed < 11; ++seed)
      sum += energy_error<3>(4, 8.0, Boundary::walls, dt, static_cast<std::int64_t>(50.0 / dt), 50, seed);
    return sum / 4;
  };
  const double coarse = mean_error(0.0005);
  const double fine = mean_error(0.000125);
  EXPECT_LT(coarse, 4e-4);
  EXPECT_LT(fine, 1e-4);
  EXPECT_LT(fine / coarse, 0.6);
}

TEST(PhysicsEnergy, PeriodicBoxErrorIsSecondOrder) {
  OneThread one;
  // Without walls the Verlet energy error scales as dt^2: halving dt should divide it
  // by about 4 (measured 3.7); require more than 2.5, and a small error at 0.001.
  const double e1 = energy_error<2>(15, 30.0, Boundary::periodic, 0.002, 10000, 20);
  const double e2 = energy_error<2>(15, 30.0, Boundary::periodic, 0.001, 20000, 20);
  EXPECT_LT(e2, 2e-5);
  EXPECT_GT(e1 / e2, 2.5);
}

// ---------------------------------------------------------------------------
// Sliding to rolling: a grain launched at v0 with no spin on a fixed flat base slides
// until friction brings its contact point to rest. Friction acts at the contact, so
// angular momentum about the contact line is conserved: m v0 R = m v R + I |w| with
// rolling v = -w R (2D sign convention), so v = v0 / (1 + I / (m R^2)):
//   disc   I = m d^2 / 8:   v = v0 / (1 + 1/2) = 2/3 v0
//   sphere I = m d^2 / 10:  v = v0 / (1 + 2/5) = 5/7 v0
// whatever the friction law (here Coulomb first, then viscous).
//
// The base and law are chosen so that the grain meets the base at one point, as the
// analytic result assumes: a stiff linear law (k = 1e4, overlap ~1e-3) on a row of
// base grains at spacing 0.01 instead of the paper's 0.17. The contacts then span
// +-0.03 around the bottom and the row is smooth at the contact's scale. With the
// paper's WCA law at spacing 0.17 (or 0.05) the grain touches base grains up to ~30
// degrees off the vertical; a rolling grain slips at those contacts (a disc rolling
// on a line slips at every point but the lowest), so it keeps decelerating: measured
// v/v0 = 0.64 when the slip ends, 0.56 at t = 1 and 0.42 at t = 3 (2D). That is the
// model's rolling resistance on a granular base, not an error of the integration.

struct RollResult { double ratio, slip, vz; };

template <int D>
RollResult roll_on_flat_base(double v0, double t_end) {
  EngineParams<D> p;
  p.law = LinearLaw{1e4};
  p.damping = {5.0, 5.0, 0.5, true};
  p.g = 5.0;
  p.dt = 0.0005;
  p.max_diameter = 1.0;
  const double L = 20.0, spacing = 0.01;
  if constexpr (D == 2) {
    p.container = make_box<2>({0.0, -1.5}, {L, 20.0}, {Boundary::walls, Boundary::open});
  } else {
    p.container = make_box<3>({0.0, 0.0, -1.5}, {L, 4.0, 20.0},
                              {Boundary::walls, Boundary::periodic, Boundary::open});
  }
  p.base = make_flat(L, spacing, false);
  p.base.amplitude = 0.0;  // never moves
  p.mapping = BaseMapping::planar;
  const double a = L / static_cast<double>(p.base.size() - 1);  // actual spacing
  State<D> s;
  Vec<D> r{};
  r[0] = (std::floor(4.0 / a) + 0.5) * a;  // above a gap between two base grains
  if constexpr (D == 3) r[1] = 2.0;
  r[D - 1] = 0.6648;  // about the resting height (sigma = 0.665, overlap ~1e-3)
  s.add(Species::small, 1.0, r, 1.0);
  s.step = -4000;  // settle for 2 time units before the launch
  s.time = static_cast<double>(s.step) * p.dt;
  Engine<D> e(p, s);
  e.advance(4000);
  auto& st = e.state();
  const double vz = st.vel[0][D - 1];
  st.vel[0] = Vec<D>{};
  st.vel[0][0] = v0;
  st.spin[0] = Spin<D>{};
  e.compute_forces();
  e.advance(static_cast<std::int64_t>(std::llround(t_end / p.dt)));
  const double v = st.vel[0][0];
  // The rolling speed of the spin: 2D -w d/2, 3D +w_y d/2.
  double v_spin;
  if constexpr (D == 2) v_spin = -st.spin[0] * 0.5;
  else v_spin = st.spin[0][1] * 0.5;
  return {v / v0, (v - v_spin) / v0, vz};
}

TEST(PhysicsRolling, DiscEndsRollingAtTwoThirds) {
  OneThread one;
  const RollResult r = roll_on_flat_base<2>(1.0, 1.0);
  std::printf("[measured] rolling 2D disc at t=1: v/v0 = %.5f (2/3 = %.5f, ratio %.4f), "
              "slip/v0 = %.2e\n", r.ratio, 2.0 / 3.0, r.ratio * 1.5, r.slip);
  EXPECT_LT(std::abs(r.vz), 0.01);  // had settled before the launch
  EXPECT_NEAR(r.ratio / (2.0 / 3.0), 1.0, 0.02);
  EXPECT_NEAR(r.slip, 0.0, 1e-3);  // rolling: v_x = -w d/2
}

TEST(PhysicsRolling, SphereEndsRollingAtFiveSevenths) {
  OneThread one;
  const RollResult r = roll_on_flat_base<3>(1.0, 1.0);
  std::printf("[measured] rolling 3D sphere at t=1: v/v0 = %.5f (5/7 = %.5f, ratio %.4f), "
              "slip/v0 = %.2e\n", r.ratio, 5.0 / 7.0, r.ratio * 1.4, r.slip);
  EXPECT_LT(std::abs(r.vz), 0.01);
  EXPECT_NEAR(r.ratio / (5.0 / 7.0), 1.0, 0.02);
  EXPECT_NEAR(r.slip, 0.0, 1e-3);  // rolling: v_x = w_y d/2
}

// ---------------------------------------------------------------------------
// Lift-off: a bed on a base moving as z_b = A (1 - cos w t) stays on it while the
// base's downward acceleration stays below g, i.e. for Gamma = A w^2 / g < 1: a rigid
// co-moving bed needs the base force M (g + z_b'') = M g (1 - Gamma cos w t) >= 0, whose
// minimum is M g (1 - Gamma). For Gamma > 1 the force would have to be negative for
// the part of each cycle with cos w t < -1/Gamma (0.268 of it at Gamma = 1.5), so the
// bed leaves the base and flies above where a rigid co-moving bed would be.
//
// Choice of A: the threshold is sharp only if the drive is slow compared with the
// bed's vertical vibration on its soft contacts (w << w0, roughly the rigid-bed
// limit); the soft correction to the minimum force is of order (w / w0)^2. At fixed
// Gamma, w = sqrt(Gamma g / A), so a small amplitude means a fast drive: with A = 0.05
// (f = 1.4 at Gamma = 0.8) measured runs did lose contact at Gamma = 0.8 and 0.9 in
// some cycles, and at Gamma = 1.5 rose only 0.1, no more than the contact compression
// swings. With the paper's amplitude A = 1 (f = 0.32 at Gamma = 0.8, 0.44 at 1.5) the
// minimum base force at Gamma = 0.8 is 0.14 M g (rigid: 0.2) and at Gamma = 1.5 the
// bed flies ~0.6-1.2 above the co-moving position, so that is used here.
//
// The base force on the bed is the sum over grains of (force + m g): the grain-grain
// forces cancel in pairs. (It goes negative, down to -0.64 M g at Gamma = 1.5, while
// the base pulls away from grains still within range: the normal damping is not
// clipped at zero, as in the author's code, so it holds the bed back a little.)

struct LiftResult {
  double min_force;    // min over the measured cycles of base force / M g
  double lost_frac;    // min over those cycles of the share of the cycle with force < 1e-3 M g
  double max_rise;     // max of CM - z_b - CM at rest
  double min_rise;     // min of the same
  double max_grain;    // max over grains and time of |z_i - z_b - z_i at rest|
};

LiftResult vibrate_bed(double gamma, double amplitude, int cycles) {
  EngineParams<2> p;
  p.law = WcaLaw{1.0};
  p.g = 5.0;
  p.dt = 0.002;
  p.max_diameter = 1.0;
  const double L = 20.0;
  p.container = make_box<2>({0.0, -1.5}, {L, 30.0}, {Boundary::periodic, Boundary::open});
  p.base = make_flat(L, 0.17, true);
  p.base_period = L;
  p.base.amplitude = amplitude;
  p.base.frequency = std::sqrt(gamma * p.g / amplitude) / (2.0 * kPi);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  State<2> s;
  const int per_row = 19, rows = 3;
  const double a = L / per_row;
  for (int j = 0; j < rows; ++j)
    for (int i = 0; i < per_row; ++i)
      s.add(Species::small, 0.9 + 0.1 * u(rng),
            Vec2{{(i + 0.5 + 0.3 * (u(rng) - 0.5)) * a, 0.75 + j * a}}, 1.0);
  const std::int64_t settle = 10000;  // 20 time units with the base at rest
  s.step = -settle;
  s.time = static_cast<double>(s.step) * p.dt;
  Engine<2> e(p, s);
  e.advance(settle);
  const auto& st = e.state();
  double M = 0;
  for (std::size_t i = 0; i < st.size(); ++i) M += st.mass(i);
  auto cm = [&] {
    double z = 0;
    for (std::size_t i = 0; i < st.size(); ++i) z += st.mass(i) * st.pos[i][1];
    return z / M;
  };
  auto base_force = [&] {
    double f = 0;
    for (std::size_t i = 0; i < st.size(); ++i) f += st.force[i][1] + st.mass(i) * p.g;
    return f / (M * p.g);
  };
  EXPECT_NEAR(base_force(), 1.0, 1e-3);  // at rest: the base carries the weight
  const double cm0 = cm();
  std::vector<double> rest(st.size());  // by id: the spatial sort permutes the arrays
  for (std::size_t i = 0; i < st.size(); ++i) rest[st.id[i]] = st.pos[i][1];
  const auto per_cycle = std::llround(1.0 / (p.base.frequency * p.dt));
  LiftResult out{1e9, 1e9, -1e9, 1e9, 0.0};
  for (int c = 0; c < cycles; ++c) {
    double lost = 0;
    for (std::int64_t k = 0; k < per_cycle; ++k) {
      e.step();
      if (c == 0) continue;  // the first cycle is a transient
      const double zb = e.base_offset();
      const double rise = cm() - zb - cm0;
      out.max_rise = std::max(out.max_rise, rise);
      out.min_rise = std::min(out.min_rise, rise);
      const double fb = base_force();
      out.min_force = std::min(out.min_force, fb);
      if (fb < 1e-3) lost += 1.0 / static_cast<double>(per_cycle);
      for (std::size_t i = 0; i < st.size(); ++i)
        out.max_grain = std::max(out.max_grain, std::abs(st.pos[i][1] - zb - rest[st.id[i]]));
    }
    if (c > 0) out.lost_frac = std::min(out.lost_frac, lost);
  }
  std::printf("[measured] lift-off Gamma=%.2f A=%.2f f=%.4f: min base force %.4f Mg, "
              "min lost share of a cycle %.3f, CM rise [%.4f, %.4f], max grain dz %.4f\n",
              gamma, amplitude, p.base.frequency, out.min_force, out.lost_frac, out.min_rise,
              out.max_rise, out.max_grain);
  return out;
}

TEST(PhysicsLiftOff, BedStaysOnBaseBelowGammaOne) {
  OneThread one;
  const LiftResult r = vibrate_bed(0.8, 1.0, 5);
  EXPECT_GT(r.min_force, 0.08);  // rigid bed: 1 - Gamma = 0.2; soft contacts: ~0.14
  EXPECT_LT(r.max_rise, 0.12);   // contact compression swings only
  EXPECT_GT(r.min_rise, -0.12);
  EXPECT_LT(r.max_grain, 0.3);   // every grain stays near its height above the base (~0.16)
}

TEST(PhysicsLiftOff, BedLeavesBaseAboveGammaOne) {
  OneThread one;
  const LiftResult r = vibrate_bed(1.5, 1.0, 5);
  EXPECT_LT(r.min_force, 1e-3);
  EXPECT_GT(r.lost_frac, 0.268);  // at least the rigid-bed share in every cycle
  EXPECT_GT(r.max_rise, 0.4);     // flies well clear of the co-moving position
  EXPECT_GT(r.max_grain, 0.5);
}

// Settling drag (run.settle_drag, the LAMMPS-style viscous settling): while time < 0 a
// falling grain reaches the terminal speed g / drag (exponentially, rate drag); from
// time 0 on it falls freely, dv/dt = -g.
TEST(PhysicsSettling, DragGivesTerminalSpeedOnlyBeforeVibration) {
  OneThread one;
  EngineParams<2> p;
  p.law = LinearLaw{100.0};
  p.g = 5.0;
  p.settle_drag = 2.0;
  p.dt = 0.005;
  p.container = make_box<2>({0.0, -1.5}, {10.0, 400.0}, {Boundary::walls, Boundary::open});
  State<2> s;
  s.add(Species::large, 1.3, Vec2{{5.0, 300.0}}, 1.0);
  s.step = -2000;  // 10 time units of settling: e^-20 of the start remains
  s.time = -10.0;
  Engine<2> e(p, s);
  e.advance(2000);
  ASSERT_EQ(e.state().step, 0);
  // g / drag, whatever the mass; the half kick that ends step 0 uses the force at
  // time 0, without drag.
  const double at_zero = -2.5 - 0.5 * 5.0 * p.dt;
  EXPECT_NEAR(e.state().vel[0][1], at_zero, 1e-6);
  EXPECT_EQ(e.state().vel[0][0], 0.0);
  e.advance(200);  // one time unit without drag
  EXPECT_NEAR(e.state().vel[0][1], at_zero - 5.0, 1e-6);
}

// ---------------------------------------------------------------------------
// The base motion: every base grain sits at its profile point + z_b(t) e_z with
// z_b(t) = A (1 - cos 2 pi f t) and moves at z_b'(t) = 2 pi f A sin 2 pi f t for t > 0,
// at rest at z_b = 0 for t <= 0 (the settling period); time = step * dt.
// Checked through Engine::base_offset/base_velocity, and through the force on a grain
// held above a one-point base: linear law F = k (sigma - h) plus the normal damping of
// the relative velocity 0 - z_b', i.e. F_z = k (sigma - h) + gamma_n z_b'.
TEST(PhysicsBase, MovesAsCosineAndRestsBeforeZero) {
  OneThread one;
  EngineParams<2> p = bare_params<2>(LinearLaw{100.0}, {2.0, 0.0, 0.0, false}, 0.01);
  p.container = make_box<2>({0.0, -1.5}, {10.0, 20.0}, {Boundary::walls, Boundary::open});
  p.base.s = {5.0};
  p.base.z = {0.0};
  p.base.diameter = 0.33;
  const double A = 0.7, f = 0.3;
  p.base.amplitude = A;
  p.base.frequency = f;
  State<2> s;
  s.add(Species::small, 1.0, Vec2{{5.0, 10.0}}, 1.0);  // far above: no contact
  s.step = -50;
  s.time = -0.5;
  Engine<2> e(p, s);
  const double sigma = 0.5 * (1.0 + 0.33), h = 0.6, k = 100.0;
  for (int n = -50; n <= 400; ++n) {
    const double t = n * p.dt;
    ASSERT_EQ(e.state().step, n);
    ASSERT_DOUBLE_EQ(e.time(), t);
    const double zb = t <= 0 ? 0.0 : A * (1.0 - std::cos(2.0 * kPi * f * t));
    const double vb = t <= 0 ? 0.0 : 2.0 * kPi * f * A * std::sin(2.0 * kPi * f * t);
    if (n <= 0) {
      ASSERT_EQ(e.base_offset(), 0.0) << "step " << n;
      ASSERT_EQ(e.base_velocity(), 0.0) << "step " << n;
    } else {
      ASSERT_NEAR(e.base_offset(), zb, 1e-14) << "step " << n;
      ASSERT_NEAR(e.base_velocity(), vb, 1e-14) << "step " << n;
    }
    if (n % 37 == 0) {
      // Hold the grain at height h above the moving base grain, at rest.
      auto& st = e.state();
      st.pos[0] = Vec2{{5.0, zb + h}};
      st.vel[0] = Vec2{};
      e.compute_forces();
      EXPECT_NEAR(st.force[0][0], 0.0, 1e-12);
      EXPECT_NEAR(st.force[0][1], k * (sigma - h) + 2.0 * vb, 1e-11) << "step " << n;
      st.pos[0] = Vec2{{5.0, 10.0}};
      e.compute_forces();
      EXPECT_EQ(st.force[0][1], 0.0);
    }
    e.step();
  }
  // The extremes: z_b = 2A at half a cycle, back to 0 after a full one.
  EXPECT_NEAR(p.base.offset(0.5 / f), 2.0 * A, 1e-12);
  EXPECT_NEAR(p.base.offset(1.0 / f), 0.0, 1e-12);
}

// The paper's sawtooth: width 180, 20 teeth of height 2, each rising gently to +x over
// the whole 9-wide tooth and dropping vertically; base grains 0.17 apart along the
// polyline, corners once: per tooth round(sqrt(81 + 4) / 0.17) = 54 on the slope and
// round(2 / 0.17) = 12 on the drop, 20 * 66 + the end point = 1321 grains.
TEST(PhysicsBase, PaperSawtoothProfile) {
  for (bool mirrored : {false, true}) {
    SawtoothSpec spec;  // defaults: the paper's profile
    spec.steep_first = mirrored;
    const BaseProfile b = make_sawtooth(spec);
    ASSERT_EQ(b.size(), 1321u) << "mirrored " << mirrored;
    EXPECT_DOUBLE_EQ(b.top(), 2.0);
    EXPECT_DOUBLE_EQ(*std::min_element(b.z.begin(), b.z.end()), 0.0);
    int maxima = 0;
    for (std::size_t k = 0; k < b.size(); ++k) {
      const double left = k > 0 ? b.z[k - 1] : -1.0, right = k + 1 < b.size() ? b.z[k + 1] : -1.0;
      if (b.z[k] > left && b.z[k] > right) ++maxima;
      EXPECT_GE(b.z[k], 0.0);
      EXPECT_LE(b.z[k], 2.0);
      if (k + 1 < b.size()) {
        const double gap = std::hypot(b.s[k + 1] - b.s[k], b.z[k + 1] - b.z[k]);
        EXPECT_NEAR(gap, 0.17, 0.01) << "between " << k << " and " << k + 1;
      }
    }
    EXPECT_EQ(maxima, 20);
    // Corners present: (9 k, 0) for k = 0..20 and the peaks (9 k, 2), k = 1..20
    // (mirrored: k = 0..19, the steep face first).
    auto has = [&](double s0, double z0) {
      for (std::size_t k = 0; k < b.size(); ++k)
        if (std::abs(b.s[k] - s0) < 1e-9 && std::abs(b.z[k] - z0) < 1e-9) return true;
      return false;
    };
    for (int k = 0; k <= 20; ++k) EXPECT_TRUE(has(9.0 * k, 0.0)) << "valley " << k;
    for (int k = 1; k <= 20; ++k) EXPECT_TRUE(has(9.0 * (mirrored ? k - 1 : k), 2.0)) << "peak " << k;
    // Along +x the paper's profile rises gently on each tooth (to +x) and drops at the
    // steep edge: every step in s is positive except on the vertical drops.
    for (std::size_t k = 0; k + 1 < b.size(); ++k) {
      EXPECT_GE(b.s[k + 1] - b.s[k], -1e-12);
      if (!mirrored && b.s[k + 1] - b.s[k] > 1e-9) {
        EXPECT_GT(b.z[k + 1], b.z[k]) << k;
      }
    }
  }
  // The scenario's default (the paper's Fig. 2 system) builds this very base.
  const Config cfg = default_config();
  const EngineParams<2> p = make_engine_params<2>(cfg, make_run_plan(cfg));
  EXPECT_EQ(p.base.size(), 1321u);
  EXPECT_EQ(make_base(cfg, make_run_plan(cfg)).size(), 1321u);
  // Periodic sides: the end point coincides with s = 0 and is dropped.
  SawtoothSpec per;
  per.periodic = true;
  EXPECT_EQ(make_sawtooth(per).size(), 1320u);
}

}  // namespace
}  // namespace granseg
