// Contacts and boundaries against hand-worked geometry: spheres on the tori of a
// cylinder's base, the side walls and periodic axes, and the reflecting cylinder wall.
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
// Sphere-torus contacts (3D cylinder, radial mapping): a base "grain" is a ring of
// tube centres at radius R_k, height z_k. For a sphere at horizontal distance rho and
// azimuth phi, the separation is d = (rho - R_k) e_rho + (z - z_k) e_z and the force
// is the contact law along n = d / |d| (here at rest: F(|d|) n only). On the axis all
// directions of the ring are equally near, their horizontal parts cancel, and the
// ring pushes straight up with the axial component F(|d|) (z - z_k) / |d| (the limit
// of the off-axis vertical force as rho -> 0). Two rings add as vectors.

EngineParams<3> torus_params(std::vector<double> rk, std::vector<double> zk) {
  EngineParams<3> p = bare_params<3>(LinearLaw{1000.0}, {5.0, 5.0, 0.5, true}, 0.001);
  auto& c = p.container;
  c.cylinder = true;
  c.radius = 10.0;
  for (int a = 0; a < 2; ++a) { c.lo[a] = -10.0; c.hi[a] = 10.0; c.kind[a] = Boundary::open; }
  c.lo[2] = -1.5;
  c.hi[2] = 20.0;
  c.kind[2] = Boundary::open;
  p.mapping = BaseMapping::radial;
  p.base.s = std::move(rk);
  p.base.z = std::move(zk);
  p.base.diameter = 0.33;
  p.base.amplitude = 0.0;
  return p;
}

Vec3 force_on_sphere(const EngineParams<3>& p, const Vec3& r, const Vec3& v = {}, const Vec3& w = {},
                     Vec3* torque = nullptr) {
  State<3> s;
  s.add(Species::small, 1.0, r, 1.0);
  s.vel[0] = v;
  s.spin[0] = w;
  Engine<3> e(p, s);  // computes the forces
  if (torque) *torque = e.state().torque[0];
  return e.state().force[0];
}

TEST(PhysicsTorus, OneRingForceAlongProfileSeparation) {
  OneThread one;
  const double Rk = 3.0, zk = 0.4, k = 1000.0, sigma = 0.665;
  const EngineParams<3> p = torus_params({Rk}, {zk});
  for (double phi : {0.0, 0.7, 2.5, -1.9}) {
    for (auto [dr, dz] : {std::pair{0.3, 0.5}, std::pair{-0.2, 0.6}, std::pair{0.5, -0.3}}) {
      const double rho = Rk + dr, dist = std::hypot(dr, dz);
      ASSERT_LT(dist, sigma);
      const Vec3 r{{rho * std::cos(phi), rho * std::sin(phi), zk + dz}};
      const Vec3 f = force_on_sphere(p, r);
      const double F = k * (sigma - dist);
      const Vec3 expected{{F * dr / dist * std::cos(phi), F * dr / dist * std::sin(phi), F * dz / dist}};
      for (int a = 0; a < 3; ++a) EXPECT_NEAR(f[a], expected[a], 1e-11) << "phi " << phi << " axis " << a;
      EXPECT_NEAR(norm(f), F, 1e-11);
    }
  }
  // Out of range: no force.
  const Vec3 far = force_on_sphere(p, Vec3{{Rk + 0.5, 0.0, zk + 0.5}});
  EXPECT_EQ(norm2(far), 0.0);
}

TEST(PhysicsTorus, OnAxisSphereIsPushedStraightUp) {
  OneThread one;
  const double Rk = 0.3, zk = 0.2, dz = 0.5, k = 1000.0, sigma = 0.665;
  const EngineParams<3> p = torus_params({Rk}, {zk});
  const double dist = std::hypot(Rk, dz);
  const double fz = k * (sigma - dist) * dz / dist;
  const Vec3 f = force_on_sphere(p, Vec3{{0.0, 0.0, zk + dz}});
  EXPECT_EQ(f[0], 0.0);
  EXPECT_EQ(f[1], 0.0);
  EXPECT_NEAR(f[2], fz, 1e-11);
  // Continuity: just off the axis the vertical force is the same and the horizontal
  // one is the ring's inward pull toward its tube, F (rho - R_k) / |d| -> -F R_k / |d|
  // (a single-point contact, unlike the symmetric sum on the axis).
  const double eps = 1e-9, dist_off = std::hypot(eps - Rk, dz);
  const Vec3 g = force_on_sphere(p, Vec3{{eps, 0.0, zk + dz}});
  EXPECT_NEAR(g[2], k * (sigma - dist_off) * dz / dist_off, 1e-11);
  EXPECT_NEAR(g[2], fz, 1e-5);  // continuous through the axis
  EXPECT_NEAR(g[0], k * (sigma - dist_off) * (eps - Rk) / dist_off, 1e-11);
  EXPECT_EQ(g[1], 0.0);
}

