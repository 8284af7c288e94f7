#include "measure/observers.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "core/random.hpp"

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
      out.com_large_x += r[0]; out.com_large_z += r[D - 1]; out.com_large_r += rho;
    } else {
      ++out.small;
      out.com_small_x += r[0]; out.com_small_z += r[D - 1]; out.com_small_r += rho;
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

double ProfileAccumulator::measure(int b) const {
  const double w = (hi - lo) / bins;
  if (!radial) return w * depth;
  const double r0 = lo + b * w, r1 = r0 + w;
  return std::numbers::pi * (r1 * r1 - r0 * r0);
}

template <int D>
void ProfileAccumulator::sample(const State<D>& s) {
  const double scale = bins / (hi - lo);
  for (std::size_t i = 0; i < s.size(); ++i) {
    double x = s.pos[i][0];
    if constexpr (D == 3) if (radial) x = std::hypot(s.pos[i][0], s.pos[i][1]);
    const int b = std::clamp(static_cast<int>(std::floor((x - lo) * scale)), 0, bins - 1);
    (s.species[i] == Species::large ? large : small)[static_cast<std::size_t>(b)] += 1.0;
  }
  ++samples;
}

template <int D>
void FlowAccumulator::sample(const State<D>& s) {
  for (std::size_t i = 0; i < s.size(); ++i) {
    const int b = static_cast<int>(std::floor((s.pos[i][D - 1] - z0) / bin));
    if (b < 0 || b >= bins) continue;
    double v = s.vel[i][0];
    if constexpr (D == 3) {
      if (radial) {
        const double rho = std::hypot(s.pos[i][0], s.pos[i][1]);
        v = rho > 0 ? (s.vel[i][0] * s.pos[i][0] + s.vel[i][1] * s.pos[i][1]) / rho : 0.0;
      }
    }
    sum_v[static_cast<std::size_t>(b)] += v;
    count[static_cast<std::size_t>(b)] += 1.0;
  }
}

bool is_tracked(std::uint64_t seed, std::uint64_t id, double fraction) {
  return uniform(seed, Stream::tracking, id) < fraction;
}

template SpeciesSummary summarise<2>(const State<2>&);
template SpeciesSummary summarise<3>(const State<3>&);
template void ProfileAccumulator::sample<2>(const State<2>&);
template void ProfileAccumulator::sample<3>(const State<3>&);
template void FlowAccumulator::sample<2>(const State<2>&);
template void FlowAccumulator::sample<3>(const State<3>&);

}  // namespace granseg
