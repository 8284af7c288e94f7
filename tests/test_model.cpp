// The contact model (src/model/): the normal laws against hand-computed values, and
// contact_force against the formulas and sign conventions of MODEL.md:
//   f_r = F(r) n, f_n = -gamma_n (v_ij . n) n,
//   f_s = -min(mu |f_r + f_n|, gamma_s |v_s|) v_s / |v_s|,
//   torque on i = -(sigma_i / 2) n x f_s  (contact_force returns it per diameter).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>

#include "support/engine_support.hpp"
#include "model/contact.hpp"
#include "model/normal_laws.hpp"
#include "model/vec.hpp"

namespace granseg {
namespace {

// Bitwise equality of doubles (same_bits, tests/support) notices -0.0 != 0.0 too, except
// that an exact negation of 0.0 is -0.0: callers compare against the exact negation.
using granseg::testing::same_bits;

template <int D>
Vec<D> transverse_part(const Vec<D>& f, const Vec<D>& n) { return f - n * dot(f, n); }

// ---------------------------------------------------------------------------
// Normal laws

// WCA: F = (48 eps / r) [(sigma/r)^12 - (sigma/r)^6 / 2]. Hand values:
//   r = sigma = 1:  48 (1 - 1/2) = 24
//   r = 0.95:       48/0.95 (0.95^-12 - 0.95^-6/2) = 59.13755293752279
//   r = 1.05:       8.399072907851222;  r = 1.1: 1.5880953898240584
//   sigma = r = 0.5: 48/0.5 * 1/2 = 48  (F scales as 1/sigma at fixed r/sigma)
//   eps = 2 doubles it.
// norm2 skips dot's leading +0: the same bits for every vector, zeros of either sign,
// infinities and NaNs included.
TEST(ModelVec, Norm2HasTheBitsOfDot) {
  std::mt19937 rng(5);
  const double special[] = {0.0, -0.0, 1e-300, -1e300, INFINITY, -INFINITY, NAN};
  auto pick = [&] {
    return rng() % 3 == 0 ? special[rng() % 7] : std::uniform_real_distribution<double>(-10, 10)(rng);
  };
  for (int k = 0; k < 20000; ++k) {
    const Vec2 a{{pick(), pick()}};
    const Vec3 b{{pick(), pick(), pick()}};
    const double n2 = norm2(a), d2 = dot(a, a), n3 = norm2(b), d3 = dot(b, b);
    ASSERT_EQ(std::memcmp(&n2, &d2, sizeof n2), 0) << a[0] << " " << a[1];
    ASSERT_EQ(std::memcmp(&n3, &d3, sizeof n3), 0) << b[0] << " " << b[1] << " " << b[2];
  }
}

TEST(ModelNormalLaws, WcaHandValues) {
  const WcaLaw wca{1.0};
  EXPECT_NEAR(wca.magnitude(1.0, 1.0), 24.0, 1e-12);
  EXPECT_NEAR(wca.magnitude(0.95, 1.0), 59.13755293752279, 1e-11);
  EXPECT_NEAR(wca.magnitude(1.05, 1.0), 8.399072907851222, 1e-12);
  EXPECT_NEAR(wca.magnitude(1.1, 1.0), 1.5880953898240584, 1e-12);
  EXPECT_NEAR(wca.magnitude(0.5, 0.5), 48.0, 1e-12);
  EXPECT_NEAR(WcaLaw{2.0}.magnitude(0.95, 1.0), 2.0 * 59.13755293752279, 2e-11);
  EXPECT_DOUBLE_EQ(wca.cutoff_factor(), std::pow(2.0, 1.0 / 6.0));
}

// WCA is continuous at the cutoff rc = 2^(1/6) sigma: F(rc) = 0, and just inside it
// F(rc - h) = -F'(rc) h + O(h^2) with F'(rc) = -72 eps / rc^2 (from d/dr of
// 48/r (s^12 - s^6/2) with s^6 = 1/2 at rc). So F -> 0 linearly, no jump.
TEST(ModelNormalLaws, WcaContinuousAtCutoff) {
  for (double sigma : {1.0, 0.665, 1.2}) {
    const WcaLaw wca{1.0};
    const double rc = wca.cutoff_factor() * sigma;
    EXPECT_NEAR(wca.magnitude(rc, sigma), 0.0, 1e-12);
    const double slope = 72.0 / (rc * rc);
    for (double h : {1e-3, 1e-5, 1e-7}) {
      const double f = wca.magnitude(rc - h, sigma);
      EXPECT_GT(f, 0.0);
      EXPECT_NEAR(f / (slope * h), 1.0, 20.0 * h / sigma + 1e-6) << "sigma " << sigma << " h " << h;
    }
  }
}

// Linear: F = k (sigma - r); k = 100, sigma = 1: r = 0.9 -> 10, r = 0.99 -> 1, r = 1 -> 0.
// Hertz: F = k (sigma - r)^(3/2): r = 0.96 -> 100 * 0.008 = 0.8, r = 0.91 -> 2.7,
// r = 0.99 -> 0.1; sigma = 0.665, r = 0.625 -> 100 * 0.04^1.5 = 0.8.
TEST(ModelNormalLaws, LinearAndHertzHandValues) {
  const LinearLaw lin{100.0};
  EXPECT_NEAR(lin.magnitude(0.9, 1.0), 10.0, 1e-12);
  EXPECT_NEAR(lin.magnitude(0.99, 1.0), 1.0, 1e-12);
  EXPECT_EQ(lin.magnitude(1.0, 1.0), 0.0);
  EXPECT_NEAR(LinearLaw{1e4}.magnitude(0.999, 1.0), 10.0, 1e-9);
  EXPECT_EQ(lin.cutoff_factor(), 1.0);
  const HertzLaw hz{100.0};
  EXPECT_NEAR(hz.magnitude(0.96, 1.0), 0.8, 1e-12);
  EXPECT_NEAR(hz.magnitude(0.91, 1.0), 2.7, 1e-12);
  EXPECT_NEAR(hz.magnitude(0.99, 1.0), 0.1, 1e-12);
  EXPECT_NEAR(hz.magnitude(0.625, 0.665), 0.8, 1e-12);
  EXPECT_EQ(hz.magnitude(1.0, 1.0), 0.0);
  EXPECT_EQ(hz.cutoff_factor(), 1.0);
}

// ---------------------------------------------------------------------------
// contact_force

template <int D>
Vec<D> random_unit(std::mt19937_64& rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  Vec<D> v;
  for (int k = 0; k < D; ++k) v[k] = g(rng);
  return v * (1.0 / norm(v));
}
template <int D>
Vec<D> random_vec(std::mt19937_64& rng, double scale) {
  std::uniform_real_distribution<double> u(-scale, scale);
  Vec<D> v;
  for (int k = 0; k < D; ++k) v[k] = u(rng);
  return v;
}
template <int D>
Spin<D> random_spin(std::mt19937_64& rng, double scale) {
  std::uniform_real_distribution<double> u(-scale, scale);
  if constexpr (D == 2) return u(rng);
  else return Vec3{{u(rng), u(rng), u(rng)}};
}

// Newton's third law to the last bit: swapping i and j negates n and v_ij and keeps
// spin_half, so the force must be exactly negated and the torque per diameter
// exactly equal (MODEL.md: both grains are spun the same way).
template <int D, class Law>
void swap_symmetry(const Law& law, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int coulomb = 0, viscous = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    const DampingParams p{u(rng) * 10.0, u(rng) * 10.0, u(rng), true};
    const double sigma = 0.6 + 0.6 * u(rng);
    const double r = sigma * (0.8 + 0.2 * u(rng) * law.cutoff_factor());
    const Vec<D> n = random_unit<D>(rng);
    const Vec<D> v = random_vec<D>(rng, 2.0);
    const Spin<D> w = random_spin<D>(rng, 3.0);
    const ContactForce<D> a = contact_force(law, p, n, r, sigma, v, w);
    const ContactForce<D> b = contact_force(law, p, -n, r, sigma, -v, w);
    ASSERT_TRUE(same_bits(b.force, -a.force)) << "trial " << trial;
    if constexpr (D == 2) ASSERT_TRUE(same_bits(b.torque_per_diameter, a.torque_per_diameter));
    else ASSERT_TRUE(same_bits(b.torque_per_diameter, a.torque_per_diameter)) << "trial " << trial;
    // Record which friction regime was exercised, so both are known to be covered.
    const double fn = std::abs(dot(a.force, n));
    const double fs = norm(transverse_part(a.force, n));
    (fs < p.mu * fn * (1 - 1e-9) ? viscous : coulomb)++;
  }
  EXPECT_GT(coulomb, 100);
  EXPECT_GT(viscous, 100);
}

TEST(ModelContact, SwapSymmetryBitwise2D) {
  swap_symmetry<2>(WcaLaw{1.0}, 1);
  swap_symmetry<2>(LinearLaw{100.0}, 2);
  swap_symmetry<2>(HertzLaw{300.0}, 3);
}
TEST(ModelContact, SwapSymmetryBitwise3D) {
  swap_symmetry<3>(WcaLaw{1.0}, 4);
  swap_symmetry<3>(LinearLaw{100.0}, 5);
  swap_symmetry<3>(HertzLaw{300.0}, 6);
}

// The surfaces' transverse relative velocity of MODEL.md, written out independently
// of contact.hpp: u = v_ij - spin_half x n (2D: spin_half perp(n)), v_s = u - (u.n) n.
Vec2 slip(const Vec2& n, const Vec2& v, double w) {
  const Vec2 u{{v[0] + w * n[1], v[1] - w * n[0]}};
  return u - n * dot(u, n);
}
Vec3 slip(const Vec3& n, const Vec3& v, const Vec3& w) {
  const Vec3 wxn{{w[1] * n[2] - w[2] * n[1], w[2] * n[0] - w[0] * n[2], w[0] * n[1] - w[1] * n[0]}};
  const Vec3 u = v - wxn;
  return u - n * dot(u, n);
}

// Friction cap: |f_s| = min(mu |F_n|, gamma_s |v_s|), directed along -v_s, and the
// normal part is exactly F(r) - gamma_n v_ij.n. Random inputs cover both regimes;
// the regime is predicted from the inputs, and each regime is checked explicitly.
template <int D>
void friction_cap(std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const LinearLaw law{200.0};
  int coulomb = 0, viscous = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    const DampingParams p{5.0, 5.0, 0.5, true};
    const double sigma = 1.0, r = 0.95 + 0.05 * u(rng);
    const Vec<D> n = random_unit<D>(rng);
    // Slip speeds from 1e-3 to ~10: gamma_s |v_s| from 5e-3 to 50 vs mu |F_n| <~ 5.
    const double scale = std::pow(10.0, -3.0 + 4.0 * u(rng));
    const Vec<D> v = random_vec<D>(rng, scale);
    const Spin<D> w = random_spin<D>(rng, scale);
    const ContactForce<D> c = contact_force(law, p, n, r, sigma, v, w);
    const double fn_expected = law.magnitude(r, sigma) - p.gamma_n * dot(v, n);
    EXPECT_NEAR(dot(c.force, n), fn_expected, 1e-12 * (1 + std::abs(fn_expected)));
    const Vec<D> vs = slip(n, v, w);
    const double speed = norm(vs);
    const Vec<D> fs = transverse_part(c.force, n);
    const double cap_c = p.mu * std::abs(fn_expected), cap_v = p.gamma_s * speed;
    const double expected = std::min(cap_c, cap_v);
    EXPECT_NEAR(norm(fs), expected, 1e-10 * (1 + expected)) << "trial " << trial;
    // Antiparallel to the slip.
    if (speed > 0 && expected > 1e-9) {
      EXPECT_NEAR(dot(fs, vs) / (norm(fs) * speed), -1.0, 1e-9);
    }
    if (cap_c < 0.9 * cap_v) ++coulomb;
    if (cap_v < 0.9 * cap_c) ++viscous;
  }
  EXPECT_GT(coulomb, 200);
  EXPECT_GT(viscous, 200);
}
TEST(ModelContact, FrictionCap2D) { friction_cap<2>(11); }
TEST(ModelContact, FrictionCap3D) { friction_cap<3>(12); }

