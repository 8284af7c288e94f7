#pragma once
// The force on a grain from outside its contacts: gravity, and while the bed settles the
// optional viscous drag that lets soft springs settle without grains driving through
// each other.
#include "model/vec.hpp"

namespace granseg {

// Gravity g (downwards along z) on a grain of inverse mass inv_mass, plus the drag
// -drag m v (drag = 0: none).
template <int D>
[[gnu::always_inline]] inline Vec<D> gravity_and_drag(double g, double inv_mass, const Vec<D>& v, double drag) {
  Vec<D> f{};
  f[D - 1] = -g / inv_mass;
  if (drag > 0.0) f -= v * (drag / inv_mass);
  return f;
}

}  // namespace granseg
