#pragma once
// Normal repulsion laws: the magnitude F(r) >= 0 of the repulsive force between two
// grains whose centres are r apart and whose mean diameter is sigma. Pure functions
// of (r, sigma); the loops that apply them live in engine/.
#include <cmath>
#include <concepts>

namespace granseg {

template <class L>
concept NormalLaw = requires(const L& law, double r, double sigma) {
  { law.cutoff_factor() } -> std::convertible_to<double>;  // range = cutoff_factor * sigma
  { law.magnitude(r, sigma) } -> std::convertible_to<double>;
};

// Truncated, shifted-free Lennard-Jones repulsion (WCA), the paper's law:
// F = (48 eps / r) [(sigma/r)^12 - (1/2)(sigma/r)^6] for r < 2^(1/6) sigma.
struct WcaLaw {
  double epsilon = 1.0;
  static constexpr double kCutoff = 1.122462048309373;  // 2^(1/6)
  constexpr double cutoff_factor() const { return kCutoff; }
  double magnitude(double r, double sigma) const {
    const double s2 = sigma * sigma / (r * r);
    const double s6 = s2 * s2 * s2;
    return 48.0 * epsilon / r * s6 * (s6 - 0.5);
  }
};

// Linear spring on the overlap: F = k (sigma - r) for r < sigma.
struct LinearLaw {
  double stiffness = 100.0;
  constexpr double cutoff_factor() const { return 1.0; }
  double magnitude(double r, double sigma) const { return stiffness * (sigma - r); }
};

// Hertzian contact: F = k (sigma - r)^(3/2) for r < sigma.
struct HertzLaw {
  double stiffness = 100.0;
  constexpr double cutoff_factor() const { return 1.0; }
  double magnitude(double r, double sigma) const {
    const double overlap = sigma - r;
    return stiffness * overlap * std::sqrt(overlap);
  }
};

static_assert(NormalLaw<WcaLaw> && NormalLaw<LinearLaw> && NormalLaw<HertzLaw>);

}  // namespace granseg