// Explicit cases of the two regimes, by hand: n = +z, F = k (1 - 0.98) = 2 (k = 100),
// no normal velocity, so mu |F_n| = 1. Slip 0.1 along x: gamma_s |v_s| = 0.5 < 1, so
// f_s = -0.5 x. Slip 1: gamma_s |v_s| = 5 > 1, so f_s = -1 x (Coulomb).
TEST(ModelContact, FrictionRegimesByHand) {
  const LinearLaw law{100.0};
  const DampingParams p{5.0, 5.0, 0.5, true};
  const Vec2 n{{0.0, 1.0}};
  auto f2 = contact_force(law, p, n, 0.98, 1.0, Vec2{{0.1, 0.0}}, 0.0);
  EXPECT_NEAR(f2.force[0], -0.5, 1e-12);
  EXPECT_NEAR(f2.force[1], 2.0, 1e-12);
  f2 = contact_force(law, p, n, 0.98, 1.0, Vec2{{1.0, 0.0}}, 0.0);
  EXPECT_NEAR(f2.force[0], -1.0, 1e-12);
  EXPECT_NEAR(f2.force[1], 2.0, 1e-12);
  const Vec3 n3{{0.0, 0.0, 1.0}};
  auto f3 = contact_force(law, p, n3, 0.98, 1.0, Vec3{{0.0, 0.1, 0.0}}, Vec3{});
  EXPECT_NEAR(f3.force[1], -0.5, 1e-12);
  f3 = contact_force(law, p, n3, 0.98, 1.0, Vec3{{0.0, -1.0, 0.0}}, Vec3{});
  EXPECT_NEAR(f3.force[1], 1.0, 1e-12);
  EXPECT_NEAR(f3.force[2], 2.0, 1e-12);
  // Normal damping: approaching at v.n = -0.2 adds gamma_n * 0.2 = 1 to the repulsion,
  // and the Coulomb cap follows |F_n| = 3.
  f2 = contact_force(law, p, n, 0.98, 1.0, Vec2{{1.0, -0.2}}, 0.0);
  EXPECT_NEAR(f2.force[1], 3.0, 1e-12);
  EXPECT_NEAR(f2.force[0], -1.5, 1e-12);
}

