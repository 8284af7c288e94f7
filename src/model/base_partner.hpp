#pragma once
// A base grain as grain i's contact partner: it moves with the base's velocity vb (along
// z), does not spin and has infinite mass, so the contact is the grain-grain formula with
// those values and only grain i accelerated. What does not depend on which base grain.
#include "model/vec.hpp"

namespace granseg {

template <int D>
struct BasePartner {
  Vec<D> v_ij;        // v_i - the base velocity
  Spin<D> spin_half;  // (sigma_i w_i + 0) / 2
  double sigma;       // mean diameter of grain and base grain
};

template <int D>
[[gnu::always_inline]] inline BasePartner<D> base_partner(const Vec<D>& v_i, const Spin<D>& w_i, double d_i,
                                                          double d_b, double vb) {
  BasePartner<D> out{v_i, w_i * (0.5 * d_i), 0.5 * (d_i + d_b)};
  out.v_ij[D - 1] -= vb;
  return out;
}

}  // namespace granseg
