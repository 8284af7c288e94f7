#pragma once
// What the AVX2 kernels (the list build's candidate test, the force sweep's pair staging)
// share: AVX2 has no compress instruction, so a kernel that keeps some of four lanes moves
// them to the front with a permute looked up from the 4-bit mask of kept lanes; and the
// minimum image along a periodic axis, in the same IEEE operations as
// Container::Axis::minimum_image, so that vector and scalar code agree to the bit.
#if defined(__AVX2__)
#include <immintrin.h>

#include <array>
#include <cstdint>

namespace granseg::avx2 {

// kFront32[mask]: the 32-bit lanes of mask in ascending order, then zeros
// (for _mm_permutevar_ps); kFront64[mask]: the same for 64-bit lanes, as pairs of 32-bit
// lanes (for _mm256_permutevar8x32_ps).
struct FrontTables {
  alignas(32) std::int32_t lanes64[16][8]{};
  alignas(16) std::int32_t lanes32[16][4]{};
};
inline constexpr FrontTables kFront = [] {
  FrontTables t;
  for (int mask = 0; mask < 16; ++mask) {
    int n = 0;
    for (int lane = 0; lane < 4; ++lane) {
      if ((mask >> lane & 1) == 0) continue;
      t.lanes32[mask][n] = lane;
      t.lanes64[mask][2 * n] = 2 * lane;
      t.lanes64[mask][2 * n + 1] = 2 * lane + 1;
      ++n;
    }
  }
  return t;
}();

// Stores the kept 32-bit lanes of x (mask keep) to out, in order; writes four entries.
[[gnu::always_inline]] inline void store_front(std::uint32_t* out, __m128i x, int keep) {
  const __m128i front = _mm_load_si128(reinterpret_cast<const __m128i*>(kFront.lanes32[keep]));
  _mm_storeu_si128(reinterpret_cast<__m128i*>(out), _mm_castps_si128(_mm_permutevar_ps(_mm_castsi128_ps(x), front)));
}

// Stores the kept 64-bit lanes of x (mask keep) to out, in order; writes four entries.
[[gnu::always_inline]] inline void store_front(double* out, __m256d x, int keep) {
  const __m256i front = _mm256_load_si256(reinterpret_cast<const __m256i*>(kFront.lanes64[keep]));
  _mm256_storeu_pd(out, _mm256_castps_pd(_mm256_permutevar8x32_ps(_mm256_castpd_ps(x), front)));
}

// The minimum image of separations x along an axis of period length.
[[gnu::always_inline]] inline __m256d minimum_image(__m256d x, double length) {
  const __m256d L = _mm256_set1_pd(length), half = _mm256_set1_pd(0.5 * length);
  const __m256d above = _mm256_cmp_pd(x, half, _CMP_GT_OQ);
  const __m256d below = _mm256_andnot_pd(above, _mm256_cmp_pd(x, _mm256_sub_pd(_mm256_setzero_pd(), half), _CMP_LT_OQ));
  x = _mm256_blendv_pd(x, _mm256_sub_pd(x, L), above);
  return _mm256_blendv_pd(x, _mm256_add_pd(x, L), below);
}

}  // namespace granseg::avx2
#endif
