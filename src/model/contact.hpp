#pragma once
// One contact between grain i and a partner j (another grain, or a base grain of
// infinite mass that does not spin). The geometry is computed by the caller; this
// function turns it into the force on i and the torque on i, following MODEL.md:
//   f_r = F(r) n,  f_n = -gamma_n (v_ij . n) n,
//   f_s = -min(mu |f_r + f_n|, gamma_s |v_s|) v_s / |v_s|,
// with v_s the transverse part of the surfaces' relative velocity at the contact.
// Written so that swapping i and j negates every input exactly and therefore the
// output exactly: the pair forces are equal and opposite to the last bit.
#include <algorithm>
#include <cmath>
#include <limits>

#include "model/normal_laws.hpp"
#include "model/vec.hpp"

namespace granseg {

struct DampingParams {
  double gamma_n = 5.0;
  double gamma_s = 5.0;
  double mu = 0.5;
  bool transverse = true;
};

template <int D>
struct ContactForce {
  Vec<D> force;       // on grain i
  Spin<D> torque_per_diameter;  // torque on i is diameter_i * this; on j, diameter_j * this
};

// The normal part alone, f_r + f_n (all of the force when the transverse force is
// off, as in the paper's 3D run: then no torques arise).
template <NormalLaw Law, int D>
[[gnu::always_inline]] inline double normal_force(const Law& law, const DampingParams& p, const Vec<D>& n, double r,
                                                  double sigma, const Vec<D>& v_ij) {
  return law.magnitude(r, sigma) - p.gamma_n * dot(v_ij, n);
}

// n: unit vector from j to i; r: centre distance (< range); sigma: mean diameter;
// v_ij = v_i - v_j; spin_half = (sigma_i w_i + sigma_j w_j) / 2.
template <NormalLaw Law, int D>
[[gnu::always_inline]] inline ContactForce<D> contact_force(const Law& law, const DampingParams& p, const Vec<D>& n,
                                     double r, double sigma, const Vec<D>& v_ij,
                                     const Spin<D>& spin_half) {
  const double normal = normal_force(law, p, n, r, sigma, v_ij);
  ContactForce<D> out{n * normal, {}};
  if (!p.transverse) return out;
  if constexpr (D == 2) {
    // In the plane the transverse direction is t = (-n_y, n_x) and spin_cross(w, n) =
    // w t, so v_s = (u.t) t with u.t = v_ij.t - spin_half and |v_s| = |u.t|: the force
    // needs no root and no division (nor a test for a zero speed: then it is a signed
    // zero), and the torque per diameter, -n x f_s / 2, is copysign(magnitude, u.t) / 2.
    // Swapping i and j negates t and v_ij and keeps u.t.
    const Vec<2> t{{-n[1], n[0]}};
    const double ut = dot(v_ij, t) - spin_half;
    const double magnitude = std::min(p.mu * std::abs(normal), p.gamma_s * std::abs(ut));
    const double signed_magnitude = std::copysign(magnitude, ut);
    out.force -= t * signed_magnitude;
    out.torque_per_diameter = 0.5 * signed_magnitude;
    return out;
  }
  const Vec<D> u = v_ij - spin_cross(spin_half, n);
  const Vec<D> v_s = u - n * dot(u, n);
  const double speed = norm(v_s);
  // Without a branch (so that loops over contacts vectorise): a positive speed is never
  // below the smallest positive double, so only a zero speed changes, into one where
  // the magnitude is zero, and so is f_s (a zero of either sign adds nothing to a sum).
  const double magnitude = std::min(p.mu * std::abs(normal), p.gamma_s * speed);
  const Vec<D> f_s = v_s * (-magnitude / std::max(speed, std::numeric_limits<double>::denorm_min()));
  out.force += f_s;
  out.torque_per_diameter = cross(n, f_s) * -0.5;
  return out;
}

}  // namespace granseg