// transverse = false: the force is purely normal, F(r) - gamma_n v.n along n, with
// zero torque, whatever the slip and spins.
template <int D>
void normal_only(std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const WcaLaw law{1.0};
  const DampingParams p{5.0, 5.0, 0.5, false};
  for (int trial = 0; trial < 500; ++trial) {
    const Vec<D> n = random_unit<D>(rng);
    const Vec<D> v = random_vec<D>(rng, 3.0);
    const Spin<D> w = random_spin<D>(rng, 3.0);
    const double r = 0.9 + 0.2 * u(rng);
    const ContactForce<D> c = contact_force(law, p, n, r, 1.0, v, w);
    const double fn = law.magnitude(r, 1.0) - p.gamma_n * dot(v, n);
    for (int k = 0; k < D; ++k) EXPECT_EQ(c.force[k], n[k] * fn);
    EXPECT_EQ(spin_norm2(c.torque_per_diameter), 0.0);
  }
}
TEST(ModelContact, NormalOnlyWithoutTransverse2D) { normal_only<2>(21); }
TEST(ModelContact, NormalOnlyWithoutTransverse3D) { normal_only<3>(22); }

// Torque sign (MODEL.md check of the signs): a disc (i) on a fixed flat base grain
// (j, no spin) below it, n = +z, sliding to +x with no spin: friction on i points to
// -x and the torque -(d/2) n x f_s is negative (clockwise), so the disc starts to roll
// forward. With f_s = -f x: torque per diameter = -(1/2)(n_x f_z - n_z f_x) = -f/2.
// Rolling without slipping, v_x = -w d/2, gives no friction at all.
TEST(ModelContact, TorqueSign2D) {
  const WcaLaw law{1.0};
  const DampingParams p{5.0, 5.0, 0.5, true};
  const Vec2 n{{0.0, 1.0}};
  const double d = 1.0, sigma = 0.665, r = 0.64;
  const ContactForce<2> c = contact_force(law, p, n, r, sigma, Vec2{{0.3, 0.0}}, 0.0);
  EXPECT_LT(c.force[0], 0.0);
  EXPECT_LT(c.torque_per_diameter, 0.0);
  EXPECT_NEAR(c.torque_per_diameter, 0.5 * c.force[0], 1e-15);
  // Rolling: w = -2 v / d; spin_half for a base contact is w_i d_i / 2.
  const double v = 0.3, w = -2.0 * v / d;
  const ContactForce<2> roll = contact_force(law, p, n, r, sigma, Vec2{{v, 0.0}}, w * d / 2);
  EXPECT_NEAR(roll.force[0], 0.0, 1e-15);
  EXPECT_NEAR(roll.torque_per_diameter, 0.0, 1e-15);
  // A disc at rest spinning clockwise (w = -1): its contact point (offset -d/2 n) moves
  // at w perp(-d/2 n) = (w d/2, 0), i.e. toward -x, so friction pushes the disc to +x
  // and its torque (+f/2 per diameter) slows the clockwise spin.
  const ContactForce<2> spin = contact_force(law, p, n, r, sigma, Vec2{}, -1.0 * d / 2);
  EXPECT_GT(spin.force[0], 0.0);
  EXPECT_GT(spin.torque_per_diameter, 0.0);
}

