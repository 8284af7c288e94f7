#pragma once
// Normal repulsion laws: the magnitude F(r) >= 0 of the repulsive force between two
// grains whose centres are r apart and whose mean diameter is sigma. Pure functions
// of (r, sigma); the loops that apply them live in engine/.
#include <cmath>
#include <concepts>
#include <variant>

namespace granseg {

// A law gives its range, its force, and its stiffness: the effective spring constant
// k_eff of a contact of two grains of diameter sigma, from which the contact lasts about
// pi / sqrt(k_eff / m_eff) (the time-step check).
template <class L>
concept NormalLaw = requires(const L& law, double r, double sigma) {
  { law.cutoff_factor() } -> std::convertible_to<double>;  // range = cutoff_factor * sigma
  { law.magnitude(r, sigma) } -> std::convertible_to<double>;
  { law.contact_stiffness(sigma) } -> std::convertible_to<double>;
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
  // The curvature of 4 eps [(s/r)^12 - (s/r)^6] at r = sigma.
  double contact_stiffness(double sigma) const { return 456.0 * epsilon / (sigma * sigma); }
};

// Linear spring on the overlap: F = k (sigma - r) for r < sigma.
struct LinearLaw {
  double stiffness = 100.0;
  constexpr double cutoff_factor() const { return 1.0; }
  double magnitude(double r, double sigma) const { return stiffness * (sigma - r); }
  double contact_stiffness(double /*sigma*/) const { return stiffness; }
};

// Hertzian contact: F = k (sigma - r)^(3/2) for r < sigma.
struct HertzLaw {
  double stiffness = 100.0;
  constexpr double cutoff_factor() const { return 1.0; }
  double magnitude(double r, double sigma) const {
    const double overlap = sigma - r;
    return stiffness * overlap * std::sqrt(overlap);
  }
  // The tangent dF/d(overlap) at an overlap of a tenth of sigma.
  double contact_stiffness(double sigma) const { return 1.5 * stiffness * std::sqrt(0.1 * sigma); }
};

static_assert(NormalLaw<WcaLaw> && NormalLaw<LinearLaw> && NormalLaw<HertzLaw>);

// Every law, for the engine to hold one of them (its force loops are compiled for each).
using AnyLaw = std::variant<WcaLaw, LinearLaw, HertzLaw>;

inline double cutoff_factor(const AnyLaw& law) {
  return std::visit([](const auto& l) { return l.cutoff_factor(); }, law);
}

}  // namespace granseg
