#pragma once
// The force sweep's pair staging (stage_pairs): for a run of list slots, each pair's
// separation, r^2 and mean diameter, kept (moved to the front of the staging columns)
// where the pair is in range and not a crossing pair. This loop is a large share of a 2D
// step, so 2D has an AVX2 version that takes four slots at a time. Both make the same
// decisions and write the same values from the same IEEE operations (no fused
// multiply-adds: the build has -ffp-contract=off).
#include <cstddef>
#include <cstdint>

#include "geometry/container.hpp"
#include "model/vec.hpp"

#if defined(__AVX2__)
#include "engine/avx2_lanes.hpp"
#define GRANSEG_STAGING_AVX2 1
#endif

namespace granseg {

// A list slot's owner entry: the row's grain, with kSlotCrossing set on a crossing pair
// (its force is computed elsewhere).
inline constexpr std::uint32_t kSlotCrossing = 0x80000000u, kSlotOwnerMask = 0x7fffffffu;

// Where the staged values go: column c is entries c * stride .. of one buffer (one
// pointer reaches all columns: a pointer each spilled registers in the staging loop).
struct StagingLayout {
  std::size_t stride;
  int d, v, spin_half;  // the first column of the separation, v_i - v_j (D each), the spins' half sum
  int r2, sigma;        // r^2, the mean diameter
};

// The room past the returned count that the staging may write into.
inline constexpr std::size_t kStagingSlack = 4;

// A pair's interaction range, squared, from its mean diameter sigma: one expression
// for the force loop and for the lists' completeness check, which must agree to the bit.
[[gnu::always_inline]] inline double range_squared(double cf, double sigma) {
  const double range = cf * sigma;
  return range * range;
}

// The reference version, one slot at a time, appending to the first m staged entries:
// writes each slot and advances only for a kept pair (a branch on the range test
// mispredicts often). Returns the new count.
template <StagingLayout L, bool Periodic, int D>
std::uint32_t stage_slots_scalar(std::uint32_t p, std::uint32_t p_end, const std::uint32_t* owner,
                                 const std::uint32_t* nbr, const Vec<D>* pos, const double* diam, double cf,
                                 const Container<D>& box, std::uint32_t* si, std::uint32_t* sj, double* sc,
                                 std::uint32_t m = 0) {
  for (; p < p_end; ++p) {
    const std::uint32_t o = owner[p];
    const std::uint32_t i = o & kSlotOwnerMask, j = nbr[p];
    Vec<D> d;
    if constexpr (Periodic) d = box.separation(pos[i], pos[j]);
    else d = pos[i] - pos[j];
    const double sigma = 0.5 * (diam[i] + diam[j]);
    const double r2 = norm2(d);
    const bool keep = (r2 < range_squared(cf, sigma)) & ((o & kSlotCrossing) == 0);
    si[m] = i;
    sj[m] = j;
    for (int a = 0; a < D; ++a) sc[(L.d + a) * L.stride + m] = d[a];
    sc[L.r2 * L.stride + m] = r2;
    sc[L.sigma * L.stride + m] = sigma;
    m += keep ? 1 : 0;
  }
  return m;
}

// Stages slots [p, p_end) from the first staged entry on and returns how many are kept.
// The entries from the count to kStagingSlack past it are left undefined.
template <StagingLayout L, bool Periodic, int D>
std::uint32_t stage_slots(std::uint32_t p, std::uint32_t p_end, const std::uint32_t* owner, const std::uint32_t* nbr,
                          const Vec<D>* pos, const double* diam, double cf, const Container<D>& box,
                          std::uint32_t* si, std::uint32_t* sj, double* sc) {
#ifdef GRANSEG_STAGING_AVX2
  if constexpr (D == 2) {
    const double* const xy = pos[0].c;  // x, y of grain k at 2k, 2k + 1
    // Grains a and b's positions in the low and high halves of one register.
    auto both = [xy](std::uint32_t a, std::uint32_t b) __attribute__((always_inline)) {
      return _mm256_insertf128_pd(_mm256_castpd128_pd256(_mm_loadu_pd(xy + 2 * a)), _mm_loadu_pd(xy + 2 * b), 1);
    };
    const __m256d half = _mm256_set1_pd(0.5), cf4 = _mm256_set1_pd(cf);
    const __m128i owner_mask = _mm_set1_epi32(static_cast<int>(kSlotOwnerMask));
    std::uint32_t m = 0;
    for (; p + 4 <= p_end; p += 4) {
      const __m128i o = _mm_loadu_si128(reinterpret_cast<const __m128i*>(owner + p));
      const __m128i j = _mm_loadu_si128(reinterpret_cast<const __m128i*>(nbr + p));
      const __m128i i = _mm_and_si128(o, owner_mask);
      const std::uint32_t i0 = owner[p] & kSlotOwnerMask, i1 = owner[p + 1] & kSlotOwnerMask;
      const std::uint32_t i2 = owner[p + 2] & kSlotOwnerMask, i3 = owner[p + 3] & kSlotOwnerMask;
      const std::uint32_t j0 = nbr[p], j1 = nbr[p + 1], j2 = nbr[p + 2], j3 = nbr[p + 3];
      // Slots 0 and 2, 1 and 3 side by side: the unpacks then give x and y in slot order.
      const __m256d d02 = _mm256_sub_pd(both(i0, i2), both(j0, j2));
      const __m256d d13 = _mm256_sub_pd(both(i1, i3), both(j1, j3));
      __m256d dx = _mm256_unpacklo_pd(d02, d13), dy = _mm256_unpackhi_pd(d02, d13);
      if constexpr (Periodic) {
        if (box.periodic(0)) dx = avx2::minimum_image(dx, box.length(0));
        if (box.periodic(1)) dy = avx2::minimum_image(dy, box.length(1));
      }
      const __m256d di = _mm256_setr_pd(diam[i0], diam[i1], diam[i2], diam[i3]);
      const __m256d dj = _mm256_setr_pd(diam[j0], diam[j1], diam[j2], diam[j3]);
      const __m256d sigma = _mm256_mul_pd(half, _mm256_add_pd(di, dj));
      const __m256d r2 = _mm256_add_pd(_mm256_mul_pd(dx, dx), _mm256_mul_pd(dy, dy));  // as norm2 sums
      const __m256d range = _mm256_mul_pd(cf4, sigma);
      const int in_range = _mm256_movemask_pd(_mm256_cmp_pd(r2, _mm256_mul_pd(range, range), _CMP_LT_OQ));
      const int keep = in_range & ~_mm_movemask_ps(_mm_castsi128_ps(o)) & 0xf;  // the sign bit is kSlotCrossing
      avx2::store_front(si + m, i, keep);
      avx2::store_front(sj + m, j, keep);
      avx2::store_front(sc + L.d * L.stride + m, dx, keep);
      avx2::store_front(sc + (L.d + 1) * L.stride + m, dy, keep);
      avx2::store_front(sc + L.r2 * L.stride + m, r2, keep);
      avx2::store_front(sc + L.sigma * L.stride + m, sigma, keep);
      m += static_cast<std::uint32_t>(__builtin_popcount(static_cast<unsigned>(keep)));
    }
    return stage_slots_scalar<L, Periodic>(p, p_end, owner, nbr, pos, diam, cf, box, si, sj, sc, m);
  }
#endif
  return stage_slots_scalar<L, Periodic>(p, p_end, owner, nbr, pos, diam, cf, box, si, sj, sc);
}

// The staged pairs' relative velocities v_i - v_j and, with transverse forces (Tr), the
// spins' half sum (spin_i d_i + spin_j d_j) / 2, for entries [0, m): a loop of its own,
// which carries no count from one pair to the next, unlike the staging loop. GCC leaves
// it scalar (it would need gathers).
template <StagingLayout L, bool Tr, int D>
void stage_motion(std::uint32_t m, const std::uint32_t* si, const std::uint32_t* sj, const Vec<D>* vel,
                  const Spin<D>* spin, const double* diam, double* sc) {
  for (std::uint32_t k = 0; k < m; ++k) {
    const std::uint32_t i = si[k], j = sj[k];
    const Vec<D> v_ij = vel[i] - vel[j];
    for (int a = 0; a < D; ++a) sc[(L.v + a) * L.stride + k] = v_ij[a];
    if constexpr (Tr) {
      const Spin<D> spin_half = (spin[i] * diam[i] + spin[j] * diam[j]) * 0.5;
      if constexpr (D == 2) sc[L.spin_half * L.stride + k] = spin_half;
      else for (int a = 0; a < 3; ++a) sc[(L.spin_half + a) * L.stride + k] = spin_half[a];
    }
  }
}

// Stages the in-range pairs of list slots [p, p_end) and their motion (the two loops
// above) and returns how many there are. A function of its own: inlined into the force
// sweep's body, the same loops run slower.
template <StagingLayout L, bool Periodic, bool Tr, int D>
[[gnu::noinline]] std::uint32_t stage_pairs(std::uint32_t p, std::uint32_t p_end, const std::uint32_t* owner,
                                            const std::uint32_t* nbr, const Vec<D>* pos, const Vec<D>* vel,
                                            const Spin<D>* spin, const double* diam, double cf,
                                            const Container<D>& box, std::uint32_t* si, std::uint32_t* sj,
                                            double* sc) {
  const std::uint32_t m = stage_slots<L, Periodic>(p, p_end, owner, nbr, pos, diam, cf, box, si, sj, sc);
  stage_motion<L, Tr>(m, si, sj, vel, spin, diam, sc);
  return m;
}

}  // namespace granseg
