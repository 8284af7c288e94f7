#include "engine/reference_forces.hpp"

#include <cmath>

#include "engine/overlap.hpp"
#include "engine/pair_staging.hpp"
#include "model/base_partner.hpp"
#include "model/external_force.hpp"

namespace granseg {
namespace {

// Adds the contact of grain i with one partner to f and tq when it is in range.
template <int D, class Law>
void add_contact(const Law& law, const DampingParams& damp, const Vec<D>& d, double r2, double sigma, double range2,
                 const Vec<D>& v_ij, const Spin<D>& spin_half, double diameter_i, Vec<D>& f, Spin<D>& tq,
                 double& max_overlap) {
  if (r2 >= range2) return;
  const double r = std::sqrt(r2);
  const ContactForce<D> c = contact_force(law, damp, d * (1.0 / r), r, sigma, v_ij, spin_half);
  f += c.force;
  tq += c.torque_per_diameter * diameter_i;
  note_overlap(r, sigma, max_overlap);
}

}  // namespace

template <int D>
double reference_forces(State<D>& s, const EngineParams<D>& p) {
  const std::size_t n = s.size();
  const double zb = p.base.offset(s.time);
  const double vb = p.base.velocity(s.time);
  const double cf = cutoff_factor(p.law);
  const double drag = s.time < 0.0 ? p.settle_drag : 0.0;
  double overlap = 0;
  auto kernel = [&](const auto& law, const auto& map) {
    for (std::size_t i = 0; i < n; ++i) {
      Vec<D> f = gravity_and_drag(p.g, s.inv_mass[i], s.vel[i], drag);
      Spin<D> tq{};
      const double di = s.diameter[i];
      for (std::size_t j = 0; j < n; ++j) {
        if (j == i) continue;
        const Vec<D> d = p.container.separation(s.pos[i], s.pos[j]);
        const double sigma = 0.5 * (di + s.diameter[j]);
        add_contact<D>(law, p.damping, d, norm2(d), sigma, range_squared(cf, sigma), s.vel[i] - s.vel[j],
                       (s.spin[i] * di + s.spin[j] * s.diameter[j]) * 0.5, di, f, tq, overlap);
      }
      const Vec<2> q = map.profile(s.pos[i], zb);
      const BasePartner<D> bp = base_partner(s.vel[i], s.spin[i], di, p.base.diameter, vb);
      for (std::size_t b = 0; b < p.base.size(); ++b) {
        double r2;
        const Vec<D> d = base_separation(map, s.pos[i], q, p.base.s[b], p.base.z[b], r2);
        add_contact<D>(law, p.damping, d, r2, bp.sigma, range_squared(cf, bp.sigma), bp.v_ij, bp.spin_half, di, f,
                       tq, overlap);
      }
      s.force[i] = f;
      s.torque[i] = tq;
    }
  };
  std::visit([&](const auto& law) { with_base_map<D>(p.mapping, p.base_period, [&](const auto map) { kernel(law, map); }); },
             p.law);
  return overlap;
}

template double reference_forces<2>(State<2>&, const EngineParams<2>&);
template double reference_forces<3>(State<3>&, const EngineParams<3>&);

}  // namespace granseg
