#include "measure/species_summary.hpp"

#include <cmath>

namespace granseg {
namespace {

double rotational_energy(double w, double inv_inertia) { return 0.5 * w * w / inv_inertia; }
double rotational_energy(const Vec3& w, double inv_inertia) { return 0.5 * norm2(w) / inv_inertia; }

}  // namespace

template <int D>
SpeciesSummary summarise(const State<D>& s) {
  SpeciesSummary out;
  double ke = 0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const auto& r = s.pos[i];
    double rho = 0;
    if constexpr (D == 3) rho = std::hypot(r[0], r[1]);
    if (s.species[i] == Species::large) {
      ++out.large;
      out.com_large_x += r[0];
      out.com_large_z += r[D - 1];
      out.com_large_r += rho;
    } else {
      ++out.small;
      out.com_small_x += r[0];
      out.com_small_z += r[D - 1];
      out.com_small_r += rho;
    }
    ke += 0.5 * norm2(s.vel[i]) / s.inv_mass[i] + rotational_energy(s.spin[i], s.inv_inertia[i]);
  }
  auto mean = [](double sum, std::size_t n) { return n ? sum / static_cast<double>(n) : NAN; };
  out.com_large_x = mean(out.com_large_x, out.large);
  out.com_large_z = mean(out.com_large_z, out.large);
  out.com_large_r = mean(out.com_large_r, out.large);
  out.com_small_x = mean(out.com_small_x, out.small);
  out.com_small_z = mean(out.com_small_z, out.small);
  out.com_small_r = mean(out.com_small_r, out.small);
  out.kinetic_energy = mean(ke, s.size());
  return out;
}

template SpeciesSummary summarise<2>(const State<2>&);
template SpeciesSummary summarise<3>(const State<3>&);

}  // namespace granseg
