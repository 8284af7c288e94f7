#pragma once
// Counter-based random numbers (Random123 Philox): a number is a pure function of
// (seed, stream, index), so results never depend on thread count, call order or
// where a run was restarted.
#include <Random123/philox.h>

#include <cstdint>

namespace granseg {

enum class Stream : std::uint32_t {
  sizes = 1, species = 2, velocities = 3, tracking = 4, feed = 5, jitter = 6
};

// Four independent uniform doubles in [0, 1) for (seed, stream, index).
struct Uniform4 {
  double u[4];
};

inline Uniform4 uniform4(std::uint64_t seed, Stream stream, std::uint64_t index) {
  using G = r123::Philox4x32;
  G gen;
  const G::key_type key = {{static_cast<std::uint32_t>(seed), static_cast<std::uint32_t>(seed >> 32)}};
  const G::ctr_type ctr = {{static_cast<std::uint32_t>(index), static_cast<std::uint32_t>(index >> 32),
                            static_cast<std::uint32_t>(stream), 0u}};
  const G::ctr_type r = gen(ctr, key);
  Uniform4 out{};
  for (int k = 0; k < 4; ++k) out.u[k] = static_cast<double>(r[k]) * (1.0 / 4294967296.0);
  return out;
}

inline double uniform(std::uint64_t seed, Stream stream, std::uint64_t index) {
  return uniform4(seed, stream, index).u[0];
}

}  // namespace granseg