// 3D: a sphere on a base below it (n = +z), sliding to +x: friction -f x, torque
// -(d/2) n x f_s = -(d/2)(z x (-f x)) = +(d f / 2) y. Positive y spin is the rolling
// direction for +x motion (w x (-(d/2) z) = (-w_y d/2, 0, 0) cancels v_x = w_y d/2),
// the 3D image of the 2D clockwise spin (2D w = -w_y, since x cross z = -y).
TEST(ModelContact, TorqueSign3D) {
  const WcaLaw law{1.0};
  const DampingParams p{5.0, 5.0, 0.5, true};
  const Vec3 n{{0.0, 0.0, 1.0}};
  const double d = 1.0, sigma = 0.665, r = 0.64;
  const ContactForce<3> c = contact_force(law, p, n, r, sigma, Vec3{{0.3, 0.0, 0.0}}, Vec3{});
  EXPECT_LT(c.force[0], 0.0);
  EXPECT_EQ(c.force[1], 0.0);
  EXPECT_EQ(c.torque_per_diameter[0], 0.0);
  EXPECT_GT(c.torque_per_diameter[1], 0.0);
  EXPECT_EQ(c.torque_per_diameter[2], 0.0);
  EXPECT_NEAR(c.torque_per_diameter[1], -0.5 * c.force[0], 1e-15);
  // Rolling without slipping along +x: w_y = 2 v / d gives no friction.
  const double v = 0.3;
  const Vec3 w{{0.0, 2.0 * v / d, 0.0}};
  const ContactForce<3> roll = contact_force(law, p, n, r, sigma, Vec3{{v, 0.0, 0.0}}, w * (d / 2));
  EXPECT_NEAR(norm(transverse_part(roll.force, n)), 0.0, 1e-15);
  EXPECT_NEAR(norm(roll.torque_per_diameter), 0.0, 1e-15);
  // Sliding along +y: friction -y, torque -(d/2) z x (-f y) = -(d f/2) x.
  const ContactForce<3> cy = contact_force(law, p, n, r, sigma, Vec3{{0.0, 0.3, 0.0}}, Vec3{});
  EXPECT_LT(cy.force[1], 0.0);
  EXPECT_LT(cy.torque_per_diameter[0], 0.0);
  // Spin about the normal (z) gives no slip at a point on the normal: no friction.
  const ContactForce<3> cz = contact_force(law, p, n, r, sigma, Vec3{}, Vec3{{0.0, 0.0, 2.0}});
  EXPECT_EQ(norm2(transverse_part(cz.force, n)), 0.0);
}

