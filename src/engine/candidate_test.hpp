#pragma once
// The neighbour-list build's inner test: which grains of one run of cell-grid slots are
// a row's partners (a higher index, and within reach: the interaction range plus the
// skin), the largest part of a list build. With AVX-512 it takes eight candidates to an
// instruction, with AVX2 four. All versions make the same decisions from the same IEEE
// operations in the same order (no fused multiply-adds: the build has -ffp-contract=off),
// so the lists do not depend on which one the machine runs.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

#if defined(__AVX512F__) && defined(__AVX512VL__)
#include <immintrin.h>
#define GRANSEG_CANDIDATES_AVX512 1
#elif defined(__AVX2__)
#include "engine/avx2_lanes.hpp"
#define GRANSEG_CANDIDATES_AVX2 1
#endif

#include "geometry/container.hpp"
#include "model/vec.hpp"

namespace granseg {

// The grains in the grid's binned order, one column per quantity (a run of cells is
// one stretch of each column).
template <int D>
struct SlotColumns {
  std::vector<double> r[D], d;
  std::vector<std::uint32_t> index;
  void resize(std::size_t n) {
    for (auto& c : r) c.resize(n);
    d.resize(n);
    index.resize(n);
  }
};

// Row i's grain, the reach and the box (for the minimum image along periodic axes).
template <int D>
struct CandidateQuery {
  Vec<D> r;
  double d = 0;
  std::uint32_t i = 0;
  double half_cf = 0, skin = 0;  // reach = half_cf (d_i + d_j) + skin
  const Container<D>* box = nullptr;
};

// The room past the last written entry that candidates() may write into.
inline constexpr std::size_t kCandidateSlack = 8;

// The reference version, one candidate at a time: writes each candidate and advances
// only for a partner (a branch on the test would mispredict about as often as not).
template <int D>
std::size_t candidates_scalar(const SlotColumns<D>& s, std::uint32_t k0, std::uint32_t k1,
                              const CandidateQuery<D>& q, std::uint32_t* out) {
  std::size_t count = 0;
  for (std::uint32_t k = k0; k < k1; ++k) {
    Vec<D> rk;
    for (int a = 0; a < D; ++a) rk[a] = s.r[a][k];
    const double r2 = norm2(q.box->separation(q.r, rk));
    const double reach = q.half_cf * (q.d + s.d[k]) + q.skin;
    out[count] = s.index[k];
    count += static_cast<std::size_t>(s.index[k] > q.i) & static_cast<std::size_t>(r2 < reach * reach);
  }
  return count;
}

// Writes the partners among slots [k0, k1) to out in slot order and returns how many;
// out needs room for k1 - k0 + kCandidateSlack entries.
template <int D>
std::size_t candidates(const SlotColumns<D>& s, std::uint32_t k0, std::uint32_t k1, const CandidateQuery<D>& q,
                       std::uint32_t* out) {
#ifdef GRANSEG_CANDIDATES_AVX512
  std::size_t count = 0;
  const __m512d half_cf = _mm512_set1_pd(q.half_cf), di = _mm512_set1_pd(q.d), skin = _mm512_set1_pd(q.skin);
  const __m256i i = _mm256_set1_epi32(static_cast<int>(q.i));
  for (std::uint32_t k = k0; k < k1; k += 8) {
    const std::uint32_t left = k1 - k;
    const __mmask8 live = left >= 8 ? __mmask8(0xff) : static_cast<__mmask8>((1u << left) - 1u);
    __m512d r2;
    for (int a = 0; a < D; ++a) {
      __m512d x = _mm512_sub_pd(_mm512_set1_pd(q.r[a]), _mm512_maskz_loadu_pd(live, s.r[a].data() + k));
      if (q.box->periodic(a)) {  // the minimum image, as Container::separation takes it
        const double length = q.box->length(a);
        const __m512d L = _mm512_set1_pd(length), half = _mm512_set1_pd(0.5 * length);
        const __mmask8 above = _mm512_cmp_pd_mask(x, half, _CMP_GT_OQ);
        const __mmask8 below = static_cast<__mmask8>(_mm512_cmp_pd_mask(x, _mm512_sub_pd(_mm512_setzero_pd(), half),
                                                                        _CMP_LT_OQ) & ~above);
        x = _mm512_mask_sub_pd(x, above, x, L);
        x = _mm512_mask_add_pd(x, below, x, L);
      }
      r2 = a == 0 ? _mm512_mul_pd(x, x) : _mm512_add_pd(r2, _mm512_mul_pd(x, x));  // as norm2 sums
    }
    const __m512d reach = _mm512_add_pd(_mm512_mul_pd(half_cf, _mm512_add_pd(di, _mm512_maskz_loadu_pd(live, s.d.data() + k))), skin);
    const __mmask8 near = static_cast<__mmask8>(_mm512_cmp_pd_mask(r2, _mm512_mul_pd(reach, reach), _CMP_LT_OQ) & live);
    const __m256i j = _mm256_maskz_loadu_epi32(live, s.index.data() + k);
    const __mmask8 keep = _mm256_mask_cmpgt_epu32_mask(near, j, i);
    // The register form of the compress, then a plain store: the form that stores to
    // memory is microcoded on AMD Zen 4 (published instruction tables; not timed here).
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(out + count), _mm256_maskz_compress_epi32(keep, j));
    count += static_cast<std::size_t>(__builtin_popcount(keep));
  }
  return count;
#elif defined(GRANSEG_CANDIDATES_AVX2)
  // AVX2 has no compress: the kept lanes' indices are moved to the front (avx2_lanes.hpp).
  std::size_t count = 0;
  const __m256d half_cf = _mm256_set1_pd(q.half_cf), di = _mm256_set1_pd(q.d), skin = _mm256_set1_pd(q.skin);
  const __m128i sign = _mm_set1_epi32(static_cast<int>(0x80000000u));  // unsigned order as signed
  const __m128i i = _mm_xor_si128(_mm_set1_epi32(static_cast<int>(q.i)), sign);
  for (std::uint32_t k = k0; k < k1; k += 4) {
    const std::uint32_t left = k1 - k;
    const __m128i live32 = _mm_cmpgt_epi32(_mm_set1_epi32(static_cast<int>(std::min(left, 4u))), _mm_setr_epi32(0, 1, 2, 3));
    const __m256i live64 = _mm256_cvtepi32_epi64(live32);
    __m256d r2;
    for (int a = 0; a < D; ++a) {
      __m256d x = _mm256_sub_pd(_mm256_set1_pd(q.r[a]), _mm256_maskload_pd(s.r[a].data() + k, live64));
      if (q.box->periodic(a)) x = avx2::minimum_image(x, q.box->length(a));  // as Container::separation takes it
      r2 = a == 0 ? _mm256_mul_pd(x, x) : _mm256_add_pd(r2, _mm256_mul_pd(x, x));  // as norm2 sums
    }
    const __m256d reach = _mm256_add_pd(_mm256_mul_pd(half_cf, _mm256_add_pd(di, _mm256_maskload_pd(s.d.data() + k, live64))), skin);
    const int near = _mm256_movemask_pd(_mm256_cmp_pd(r2, _mm256_mul_pd(reach, reach), _CMP_LT_OQ));
    const __m128i j = _mm_maskload_epi32(reinterpret_cast<const int*>(s.index.data() + k), live32);
    const int higher = _mm_movemask_ps(_mm_castsi128_ps(_mm_cmpgt_epi32(_mm_xor_si128(j, sign), i)));
    const int keep = near & higher & _mm_movemask_ps(_mm_castsi128_ps(live32));
    avx2::store_front(out + count, j, keep);
    count += static_cast<std::size_t>(__builtin_popcount(static_cast<unsigned>(keep)));
  }
  return count;
#else
  return candidates_scalar(s, k0, k1, q, out);
#endif
}

}  // namespace granseg
