#pragma once
// What the engine tests share: boxes, bit-for-bit comparisons of numbers and a scope
// that runs on one thread.
#include <omp.h>

#include <cstring>
#include <numbers>

#include "engine/engine_params.hpp"
#include "geometry/container.hpp"
#include "model/vec.hpp"

namespace granseg::testing {

inline constexpr double kPi = std::numbers::pi;

// A box with the same boundary kind on every axis.
template <int D>
Container<D> make_box(const double (&lo)[D], const double (&hi)[D], const Boundary (&kind)[D]) {
  Container<D> c;
  for (int a = 0; a < D; ++a) {
    c.lo[a] = lo[a];
    c.hi[a] = hi[a];
    c.kind[a] = kind[a];
  }
  return c;
}

inline bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }
template <int D>
bool same_bits(const Vec<D>& a, const Vec<D>& b) {
  for (int k = 0; k < D; ++k)
    if (!same_bits(a[k], b[k])) return false;
  return true;
}

// Engine parameters with a law, damping and time step, no gravity, for unit grains.
template <int D>
EngineParams<D> bare_params(AnyLaw law, DampingParams damping, double dt) {
  EngineParams<D> p;
  p.law = law;
  p.damping = damping;
  p.g = 0.0;
  p.dt = dt;
  p.max_diameter = 1.0;
  return p;
}

// Small systems run fastest on one thread (the parallel regions' start-up costs more
// than the work, worse still on a loaded machine); results do not depend on the count.
class OneThread {
 public:
  OneThread() : saved_(omp_get_max_threads()) { omp_set_num_threads(1); }
  ~OneThread() { omp_set_num_threads(saved_); }
  OneThread(const OneThread&) = delete;
  OneThread& operator=(const OneThread&) = delete;

 private:
  int saved_;
};

}  // namespace granseg::testing