TEST(PhysicsTorus, TwoRingsAddAsVectors) {
  OneThread one;
  const double sigma = 0.665;
  const std::vector<double> Rk{2.0, 2.55}, zk{0.0, 0.05};
  const EngineParams<3> both = torus_params(Rk, zk);
  const double phi = 1.1, rho = 2.3, z = 0.55;
  const Vec3 r{{rho * std::cos(phi), rho * std::sin(phi), z}};
  // Static: the sum of the two single-ring laws.
  Vec3 expected{};
  for (int q = 0; q < 2; ++q) {
    const double dr = rho - Rk[q], dz = z - zk[q], dist = std::hypot(dr, dz);
    ASSERT_LT(dist, sigma);
    const double F = 1000.0 * (sigma - dist);
    expected += Vec3{{F * dr / dist * std::cos(phi), F * dr / dist * std::sin(phi), F * dz / dist}};
  }
  const Vec3 f = force_on_sphere(both, r);
  for (int a = 0; a < 3; ++a) EXPECT_NEAR(f[a], expected[a], 1e-11) << "axis " << a;
  // Moving and spinning: the force and torque are the sums of the two one-ring ones
  // (damping and friction included).
  const Vec3 v{{0.3, -0.7, 0.2}}, w{{1.5, 0.4, -2.0}};
  Vec3 t_both, t0, t1;
  const Vec3 fb = force_on_sphere(both, r, v, w, &t_both);
  const Vec3 f0 = force_on_sphere(torus_params({Rk[0]}, {zk[0]}), r, v, w, &t0);
  const Vec3 f1 = force_on_sphere(torus_params({Rk[1]}, {zk[1]}), r, v, w, &t1);
  for (int a = 0; a < 3; ++a) {
    EXPECT_NEAR(fb[a], f0[a] + f1[a], 1e-12);
    EXPECT_NEAR(t_both[a], t0[a] + t1[a], 1e-12);
  }
  EXPECT_GT(norm(t0), 0.1);  // friction acted
  // Each one-ring force agrees with contact_force for the lifted normal.
  const double dr = rho - Rk[0], dz = z - zk[0], dist = std::hypot(dr, dz);
  const Vec3 n{{dr / dist * std::cos(phi), dr / dist * std::sin(phi), dz / dist}};
  const ContactForce<3> c = contact_force(LinearLaw{1000.0}, both.damping, n, dist, sigma, v, w * 0.5);
  for (int a = 0; a < 3; ++a) {
    EXPECT_NEAR(f0[a], c.force[a], 1e-12);
    EXPECT_NEAR(t0[a], c.torque_per_diameter[a], 1e-12);
  }
}

// The side boundaries, one coordinate at a time (MODEL.md): a wall mirrors a centre
// that crossed it and reverses that velocity component; a periodic axis wraps by its
// length; an open axis leaves both alone; the minimum image picks the nearer copy.
TEST(PhysicsWalls, AxisMirrorsWrapsAndTakesTheMinimumImage) {
  Container<2> box;
  box.lo[0] = -2.0;
  box.hi[0] = 6.0;
  box.kind[0] = Boundary::walls;
  box.lo[1] = 0.0;
  box.hi[1] = 50.0;
  box.kind[1] = Boundary::open;
  auto enforced = [&](double x, double z, double vx, double vz) {
    Vec2 r{{x, z}}, v{{vx, vz}};
    EXPECT_EQ(box.enforce(r, v), -1);
    return std::array<double, 4>{r[0], r[1], v[0], v[1]};
  };
  EXPECT_EQ(enforced(-2.25, 3.0, -1.5, 0.5), (std::array<double, 4>{-1.75, 3.0, 1.5, 0.5}));
  EXPECT_EQ(enforced(6.5, 3.0, 2.0, 0.5), (std::array<double, 4>{5.5, 3.0, -2.0, 0.5}));
  EXPECT_EQ(enforced(6.0, 3.0, 2.0, 0.5), (std::array<double, 4>{6.0, 3.0, 2.0, 0.5}));  // on the wall: inside
  EXPECT_EQ(enforced(1.0, -0.5, 2.0, -0.5), (std::array<double, 4>{1.0, -0.5, 2.0, -0.5}));  // z is open
  box.kind[0] = Boundary::periodic;
  EXPECT_EQ(enforced(-2.25, 3.0, -1.5, 0.5), (std::array<double, 4>{5.75, 3.0, -1.5, 0.5}));
  EXPECT_EQ(enforced(6.0, 3.0, 2.0, 0.5), (std::array<double, 4>{-2.0, 3.0, 2.0, 0.5}));  // hi wraps to lo
  EXPECT_EQ(enforced(5.5, 3.0, 2.0, 0.5), (std::array<double, 4>{5.5, 3.0, 2.0, 0.5}));
  const auto x = box.axis(0), z = box.axis(1);
  EXPECT_EQ(x.minimum_image(5.0), -3.0);
  EXPECT_EQ(x.minimum_image(-5.0), 3.0);
  EXPECT_EQ(x.minimum_image(3.5), 3.5);
  EXPECT_EQ(z.minimum_image(40.0), 40.0);
  EXPECT_EQ(box.separation(Vec2{{5.0, 1.0}}, Vec2{{0.0, 0.0}})[0], x.minimum_image(5.0));
}

