#include "engine/force_sweep.hpp"

#include <fmt/format.h>
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <string>
#include <type_traits>

#include "core/errors.hpp"
#include "engine/overlap.hpp"
#include "engine/parallel.hpp"
#include "model/base_partner.hpp"
#include "model/external_force.hpp"

namespace granseg {
namespace {

using Clock = std::chrono::steady_clock;

// A pair in range: the force on i, its torque per diameter and the distance.
template <int D>
struct PairForce {
  Vec<D> f;
  Spin<D> t{};
  double r;
};

// The contact force of a pair at separation d (r2 = |d|^2 < range^2) from v_ij and the
// spins' half sum. damp.transverse must equal Tr, a constant here, so that no test of it
// is left in the force loop to keep the compiler from vectorising it.
template <int D, bool Tr, class Law>
[[gnu::always_inline]] inline PairForce<D> pair_force(const Law& law, const DampingParams& damp, const Vec<D>& d,
                                                      double r2, double sigma, const Vec<D>& v_ij,
                                                      const Spin<D>& spin_half) {
  PairForce<D> out;
  out.r = std::sqrt(r2);
  const Vec<D> unit = d * (1.0 / out.r);
  if constexpr (Tr) {
    // Component by component (a whole-struct copy here keeps GCC from vectorising).
    const ContactForce<D> c = contact_force(law, damp, unit, out.r, sigma, v_ij, spin_half);
    for (int a = 0; a < D; ++a) out.f[a] = c.force[a];
    if constexpr (D == 2) out.t = c.torque_per_diameter;
    else for (int a = 0; a < 3; ++a) out.t[a] = c.torque_per_diameter[a];
  } else {
    const double normal = normal_force(law, damp, unit, out.r, sigma, v_ij);
    for (int a = 0; a < D; ++a) out.f[a] = unit[a] * normal;
  }
  return out;
}

// The arrays one thread's part reads and writes, as raw pointers read once.
template <int D>
struct SweepArrays {
  using LowerCross = typename GrainLists<D>::LowerCross;
  const Vec<D>* pos;
  Vec<D>* vel;
  Spin<D>* spin;
  const double* diam;
  const double* inv_mass;
  const double* inv_inertia;
  Vec<D>* force;
  Spin<D>* torque;
  const std::uint32_t* g_start;
  const std::uint32_t* g_nbr;
  const std::uint32_t* g_owner;
  const std::uint32_t* x_index;
  const LowerCross* lower;
  const std::uint32_t* lower_block;
  const std::uint32_t* block_start;
  Vec<D>* pf;
  Spin<D>* pt;
  const std::uint32_t* b_start;
  const std::uint32_t* b_nbr;
  const std::uint32_t* base_rows_begin;
  const std::uint32_t* base_rows_end;
  const double* base_s;
  const double* base_z;
  double base_d;
};

// The largest overlap of one thread's part, and which contact made it.
struct OverlapWatch {
  double overlap = 0;
  WorstContact worst;
  [[gnu::always_inline]] void note(double r, double sigma, std::uint32_t i, std::uint32_t j, bool base) {
    const double before = overlap;
    note_overlap(r, sigma, overlap);
    if (overlap != before) worst = {overlap, i, j, base};
  }
};

// The crossing pairs into blocks t, t + team, ... from earlier blocks, computed before any
// grain moves by the thread of the higher partner's block, which then says so (ready).
// The lower partners' state was last written on another core: all of it is asked for
// first, so that the transfers overlap.
template <int D, bool Tr, class Law, class Sep>
[[gnu::always_inline]] inline void crossing_pairs(const SweepArrays<D>& A, int t, int team, int blocks, const Law& law,
                                                  const DampingParams& damp, double cf, Sep sep,
                                                  SweepReady* ready, std::uint64_t sweep,
                                                  OverlapWatch& watch) {
  for (int b = t; b < blocks; b += team)
    for (std::uint32_t e = A.lower_block[b]; e < A.lower_block[b + 1]; ++e) {
      const std::uint32_t i = A.lower[e].i;
      __builtin_prefetch(&A.pos[i]);
      __builtin_prefetch(&A.vel[i]);
      __builtin_prefetch(&A.spin[i]);
    }
  for (int b = t; b < blocks; b += team) {
    for (std::uint32_t e = A.lower_block[b]; e < A.lower_block[b + 1]; ++e) {
      const auto x = A.lower[e];
      const std::uint32_t i = x.i, j = x.j;
      const double di = A.diam[i];
      const Vec<D> d = sep(A.pos[i], A.pos[j]);
      const double sigma = 0.5 * (di + A.diam[j]);
      const double r2 = norm2(d);
      PairForce<D> c{};
      if (r2 < range_squared(cf, sigma)) {
        c = pair_force<D, Tr>(law, damp, d, r2, sigma, A.vel[i] - A.vel[j],
                              (A.spin[i] * di + A.spin[j] * A.diam[j]) * 0.5);
        watch.note(c.r, sigma, i, j, false);
      }
      A.pf[x.q] = c.f;
      if constexpr (Tr) A.pt[x.q] = c.t;
    }
    ready[b].sweep.store(sweep, std::memory_order_release);
  }
}

// A block's sums start with gravity (and the settling drag) and the crossing pairs from
// earlier blocks (its grains' first lower partners: they ascend).
template <int D, bool Tr>
[[gnu::always_inline]] inline void start_block(const SweepArrays<D>& A, int b, double g, double drag) {
  for (std::uint32_t i = A.block_start[b]; i < A.block_start[b + 1]; ++i) {
    A.force[i] = gravity_and_drag(g, A.inv_mass[i], A.vel[i], drag);
    A.torque[i] = Spin<D>{};
  }
  for (std::uint32_t e = A.lower_block[b]; e < A.lower_block[b + 1]; ++e) {
    const auto x = A.lower[e];
    A.force[x.j] -= A.pf[x.q];
    if constexpr (Tr) A.torque[x.j] += A.pt[x.q] * A.diam[x.j];
  }
}

// The base contacts of the chunk's rows, from the list of rows that have some (most have
// none), staged after the m entries already there; returns the new count. What a grain's
// contacts share (its profile point: a root for a torus) is worked out once. Each
// candidate writes its separation and r^2 and is kept by the range test; then what the
// row's kept contacts share (the grain, v_i - v_b, the spins' half sum, sigma) is written
// kRowFill entries at a time (the columns have room past kCap; the next row writes over
// the rest).
template <int D, bool Tr, class Map>
[[gnu::always_inline]] inline std::uint32_t stage_base(const SweepArrays<D>& A, const std::uint32_t*& next_row,
                                                       std::uint32_t chunk_hi, std::uint32_t m, const Map& map,
                                                       double zb, double vb, double cf, std::uint32_t* si,
                                                       double* sc) {
  using St = StagedContacts<D>;
  for (; next_row < A.base_rows_end && *next_row < chunk_hi; ++next_row) {
    const std::uint32_t i = *next_row;
    const std::uint32_t kb_lo = A.b_start[i], kb_hi = A.b_start[i + 1];
    const Vec<D> ri = A.pos[i];
    const Vec<2> qi = map.profile(ri, zb);
    const BasePartner<D> bp = base_partner(A.vel[i], A.spin[i], A.diam[i], A.base_d, vb);
    const double range2 = range_squared(cf, bp.sigma);
    const std::uint32_t row_m = m;
    for (std::uint32_t kb = kb_lo; kb < kb_hi; ++kb) {
      const std::uint32_t bk = A.b_nbr[kb];
      double r2;
      const Vec<D> d = base_separation(map, ri, qi, A.base_s[bk], A.base_z[bk], r2);
      for (int a = 0; a < D; ++a) St::column(sc, St::kD + a)[m] = d[a];
      St::column(sc, St::kR2)[m] = r2;
      m += r2 < range2 ? 1 : 0;
    }
    for (std::uint32_t k = row_m; k < m; k += St::kRowFill)
      for (std::uint32_t l = k; l < k + St::kRowFill; ++l) {
        si[l] = i;
        for (int a = 0; a < D; ++a) St::column(sc, St::kV + a)[l] = bp.v_ij[a];
        if constexpr (Tr) St::put_spin(sc, St::kSh, l, bp.spin_half);
        St::column(sc, St::kSigma)[l] = bp.sigma;
      }
  }
  return m;
}

// The forces of the m staged contacts, in one loop with no branch per contact; returns
// whether some contact may overlap more than overlap_so_far (which one is looked up only
// then).
template <int D, bool Tr, class Law>
[[gnu::always_inline]] inline int staged_forces(double* sc, std::uint32_t m, const Law& law, const DampingParams& damp,
                                                double overlap_so_far) {
  using St = StagedContacts<D>;
  auto col = [sc](int c) __attribute__((always_inline)) { return St::column(sc, c); };
  int deeper = 0;
#pragma GCC ivdep
  for (std::uint32_t k = 0; k < m; ++k) {
    Vec<D> d, v;
    for (int a = 0; a < D; ++a) {
      d[a] = col(St::kD + a)[k];
      v[a] = col(St::kV + a)[k];
    }
    Spin<D> spin_half{};
    if constexpr (Tr) spin_half = St::spin_at(sc, St::kSh, k);
    const double sigma = col(St::kSigma)[k];
    const PairForce<D> c = pair_force<D, Tr>(law, damp, d, col(St::kR2)[k], sigma, v, spin_half);
    for (int a = 0; a < D; ++a) col(St::kF + a)[k] = c.f[a];
    if constexpr (Tr) St::put_spin(sc, St::kT, k, c.t);
    col(St::kR)[k] = c.r;
    deeper |= static_cast<int>(sigma - c.r > overlap_so_far * sigma);
  }
  return deeper;
}

// The chunk's forces added to its grains: its pairs (entries 0 .. pairs - 1) to both
// partners, then the rows' crossing pairs, then the base contacts (pairs .. m - 1).
template <int D, bool Tr>
[[gnu::always_inline]] inline void add_staged(const SweepArrays<D>& A, double* sc, const std::uint32_t* si,
                                              const std::uint32_t* sj, std::uint32_t pairs, std::uint32_t m,
                                              std::uint32_t chunk_lo, std::uint32_t chunk_hi) {
  using St = StagedContacts<D>;
  auto force_of = [sc](std::uint32_t k) __attribute__((always_inline)) {
    Vec<D> out;
    for (int a = 0; a < D; ++a) out[a] = St::column(sc, St::kF + a)[k];
    return out;
  };
  auto torque_of = [sc](std::uint32_t k) __attribute__((always_inline)) { return St::spin_at(sc, St::kT, k); };
  for (std::uint32_t k = 0; k < pairs; ++k) {
    const std::uint32_t i = si[k], j = sj[k];
    const Vec<D> fk = force_of(k);
    A.force[i] += fk;
    A.force[j] -= fk;
    if constexpr (Tr) {
      const Spin<D> tk = torque_of(k);
      A.torque[i] += tk * A.diam[i];
      A.torque[j] += tk * A.diam[j];
    }
  }
  if (A.x_index[chunk_lo] != A.x_index[chunk_hi]) {
    for (std::uint32_t i = chunk_lo; i < chunk_hi; ++i)
      for (std::uint32_t q = A.x_index[i]; q < A.x_index[i + 1]; ++q) {
        A.force[i] += A.pf[q];
        if constexpr (Tr) A.torque[i] += A.pt[q] * A.diam[i];
      }
  }
  for (std::uint32_t k = pairs; k < m; ++k) {
    const std::uint32_t i = si[k];
    A.force[i] += force_of(k);
    if constexpr (Tr) A.torque[i] += torque_of(k) * A.diam[i];
  }
}

// The block's first row with crossing pairs (block_hi if none: rows before it hold none,
// so share its index); before it, the later blocks' threads must have computed them.
template <int D>
std::uint32_t first_crossing_row(const SweepArrays<D>& A, std::uint32_t block_lo, std::uint32_t block_hi) {
  const std::uint32_t* const x_lo = A.x_index + block_lo;
  if (*x_lo == A.x_index[block_hi]) return block_hi;
  return static_cast<std::uint32_t>(std::upper_bound(x_lo + 1, A.x_index + block_hi + 1, *x_lo) - A.x_index - 1);
}

}  // namespace

template <int D>
template <SweepThen Then>
void ForceSweep<D>::run(State<D>& s, const EngineParams<D>& p, Neighbours<D>& nb, Integrator<D>& integrator,
                        const DriftRefs<D>& refs, double zb, double vb, double zb_next) {
  const std::size_t threads = thread_count();
  if (staged_.size() < threads) staged_.resize(threads);
  const auto& lists = nb.grains();
  const std::size_t cap = StagedContacts<D>::kCap;
  if (lists.longest_row() + nb.base().row_cap() > cap)
    throw InstabilityError(fmt::format(
        "a grain has {} neighbours and up to {} base contacts within its interaction range plus the skin, more "
        "than the {} one force pass can hold (grain sizes too far apart, or grains crushed together)",
        lists.longest_row(), nb.base().row_cap(), cap));
  worst_.resize(threads);  // each thread writes its own
  const std::size_t blocks = nb.blocks().count();
  if (ready_.size() != blocks) ready_ = std::vector<SweepReady>(blocks);
  pair_force_.resize(lists.crossing_pairs());
  pair_torque_.resize(p.damping.transverse ? lists.crossing_pairs() : 0);
  with_min_image(p.container, [&](const auto sep) {
    std::visit(
        [&](const auto& law) {
          with_base_map<D>(p.mapping, p.base_period, [&](const auto map) {
            if (p.damping.transverse) kernel<Then, true>(s, p, nb, integrator, refs, zb, vb, zb_next, law, map, sep);
            else kernel<Then, false>(s, p, nb, integrator, refs, zb, vb, zb_next, law, map, sep);
          });
        },
        p.law);
  });
  double overlap = 0;
  for (const auto& w : worst_) overlap = std::max(overlap, w.overlap);
  max_overlap_ = overlap;
  if (overlap > p.max_overlap) {
    // The worst contact (the first thread's on a tie), named from before the drift.
    const WorstContact* w = &worst_[0];
    for (const auto& c : worst_)
      if (c.overlap > w->overlap) w = &c;
    report_overlap(s, *w);
  }
}

template <int D>
template <SweepThen Then, bool Tr, class Law, class Map, class Sep>
void ForceSweep<D>::kernel(State<D>& s, const EngineParams<D>& p, Neighbours<D>& nb, Integrator<D>& integrator,
                           const DriftRefs<D>& refs, double zb, double vb, double zb_next, const Law& law_in,
                           Map map_in, Sep sep_in) {
  constexpr bool Kick = Then != SweepThen::nothing;
  constexpr bool Drifting = Then == SweepThen::kick_and_drift;
  using St = StagedContacts<D>;
  const std::uint64_t sweep = ++epoch_;
  const auto& lists = nb.grains();
  const auto& base_lists = nb.base();
  ThreadBlocks& thread_blocks = nb.blocks();
  const auto drift_in = integrator.drift(s, refs, zb_next, sep_in);
  const SweepArrays<D> arrays_in{s.pos.data(), s.vel.data(), s.spin.data(), s.diameter.data(), s.inv_mass.data(),
                                 s.inv_inertia.data(), s.force.data(), s.torque.data(), lists.start(), lists.nbr(),
                                 lists.owner(), lists.cross_index(), lists.lower_crossing(), lists.lower_block(),
                                 thread_blocks.starts().data(), pair_force_.data(), pair_torque_.data(),
                                 base_lists.start(), base_lists.nbr(), base_lists.rows().data(),
                                 base_lists.rows().data() + base_lists.rows().size(), p.base.s.data(),
                                 p.base.z.data(), p.base.diameter};
  const double drag = s.time < 0.0 ? p.settle_drag : 0.0;
  on_threads([&] {
    // The thread's time for its whole part, which the next build's blocks even out.
    const auto part_t0 = Clock::now();
    // Thread-private copies: no use in the loops goes through the closure.
    const auto law = law_in;
    const auto map = map_in;
    const auto sep = sep_in;
    const auto drift = drift_in;
    // The transverse flag as a constant of this kernel, set here, in the part, where the
    // compiler sees it: no test of it is left in the force loop.
    const DampingParams damp = [&] {
      DampingParams x = p.damping;
      x.transverse = Tr;
      return x;
    }();
    const SweepArrays<D> A = arrays_in;
    const double cf = law.cutoff_factor();  // the kernel's own law: a constant for most laws
    const double h = 0.5 * p.dt;
    const double g = p.g;
    const auto blocks = static_cast<int>(thread_blocks.count());
    const int nthreads = omp_get_num_threads();
    const int t = omp_get_thread_num();
    SweepReady* const ready = ready_.data();
    DriftTally tally;
    if constexpr (Drifting) integrator.begin(static_cast<std::size_t>(t), static_cast<std::size_t>(nthreads));
    if (t == 0)
      for (auto u = static_cast<std::size_t>(nthreads); u < worst_.size(); ++u) worst_[u] = WorstContact{};
    std::vector<std::uint32_t>* const fast = Drifting ? &integrator.fast(static_cast<std::size_t>(t)).grains : nullptr;
    // Rows staged together: kChunk, or fewer where their list entries (pairs and base
    // partners: at most that many contacts are staged) would not fit. A multiple of 8
    // rows leaves the drift's vector loop no scalar tail.
    constexpr std::uint32_t kChunk = 128;
    St& st = staged_[static_cast<std::size_t>(t)];
    auto chunk_end = [&](std::uint32_t lo, std::uint32_t block_hi) {
      std::uint32_t hi = std::min(block_hi, lo + kChunk);
      while (hi > lo + 1 && (A.g_start[hi] - A.g_start[lo]) + (A.b_start[hi] - A.b_start[lo]) > St::kCap)
        hi = lo + (hi - lo) / 2;
      return hi;
    };
    st.reserve();
    double* const sc = st.columns.data();
    std::uint32_t* const si = st.i.data();
    std::uint32_t* const sj = st.j.data();
    OverlapWatch watch;
    crossing_pairs<D, Tr>(A, t, nthreads, blocks, law, damp, cf, sep, ready, sweep, watch);
    for (int b = t; b < blocks; b += nthreads) {
      const std::uint32_t block_lo = A.block_start[b], block_hi = A.block_start[b + 1];
      std::uint32_t first_crossing = first_crossing_row(A, block_lo, block_hi);
      // The block's first grain with base partners (the chunks take them in order).
      const std::uint32_t* next_base_row = std::lower_bound(A.base_rows_begin, A.base_rows_end, block_lo);
      start_block<D, Tr>(A, b, g, drag);
      for (std::uint32_t chunk_lo = block_lo, chunk_hi; chunk_lo < block_hi; chunk_lo = chunk_hi) {
        chunk_hi = chunk_end(chunk_lo, block_hi);
        if (chunk_hi > first_crossing) {
          for (int c = b + 1; c < blocks; ++c) Team::wait_until(ready[c].sweep, sweep);
          first_crossing = block_hi;  // waited
        }
        const std::uint32_t pairs = stage_pairs<St::kLayout, Sep::kPeriodic, Tr>(
            A.g_start[chunk_lo], A.g_start[chunk_hi], A.g_owner, A.g_nbr, A.pos, A.vel, A.spin, A.diam, cf, sep.box, si,
            sj, sc);
        const std::uint32_t m = stage_base<D, Tr>(A, next_base_row, chunk_hi, pairs, map, zb, vb, cf, si, sc);
        const double overlap_so_far = watch.overlap;
        const int deeper = staged_forces<D, Tr>(sc, m, law, damp, overlap_so_far);
        add_staged<D, Tr>(A, sc, si, sj, pairs, m, chunk_lo, chunk_hi);
        if (deeper)
          for (std::uint32_t k = 0; k < m; ++k)
            watch.note(St::column(sc, St::kR)[k], St::column(sc, St::kSigma)[k], si[k], k < pairs ? sj[k] : 0,
                       k >= pairs);
        // Every pair of the chunk's grains is in: kick them, and inside advance start
        // their next step.
        if constexpr (Kick) {
          if constexpr (Drifting) {
            drift.template rows<true>(chunk_lo, chunk_hi, tally, *fast);
          } else {
            for (std::uint32_t i = chunk_lo; i < chunk_hi; ++i) {
              A.vel[i] += A.force[i] * (h * A.inv_mass[i]);
              A.spin[i] += A.torque[i] * (h * A.inv_inertia[i]);
            }
          }
        }
      }
    }
    if constexpr (Drifting) integrator.tally(static_cast<std::size_t>(t)) = tally;
    worst_[static_cast<std::size_t>(t)] = watch.worst;
    if (nthreads > 1) thread_blocks.add_sweep_time(static_cast<std::size_t>(t),
                                                   std::chrono::duration<double>(Clock::now() - part_t0).count());
  });
}

template <int D>
void ForceSweep<D>::report_overlap(const State<D>& s, const WorstContact& w) const {
  const std::string who = w.base ? fmt::format("grain id {} and the base", s.id[w.i])
                                 : fmt::format("grains id {} and id {}", s.id[w.i], s.id[w.j]);
  throw InstabilityError(fmt::format(
      "step {} (time {:.6g}): {} overlap by {:.0f}% of their mean diameter (dt too large for the "
      "contact stiffness?)", s.step, s.time, who, 100.0 * max_overlap_));
}

template class ForceSweep<2>;
template class ForceSweep<3>;
template void ForceSweep<2>::run<SweepThen::nothing>(State<2>&, const EngineParams<2>&, Neighbours<2>&,
                                                     Integrator<2>&, const DriftRefs<2>&, double, double, double);
template void ForceSweep<2>::run<SweepThen::kick>(State<2>&, const EngineParams<2>&, Neighbours<2>&, Integrator<2>&,
                                                  const DriftRefs<2>&, double, double, double);
template void ForceSweep<2>::run<SweepThen::kick_and_drift>(State<2>&, const EngineParams<2>&, Neighbours<2>&,
                                                            Integrator<2>&, const DriftRefs<2>&, double, double,
                                                            double);
template void ForceSweep<3>::run<SweepThen::nothing>(State<3>&, const EngineParams<3>&, Neighbours<3>&,
                                                     Integrator<3>&, const DriftRefs<3>&, double, double, double);
template void ForceSweep<3>::run<SweepThen::kick>(State<3>&, const EngineParams<3>&, Neighbours<3>&, Integrator<3>&,
                                                  const DriftRefs<3>&, double, double, double);
template void ForceSweep<3>::run<SweepThen::kick_and_drift>(State<3>&, const EngineParams<3>&, Neighbours<3>&,
                                                            Integrator<3>&, const DriftRefs<3>&, double, double,
                                                            double);

}  // namespace granseg