// The transverse velocity of MODEL.md with both grains spinning, 2D: two discs side by
// side (n = +x from j to i), both spinning counter-clockwise at w: i's contact point
// (at -d_i/2 n) moves at w perp(-d_i/2 x) = -w d_i/2 z, j's (at +d_j/2 n) at +w d_j/2 z,
// so u = -(w d_i + w d_j)/2 z: like gears, the surfaces slip, and friction on i is +z.
TEST(ModelContact, TwoSpinningDiscsSlip) {
  const WcaLaw law{1.0};
  const DampingParams p{0.0, 5.0, 10.0, true};  // mu large: viscous regime
  const Vec2 n{{1.0, 0.0}};
  const double di = 1.0, dj = 1.2, w = 0.1;
  const ContactForce<2> c = contact_force(law, p, n, 1.05, 1.1, Vec2{}, (di * w + dj * w) / 2);
  EXPECT_NEAR(c.force[1], 5.0 * (di * w + dj * w) / 2, 1e-12);
  // Torque on i = -(d_i/2) n x f_s with n x f_s = n_x f_z = f_z > 0: per diameter
  // -(1/2) f_z < 0, opposing the counter-clockwise spin.
  EXPECT_LT(c.torque_per_diameter, 0.0);
  EXPECT_NEAR(c.torque_per_diameter, -0.5 * c.force[1], 1e-15);
}

}  // namespace
}  // namespace granseg