// ---------------------------------------------------------------------------
// The reflecting cylinder wall: a centre that crosses rho = R is mirrored back in the
// radial direction and its radial velocity reversed; the speed is unchanged. Grains
// at different heights (2.5 apart, beyond the contact range, no vertical motion)
// never meet, so with no gravity or damping each keeps its speed exactly (to rounding)
// while bouncing around inside rho <= R.
TEST(PhysicsWalls, CylinderReflectsAndKeepsSpeed) {
  OneThread one;
  EngineParams<3> p = bare_params<3>(WcaLaw{1.0}, {0.0, 0.0, 0.0, false}, 0.01);
  const double R = 5.0;
  auto& c = p.container;
  c.cylinder = true;
  c.radius = R;
  for (int a = 0; a < 2; ++a) { c.lo[a] = -R; c.hi[a] = R; c.kind[a] = Boundary::open; }
  c.lo[2] = 0.0;
  c.hi[2] = 30.0;
  c.kind[2] = Boundary::walls;
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  State<3> s;
  const int n = 10;
  for (int q = 0; q < n; ++q) {
    const double rho = 4.0 * u(rng), phi = 2 * kPi * u(rng);
    s.add(Species::small, 1.0, Vec3{{rho * std::cos(phi), rho * std::sin(phi), 1.5 + 2.5 * q}}, 1.0);
    // Outward, at a random angle off the radial direction, speed 1..3.
    const double speed = 1.0 + 2.0 * u(rng), dir = phi + (u(rng) - 0.5) * 2.5;
    s.vel.back() = Vec3{{speed * std::cos(dir), speed * std::sin(dir), 0.0}};
  }
  std::vector<double> speed0(n);
  for (int q = 0; q < n; ++q) speed0[q] = norm(s.vel[q]);
  Engine<3> e(p, s);
  std::vector<int> bounces(n, 0);
  std::vector<double> vr_prev(n);
  auto radial_v = [&](std::size_t i) {
    const auto& r = e.state().pos[i];
    const auto& v = e.state().vel[i];
    return (r[0] * v[0] + r[1] * v[1]) / std::hypot(r[0], r[1]);
  };
  for (int q = 0; q < n; ++q) vr_prev[q] = radial_v(q);
  double worst_rho = 0, worst_speed = 0;
  for (int step = 0; step < 2000; ++step) {
    e.step();
    for (std::size_t i = 0; i < e.state().size(); ++i) {
      const std::size_t id = e.state().id[i];
      const auto& r = e.state().pos[i];
      const double rho = std::hypot(r[0], r[1]);
      worst_rho = std::max(worst_rho, rho);
      ASSERT_LE(rho, R * (1.0 + 1e-12)) << "grain " << id << " step " << step;
      const double dv = std::abs(norm(e.state().vel[i]) - speed0[id]) / speed0[id];
      worst_speed = std::max(worst_speed, dv);
      ASSERT_LT(dv, 1e-12) << "grain " << id << " step " << step;
      ASSERT_EQ(e.state().vel[i][2], 0.0);
      const double vr = radial_v(i);
      if (vr_prev[id] > 0 && vr < 0 && rho > R - 3.0 * p.dt * speed0[id]) ++bounces[id];
      vr_prev[id] = vr;
    }
  }
  std::printf("[measured] cylinder wall: max rho %.15g (R = %g), max speed change %.2e\n",
              worst_rho, R, worst_speed);
  for (int q = 0; q < n; ++q) EXPECT_GE(bounces[q], 2) << "grain " << q;
}

}  // namespace
}  // namespace granseg
