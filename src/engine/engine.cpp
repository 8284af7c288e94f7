#include "engine/engine.hpp"

#include <fmt/format.h>
#include <omp.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <type_traits>

#include "engine/team.hpp"
#include "io/errors.hpp"

namespace granseg {
namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

double cutoff_factor(const AnyLaw& law) {
  return std::visit([](const auto& l) { return l.cutoff_factor(); }, law);
}

// The base grain's position in the profile plane and the unit normal from it to a
// grain, for each mapping. Returns the distance.
template <int D>
struct PlanarMap {
  double period;  // > 0: periodic in s
  Vec<2> profile(const Vec<D>& r, double zb) const {
    double s = r[0];
    if (period > 0) s -= period * std::floor(s / period);
    return Vec<2>{{s, r[D - 1] - zb}};
  }
  // q: the grain's own profile point (profile(r, zb)), d: the separation from the base
  // point in the profile plane.
  Vec<D> lift(const Vec<D>& /*r*/, const Vec<2>& /*q*/, const Vec<2>& d) const {
    Vec<D> out{};
    out[0] = d[0];
    out[D - 1] = d[1];
    return out;
  }
  double ds(double s_grain, double s_base) const {
    double d = s_grain - s_base;
    if (period > 0) d -= period * std::nearbyint(d / period);
    return d;
  }
};

template <int D>
struct RadialMap {
  Vec<2> profile(const Vec<D>& r, double zb) const {
    return Vec<2>{{std::hypot(r[0], r[1]), r[D - 1] - zb}};
  }
  Vec<D> lift(const Vec<D>& r, const Vec<2>& q, const Vec<2>& d) const {
    Vec<D> out{};
    const double rho = q[0];  // the grain's distance from the axis, computed once per grain
    // On the axis every direction of the ring is equally near: by symmetry the ring
    // pushes only vertically, so the horizontal part is dropped.
    if (rho > 1e-12) {
      out[0] = d[0] * r[0] / rho;
      out[1] = d[0] * r[1] / rho;
    }
    out[D - 1] = d[1];
    return out;
  }
  double ds(double s_grain, double s_base) const { return s_grain - s_base; }
};

// Grain-grain separation: the minimum image when some axis is periodic, else the
// plain difference (the same bits as Container::separation there, without its per-axis
// tests in the hottest loops).
template <int D, bool Periodic>
struct MinImage {
  static constexpr bool kPeriodic = Periodic;
  const Container<D>& box;
  [[gnu::always_inline]] Vec<D> operator()(const Vec<D>& a, const Vec<D>& b) const {
    if constexpr (Periodic) return box.separation(a, b);
    else return a - b;
  }
};

template <int D, class F>
void with_min_image(const Container<D>& box, F&& f) {
  if (box.any_periodic()) f(MinImage<D, true>{box});
  else f(MinImage<D, false>{box});
}

// Gravity, and while the bed settles (time < 0) the optional viscous drag that lets
// soft springs (linear k = 100) settle without grains driving through each other.
template <int D>
[[gnu::always_inline]] inline Vec<D> gravity_and_drag(double g, double inv_mass, const Vec<D>& v, double drag) {
  Vec<D> f{};
  f[D - 1] = -g / inv_mass;
  if (drag > 0.0) f -= v * (drag / inv_mass);
  return f;
}

// The largest overlap seen, as a share of sigma. The division is done only for a
// contact that may beat the current largest (a few per step), not for every contact.
[[gnu::always_inline]] inline void note_overlap(double r, double sigma, double& max_overlap) {
  if (sigma - r > max_overlap * sigma) max_overlap = std::max(max_overlap, 1.0 - r / sigma);
}

// Force on grain i from one partner; accumulates into f and tq (the reference path's).
template <int D, class Law>
inline void add_contact(const Law& law, const DampingParams& damp, const Vec<D>& d, double r2, double sigma,
                        double range2, const Vec<D>& v_ij, const Spin<D>& spin_half, double diameter_i,
                        Vec<D>& f, Spin<D>& tq, double& max_overlap) {
  if (r2 >= range2) return;
  const double r = std::sqrt(r2);
  const ContactForce<D> c = contact_force(law, damp, d * (1.0 / r), r, sigma, v_ij, spin_half);
  f += c.force;
  tq += c.torque_per_diameter * diameter_i;
  note_overlap(r, sigma, max_overlap);
}

// A base grain as grain i's contact partner: it has the base velocity vb, no spin and
// infinite mass. What does not depend on which base grain (the force sweep's staging
// and the reference path both build contacts from it).
template <int D>
struct BasePartner {
  Vec<D> v_ij;       // v_i - the base velocity
  Spin<D> spin_half;  // (sigma_i w_i + 0) / 2
  double sigma;
};
template <int D>
[[gnu::always_inline]] inline BasePartner<D> base_partner(const Vec<D>& v_i, const Spin<D>& w_i, double d_i,
                                                          double d_b, double vb) {
  BasePartner<D> out{v_i, w_i * (0.5 * d_i), 0.5 * (d_i + d_b)};
  out.v_ij[D - 1] -= vb;
  return out;
}
// The separation from base grain (s_k, z_k) to grain i (at r_i, profile point q_i),
// lifted into the grains' space, and its squared length (for a torus the profile-plane
// length).
template <int D, class Map>
[[gnu::always_inline]] inline Vec<D> base_separation(const Map& map, const Vec<D>& r_i, const Vec<2>& q_i, double s_k,
                                                     double z_k, double& r2) {
  const Vec<2> dq{{map.ds(q_i[0], s_k), q_i[1] - z_k}};
  r2 = norm2(dq);
  return map.lift(r_i, q_i, dq);
}

// Runs body on every thread of a parallel region or, when one thread is asked for, once
// on this thread with no region at all: libgomp's one-thread team still makes a system call
// (a futex wake) at each of its barriers, the region's closing one included (two or three a
// step, 3 - 4% of a one-thread run's samples on these VMs). In that case the OpenMP
// constructs inside body stand alone: a loop runs all its iterations, a barrier returns.
// Inside advance, the team's region (engine/team.hpp) runs it instead of a new one.
template <class Body>
void on_threads(Body&& body) {
  if (Team* team = Team::current()) {
    team->run(body);
  } else if (omp_get_max_threads() > 1) {
#pragma omp parallel
    body();
  } else {
    body();
  }
}

// A barrier among the threads running a part of on_threads.
inline void threads_barrier() {
  if (Team* team = Team::current()) {
    team->barrier();
  } else {
#pragma omp barrier
  }
}

// A position in the base's frame (the base zb higher).
template <int D>
Vec<D> base_frame(Vec<D> r, double zb) {
  r[D - 1] -= zb;
  return r;
}

// Sorts a list row: rows hold a few entries, for which an insertion sort inline beats
// a call to std::sort (the same result: the entries are distinct).
inline void sort_row(std::uint32_t* first, std::uint32_t* last) {
  if (last - first > 32) { std::sort(first, last); return; }
  for (std::uint32_t* p = first + (first != last); p < last; ++p) {
    const std::uint32_t x = *p;
    std::uint32_t* q = p;
    for (; q > first && q[-1] > x; --q) *q = q[-1];
    *q = x;
  }
}

}  // namespace

// Stages the in-range pairs of list slots [p, p_end) (see the force sweep and
// engine/pair_staging.hpp) and returns how many there are. A function of its own: inlined
// into the sweep's body, the same two loops were slower than one (1.016 of the time on saw2d).
template <int D>
template <bool Tr, class Sep>
[[gnu::noinline]] std::uint32_t Engine<D>::stage_pairs(std::uint32_t p, std::uint32_t p_end,
                                                       const std::uint32_t* g_owner, const std::uint32_t* g_nbr,
                                                       const Vec<D>* pos, const Vec<D>* vel, const Spin<D>* spin,
                                                       const double* diam, double cf, Sep sep, std::uint32_t* si,
                                                       std::uint32_t* sj, double* sc) {
  static constexpr StagingLayout kLayout{Staged::kStride, Staged::kD, Staged::kV, Staged::kSh, Staged::kR2,
                                         Staged::kSigma};
  const std::uint32_t m = stage_slots<kLayout, Sep::kPeriodic>(p, p_end, g_owner, g_nbr, pos, diam, cf, sep.box, si, sj, sc);
  stage_motion<kLayout, Tr>(m, si, sj, vel, spin, diam, sc);
  return m;
}

template <int D>
Engine<D>::Engine(EngineParams<D> params, State<D> state, bool forces_valid)
    : p_(std::move(params)), state_(std::move(state)) {
  const double cf = cutoff_factor(p_.law);
  // Grain grid: cells at least one interaction range + skin wide.
  {
    double lo[D], hi[D];
    bool per[D];
    for (int a = 0; a < D; ++a) {
      lo[a] = p_.container.lo[a];
      hi[a] = p_.container.hi[a];
      per[a] = p_.container.periodic(a);
    }
    grain_grid_.configure(lo, hi, per, cf * p_.max_diameter + p_.skin);
  }
  if (p_.base.size() > 0) {
    double smin = *std::min_element(p_.base.s.begin(), p_.base.s.end());
    double smax = *std::max_element(p_.base.s.begin(), p_.base.s.end());
    double zmin = *std::min_element(p_.base.z.begin(), p_.base.z.end());
    double zmax = p_.base.top();
    const double reach = cf * 0.5 * (p_.max_diameter + p_.base.diameter) + p_.skin;
    double lo[2] = {p_.base_period > 0 ? 0.0 : smin - reach, zmin - reach};
    double hi[2] = {p_.base_period > 0 ? p_.base_period : smax + reach, zmax + reach};
    bool per[2] = {p_.base_period > 0, false};
    base_grid_.configure(lo, hi, per, reach);
    base_grid_.bin(p_.base.size(), [&](std::size_t k) { return Vec<2>{{p_.base.s[k], p_.base.z[k]}}; });
  }
  if (!forces_valid) compute_forces();
}

template <int D>
std::pair<double, double> Engine<D>::list_sizes() const {
  double g = 0, b = 0;
  if (!grain_start_.empty()) g = grain_start_.back();
  if (!base_start_.empty()) b = base_start_.back();
  const double n = static_cast<double>(std::max<std::size_t>(1, state_.size()));
  return {g / n, b / n};
}

template <int D>
void Engine<D>::state_changed() {
  lists_valid_ = false;
}

template <int D>
void Engine<D>::compute_forces() {
  rebuild_grain_lists();
  rebuild_base_lists();
  lists_valid_ = true;
  forces<After::nothing>();
}

template <int D>
void Engine<D>::advance(std::int64_t steps) {
  auto all_steps = [&] {
    for (std::int64_t k = 0; k < steps; ++k) one_step(k + 1 < steps);
  };
  // One region for all the steps, where a team suits (engine/team.hpp).
  const int threads = omp_get_max_threads();
  if (Team::current() == nullptr && Team::suits(threads)) {
    Team::with_team(threads, all_steps);
    timings_.team_steps += steps;
  } else {
    all_steps();
  }
}

template <int D>
void Engine<D>::one_step(bool fuse_next) {
  auto t0 = Clock::now();
  if (drifted_) drifted_ = false;  // done at the end of the last step's force sweep
  else kick_and_drift();
  ++state_.step;
  state_.time = static_cast<double>(state_.step) * p_.dt;
  timings_.integrate += seconds_since(t0);

  t0 = Clock::now();
  if (p_.sort_every > 0 && state_.step % p_.sort_every == 0) spatial_sort();
  maybe_rebuild();
  timings_.neighbours += seconds_since(t0);

  // The closing half kick is done grain by grain as each force is complete (so it
  // counts with the forces), and inside advance the next step's opening half kick and
  // drift as well.
  t0 = Clock::now();
  if (fuse_next) {
    forces<After::kick_and_drift>();
    drifted_ = true;
  } else {
    forces<After::kick>();
  }
  timings_.forces += seconds_since(t0);
  ++timings_.steps;
}

// The opening half kick and the drift of one grain, with what the rebuild needs to
// know: how far it has moved since the lists were built.
template <int D>
template <class Sep>
struct Engine<D>::Drift {
  double h, dt, zb_next, ztop, zfloor, half_skin2;
  bool have_refs;
  Vec<D> centre;  // the guess of the bed's common displacement since the build
  Sep sep;
  const Container<D>* box;
  Vec<D>* pos;
  Vec<D>* vel;
  Spin<D>* spin;
  const Vec<D>* force;
  const Spin<D>* torque;
  const double* inv_mass;
  const double* inv_inertia;
  const Vec<D>* gref;
  const Vec<D>* bref;
  const double* bslack;
  int* exit_of;

  // Rows lo .. hi - 1, with the closing half kick of the step before first when Closing
  // (the force sweep's: one pass over the grains fewer). 2D without openings takes the
  // vector loop (the scenarios' z is always open: a base below, escape above an error);
  // otherwise grain by grain (a 3D form in a test program: GCC 12 vectorised it but ran
  // its scalar copy, no faster than grain by grain).
  template <bool Closing>
  [[gnu::noinline]] void rows(std::uint32_t lo, std::uint32_t hi, DriftTally& t,
                              std::vector<std::uint32_t>& fast) const {
    if constexpr (D == 2) {
      if (box->openings.empty() && box->kind[1] == Boundary::open) {
        for (std::uint32_t b = lo; b < hi; b += kRows) {
          const std::uint32_t e = std::min(hi, b + kRows);
          if (have_refs) rows_2d<Closing, true>(b, e, t, fast);
          else rows_2d<Closing, false>(b, e, t, fast);
        }
        return;
      }
    }
    for (std::uint32_t i = lo; i < hi; ++i) {
      if constexpr (Closing) {
        (*this)(i, vel[i] + force[i] * (h * inv_mass[i]), spin[i] + torque[i] * (h * inv_inertia[i]), force[i],
                torque[i], t, fast);
      } else {
        (*this)(i, vel[i], spin[i], force[i], torque[i], t, fast);
      }
    }
  }

  // One grain from its velocity v and spin w before the opening half kick.
  [[gnu::always_inline]] void operator()(std::uint32_t i, Vec<D> v, Spin<D> w, const Vec<D>& f, const Spin<D>& tq,
                                         DriftTally& t, std::vector<std::uint32_t>& fast) const {
    v += f * (h * inv_mass[i]);
    w += tq * (h * inv_inertia[i]);
    Vec<D> r = pos[i] + v * dt;
    const int gone = box->enforce(r, v);
    pos[i] = r;
    vel[i] = v;
    spin[i] = w;
    if (gone >= 0) {
      exit_of[i] = gone;
      t.any_exit = true;
      return;
    }
    const double z = r[D - 1];
    // Written so that a NaN fails the test too.
    if (!(z < ztop && z >= zfloor) || !finite(w)) t.first_bad = std::min<std::int64_t>(t.first_bad, i);
    if (!have_refs) return;
    const Vec<D> moved = sep(r, gref[i]);
    const double mc = norm2(moved - centre);
    t.dc = std::max(t.dc, mc);
    if (mc > half_skin2) fast.push_back(i);
    for (int a = 0; a < D; ++a) {
      t.lo[a] = std::min(t.lo[a], moved[a]);
      t.hi[a] = std::max(t.hi[a], moved[a]);
    }
    Vec<D> rb = r;
    rb[D - 1] -= zb_next;
    t.db = std::max(t.db, norm2(sep(rb, bref[i])) * bslack[i]);
  }

  // The same arithmetic as operator() for up to kRows 2D grains, written component by
  // component with selects so that it vectorises (about half the time per grain in a
  // test program). The rare cases are found afterwards: a bad grain from a flag, the fast
  // grains from their stored distances (ascending, as the grain-by-grain form pushes them).
  static constexpr std::uint32_t kRows = 128;
  template <bool Closing, bool Refs>
  [[gnu::always_inline]] void rows_2d(std::uint32_t lo, std::uint32_t hi, DriftTally& t,
                                      std::vector<std::uint32_t>& fast) const {
    const auto X = box->axis(0);  // periodic only if Sep is; z is open (see rows)
    const double cx = centre[0], cz = centre[1];
    const double hh = h, step = dt, top = ztop, floor = zfloor, zb = zb_next, fast2 = half_skin2;
    Vec<D>* const p = pos;
    Vec<D>* const u = vel;
    double* const w = spin;
    const Vec<D>* const f = force;
    const double* const tq = torque;
    const double* const im = inv_mass;
    const double* const ii = inv_inertia;
    const Vec<D>* const g = gref;
    const Vec<D>* const b = bref;
    const double* const slack = bslack;
    double dc = t.dc, db = t.db, xlo = t.lo[0], zlo = t.lo[1], xhi = t.hi[0], zhi = t.hi[1];
    int bad = 0, nfast = 0;
    double mc_of[kRows];
#pragma omp simd reduction(max : dc, db, xhi, zhi) reduction(min : xlo, zlo) reduction(| : bad) reduction(+ : nfast)
    for (std::size_t i = lo; i < hi; ++i) {  // size_t: 2 * i must not wrap, or the loads become gathers
      const double hm = hh * im[i], hI = hh * ii[i];
      const double fx = f[i].c[0], fz = f[i].c[1], tw = tq[i];
      double vx = u[i].c[0], vz = u[i].c[1], wi = w[i];
      if constexpr (Closing) {
        vx = vx + fx * hm;
        vz = vz + fz * hm;
        wi = wi + tw * hI;
      }
      vx += fx * hm;
      vz += fz * hm;
      wi += tw * hI;
      double rx = p[i].c[0] + vx * step, rz = p[i].c[1] + vz * step;
      X.template enforce<Sep::kPeriodic>(rx, vx);  // z is open: nothing to enforce
      p[i].c[0] = rx;
      p[i].c[1] = rz;
      u[i].c[0] = vx;
      u[i].c[1] = vz;
      w[i] = wi;
      bad |= !(rz < top && rz >= floor) || !std::isfinite(wi) ? 1 : 0;
      if constexpr (Refs) {
        const double mx = X.template minimum_image<Sep::kPeriodic>(rx - g[i].c[0]), mz = rz - g[i].c[1];
        const double ex = mx - cx, ez = mz - cz;
        const double mc = ex * ex + ez * ez;
        dc = std::max(dc, mc);
        mc_of[i - lo] = mc;
        nfast += mc > fast2 ? 1 : 0;
        xlo = std::min(xlo, mx);
        zlo = std::min(zlo, mz);
        xhi = std::max(xhi, mx);
        zhi = std::max(zhi, mz);
        const double bx = X.template minimum_image<Sep::kPeriodic>(rx - b[i].c[0]), bz = (rz - zb) - b[i].c[1];
        db = std::max(db, (bx * bx + bz * bz) * slack[i]);
      }
    }
    t.dc = dc;
    t.db = db;
    t.lo[0] = xlo;
    t.lo[1] = zlo;
    t.hi[0] = xhi;
    t.hi[1] = zhi;
    if (bad) {
      for (std::uint32_t i = lo; i < hi; ++i) {
        const double z = p[i].c[1];
        if (!(z < top && z >= floor) || !std::isfinite(w[i])) {
          t.first_bad = std::min<std::int64_t>(t.first_bad, i);
          break;
        }
      }
    }
    if (nfast)
      for (std::uint32_t i = lo; i < hi; ++i)
        if (mc_of[i - lo] > fast2) fast.push_back(i);
  }
};

template <int D>
template <class Sep>
typename Engine<D>::template Drift<Sep> Engine<D>::drift_of(Sep sep) {
  auto& s = state_;
  Drift<Sep> d{0.5 * p_.dt, p_.dt, p_.base.offset(static_cast<double>(s.step + 1) * p_.dt),
               p_.container.hi[D - 1], p_.container.lo[D - 1], 0.25 * p_.skin * p_.skin,
               lists_valid_, fast_centre_, sep, &p_.container, s.pos.data(), s.vel.data(), s.spin.data(),
               s.force.data(), s.torque.data(), s.inv_mass.data(), s.inv_inertia.data(),
               grain_ref_.data(), base_ref_.data(), base_inv_slack2_.data(), exit_of_.data()};
  return d;
}

template <int D>
void Engine<D>::prepare_drift() {
  const auto threads = static_cast<std::size_t>(std::max(1, omp_get_max_threads()));
  // Sized here, but each thread blanks its own entries in its part (drift_begin): the
  // leader writing them would move their cache lines to its core and back.
  fast_per_thread_.resize(threads);
  drift_tally_.resize(threads);
  if (!p_.container.openings.empty()) exit_of_.assign(state_.size(), -1);
  // Any common vector c gives a bound, |d_i - d_j| <= |d_i - c| + |d_j - c|: measured
  // from a guess of the bed's common motion it is tighter than twice the largest
  // displacement (the base throws the bed up and catches it every cycle) and than the
  // displacements' bounding box's diagonal (the fastest grains along each axis are
  // seldom one grain). The guess extrapolates the last two steps' box centres; the
  // drift measures from it and lists_still_complete looks its fast grains up with it.
  for (int a = 0; a < D; ++a) fast_centre_[a] = 2.0 * drift_centre_[a] - drift_centre_prev_[a];
}

// A thread's drift entries blanked by itself as its part starts; thread 0 also blanks
// those of any threads beyond the team (the combination reads every entry).
template <int D>
void Engine<D>::drift_begin(std::size_t t, std::size_t team) {
  fast_per_thread_[t].grains.clear();
  if (t != 0) return;
  for (std::size_t u = team; u < drift_tally_.size(); ++u) {
    drift_tally_[u] = DriftTally{};
    fast_per_thread_[u].grains.clear();
  }
}

// The drift's measures, combined over the threads (max and min: exact in any order).
template <int D>
void Engine<D>::finish_drift() {
  const std::int64_t n = static_cast<std::int64_t>(state_.size());
  DriftTally all;
  for (const auto& t : drift_tally_) {
    all.dc = std::max(all.dc, t.dc);
    all.db = std::max(all.db, t.db);
    for (int a = 0; a < 3; ++a) {
      all.lo[a] = std::min(all.lo[a], t.lo[a]);
      all.hi[a] = std::max(all.hi[a], t.hi[a]);
    }
    all.first_bad = std::min(all.first_bad, t.first_bad);
    all.any_exit = all.any_exit || t.any_exit;
  }
  // Two bounds on how much closer any pair can have come: twice the largest displacement
  // from the guess, and the diagonal of the displacements' box; the smaller counts. (Twice
  // the largest displacement itself is the first when the guess is 0, as right after a
  // build; as a third bound it left every rebuild interval measured unchanged.) The
  // rebuild only depends on them for its timing, never the forces.
  double spread2 = 0;
  for (int a = 0; a < D; ++a) spread2 += (all.hi[a] - all.lo[a]) * (all.hi[a] - all.lo[a]);
  grain_drift_ = std::min(2.0 * std::sqrt(all.dc), std::sqrt(spread2));
  // Grains more than half a skin from the guess (lists_still_complete reads each
  // thread's list where it is).
  fast_count_ = 0;
  for (const auto& f : fast_per_thread_) fast_count_ += f.grains.size();
  for (int a = 0; a < D; ++a) {
    drift_centre_prev_[a] = drift_centre_[a];
    drift_centre_[a] = 0.5 * (all.lo[a] + all.hi[a]);
  }
  max_disp2_base_ = all.db;
  if (all.first_bad < n || !std::isfinite(grain_drift_) || !std::isfinite(all.db)) report_bad_state();
  if (all.any_exit) remove_exited();
}

// The opening half kick and the drift, grain by grain in one pass.
template <int D>
void Engine<D>::kick_and_drift() {
  prepare_drift();
  const std::int64_t n = static_cast<std::int64_t>(state_.size());
  with_min_image(p_.container, [&](const auto sep) {
    const auto drift_in = drift_of(sep);
    on_threads([&] {
      const auto drift = drift_in;
      const auto t = static_cast<std::size_t>(omp_get_thread_num());
      drift_begin(t, static_cast<std::size_t>(omp_get_num_threads()));
      DriftTally tally;
      std::vector<std::uint32_t>& fast = fast_per_thread_[t].grains;
      // Whole blocks of rows per thread, in ascending order (each thread's share as the
      // static schedule gives it).
      constexpr std::int64_t kDriftRows = std::remove_cvref_t<decltype(drift)>::kRows;
      const std::int64_t blocks = (n + kDriftRows - 1) / kDriftRows;
#pragma omp for schedule(static)
      for (std::int64_t k = 0; k < blocks; ++k) {
        const auto lo = static_cast<std::uint32_t>(k * kDriftRows);
        drift.template rows<false>(lo, static_cast<std::uint32_t>(std::min(n, (k + 1) * kDriftRows)), tally, fast);
      }
      drift_tally_[t] = tally;
    });
  });
  finish_drift();
}

template <int D>
void Engine<D>::remove_exited() {
  auto& s = state_;
  std::vector<char> gone(s.size(), 0);
  for (std::size_t i = 0; i < s.size(); ++i)
    if (exit_of_[i] >= 0) {
      gone[i] = 1;
      exits_.push_back({exit_of_[i], s.species[i], s.id[i]});
    }
  s.remove_if(gone);
  lists_valid_ = false;
}

template <int D>
void Engine<D>::report_bad_state() const {
  const auto& s = state_;
  const double ztop = p_.container.hi[D - 1];
  const double zfloor = p_.container.lo[D - 1];
  for (std::size_t i = 0; i < s.size(); ++i) {
    const double z = s.pos[i][D - 1];
    std::string why;
    if (!finite(s.pos[i]) || !finite(s.vel[i]) || !finite(s.spin[i]))
      why = "position, velocity or spin is not finite (dt too large for the contact stiffness?)";
    else if (z >= ztop)
      why = fmt::format("reached the container top z = {} (raise system.height)", ztop);
    else if (z < zfloor)
      why = fmt::format("fell through the base to z = {:.4g}", z);
    else
      continue;
    throw InstabilityError(fmt::format("grain id {} at step {} (time {:.6g}): {}", s.id[i], s.step + 1,
                                       static_cast<double>(s.step + 1) * p_.dt, why));
  }
  throw InstabilityError(fmt::format("step {}: a grain moved by a non-finite distance", s.step + 1));
}

template <int D>
void Engine<D>::maybe_rebuild() {
  if (!lists_valid_) {
    rebuild_grain_lists();
    rebuild_base_lists();
    lists_valid_ = true;
    return;
  }
  if (block_start_.size() != static_cast<std::size_t>(std::max(1, omp_get_max_threads())) + 1) {
    rebuild_grain_lists();  // the thread count changed: new blocks for the sweep
  } else if (grain_drift_ > p_.skin) {
    if (lists_still_complete()) ++timings_.grain_rebuilds_avoided;
    else rebuild_grain_lists();
  }
  if (max_disp2_base_ > 1.0) rebuild_base_lists();  // already relative to each grain's slack
}

template <int D>
void Engine<D>::spatial_sort() {
  auto& s = state_;
  grain_grid_.bin(s.size(), [&](std::size_t i) { return s.pos[i]; });
  const std::uint32_t* const binned = grain_grid_.items();  // cell by cell
  s.permute(std::vector<std::uint32_t>(binned, binned + s.size()));
  lists_valid_ = false;
}

// The bound in kick_and_drift says some pair may have come a skin closer, but that
// needs a grain more than half a skin from the common motion c (the fast ones); any
// two others are safe. So the lists still hold every pair in range unless some fast
// grain i is in range of a partner its lists lack. Its slow partners j are within one
// cell of r_i - c in the grid binned at the build: |(r_i - c) - r_j0| <= |r_i - r_j| +
// |d_j - c| < range + skin/2. Fast partners are checked pairwise. Only the rebuilds'
// timing depends on this, never which pairs feel forces.
template <int D>
bool Engine<D>::lists_still_complete() const {
  const auto& s = state_;
  const std::size_t n = s.size();
  if (fast_count_ == 0 || fast_count_ > std::max<std::size_t>(64, n / 128)) return fast_count_ == 0;
  const double cf = cutoff_factor(p_.law);
  const auto grid = grain_grid_.view();
  const std::uint32_t* const items = grain_grid_.items();
  // Shared by the threads (on one thread it held 1.6% of a two-thread saw2d run's time),
  // each taking the lists of the fast grains drifted on its own CPU: their state, and
  // most of their neighbours', is in its cache. Any thread that finds a missing pair
  // says so, and the others stop at their next grain: the answer is the same. (The
  // flag on a line of its own: the others read it at every grain.)
  struct alignas(64) Flag { std::atomic<bool> v{false}; } missing;
  with_min_image(p_.container, [&](const auto sep) {
    // Whether pair (a, b), in range now, is listed (row min(a, b) is sorted).
    auto listed = [&](std::uint32_t a, std::uint32_t b) {
      const std::uint32_t lo = std::min(a, b), hi = std::max(a, b);
      const std::uint32_t* first = grain_nbr_.data() + grain_start_[lo];
      const std::uint32_t* last = grain_nbr_.data() + grain_start_[lo + 1];
      return std::binary_search(first, last, hi);
    };
    auto in_range = [&](std::uint32_t a, std::uint32_t b) {
      const double sigma = 0.5 * (s.diameter[a] + s.diameter[b]);
      return norm2(sep(s.pos[a], s.pos[b])) < range_squared(cf, sigma);
    };
    on_threads([&] {
      const auto team = static_cast<std::size_t>(omp_get_num_threads());
      const std::size_t lists = fast_per_thread_.size();
      bool complete = true;
      for (auto u = static_cast<std::size_t>(omp_get_thread_num()); u < lists && complete; u += team) {
        const auto& mine = fast_per_thread_[u].grains;
        for (std::size_t f = 0; f < mine.size() && complete; ++f) {
          const std::uint32_t i = mine[f];
          for (const auto& run : grid.runs_around(s.pos[i] - fast_centre_)) {
            if (!complete) break;
            for (std::uint32_t k = grid.slot_begin(run); k < grid.slot_end(run); ++k) {
              const std::uint32_t j = items[k];
              if (j != i && in_range(i, j) && !listed(i, j)) { complete = false; break; }
            }
          }
          // Pairwise, with the fast grains after it in the lists' order.
          auto with = [&](std::uint32_t j) { if (in_range(i, j) && !listed(i, j)) complete = false; };
          for (std::size_t g = f + 1; g < mine.size() && complete; ++g) with(mine[g]);
          for (std::size_t w = u + 1; w < lists && complete; ++w)
            for (const std::uint32_t j : fast_per_thread_[w].grains) with(j);
          if (!complete) missing.v.store(true, std::memory_order_relaxed);
          else complete = !missing.v.load(std::memory_order_relaxed);
        }
      }
    });
  });
  return !missing.v.load();
}

template <int D>
void Engine<D>::rebuild_grain_lists() {
  auto& s = state_;
  const std::size_t n = s.size();
  grain_ref_.resize(n);
  for (int a = 0; a < 3; ++a) drift_centre_[a] = drift_centre_prev_[a] = 0;
  if (n > kOwnerMask)
    throw InputError(fmt::format("{} grains: the neighbour lists take at most {} grains", n, kOwnerMask));
  const auto& box = p_.container;
  // Compressed rows: each thread scans its share of the grains (this_threads_share: one
  // contiguous stretch per thread) into its own buffer, then copies it to its place in
  // grain_nbr_ once the row lengths are known. The rows are the same whatever the
  // thread count, and the arrays stay as small as the lists (fixed-width rows, sized
  // for the fullest one, made the 3D paper bed's pair buffers over 10x larger than needed).
  // The sweep's blocks, one per thread, first: each thread scans its block's rows and
  // counts their pairs that cross into a later block.
  size_blocks();
  const std::size_t blocks = block_start_.size() - 1;
  cross_slot_.resize(n);  // the scan's crossing counts, then the crossing tails' first slots
  grain_start_.resize(n + 1);  // the scan writes every row's count after the first entry
  grain_start_[0] = 0;
  cross_index_.resize(n + 1);
  scan_.resize(static_cast<std::size_t>(std::max(1, omp_get_max_threads())));
  slots_.resize(n);
  grain_grid_.prepare_bin(n, std::max(1, omp_get_max_threads()));
  on_threads([&] {
    const std::int64_t nn = static_cast<std::int64_t>(n);
    // Each thread scans a stretch in proportion to its measured speed (the rows are the
    // same for any stretches), and bins the same stretch first: the grains it drifted
    // last, their positions in its cache.
    const auto [lo, hi] = this_threads_share(nn);
    std::copy(s.pos.begin() + lo, s.pos.begin() + hi, grain_ref_.begin() + lo);
    grain_grid_.bin_share(omp_get_thread_num(), omp_get_num_threads(), static_cast<std::size_t>(lo),
                          static_cast<std::size_t>(hi), [&](std::size_t i) { return s.pos[i]; },
                          [] { threads_barrier(); });
    const auto grid = grain_grid_.view();
    const Vec<D>* const pos = s.pos.data();
    const double* const diam = s.diameter.data();
    std::uint32_t* const start = grain_start_.data();
    // The grains copied into the grid's binned order, so that a run of cells is one
    // stretch of memory.
    for (std::int64_t k = lo; k < hi; ++k) {  // the same share of the slots
      const std::uint32_t j = grid.items[k];
      for (int a = 0; a < D; ++a) slots_.r[a][static_cast<std::size_t>(k)] = pos[j][a];
      slots_.d[static_cast<std::size_t>(k)] = diam[j];
      slots_.index[static_cast<std::size_t>(k)] = j;
    }
    threads_barrier();
    CandidateQuery<D> query;
    query.half_cf = cutoff_factor(p_.law) * 0.5;
    query.skin = p_.skin;
    query.box = &box;
    // The thread's buffers live on its own stack while they grow (no false sharing
    // of vector headers); their capacity is kept for the next build. mine holds the
    // rows, its_owners each slot's row (see grain_owner_).
    const auto me = static_cast<std::size_t>(omp_get_thread_num());
    const auto team = static_cast<std::size_t>(omp_get_num_threads());
    std::vector<std::uint32_t> mine, its_owners;
    mine.swap(scan_[me].rows);
    its_owners.swap(scan_[me].owners);
    std::size_t used = 0;  // mine's size is its capacity; its first `used` entries are rows
    std::uint32_t crossing_here = 0, longest = 0;
    std::uint32_t* const crossing = cross_slot_.data();
    const std::uint32_t* const block_start = block_start_.data();
    // The block of row lo (the stretches are the blocks unless the team is smaller).
    std::size_t blk = static_cast<std::size_t>(
        std::upper_bound(block_start_.begin(), block_start_.end(), static_cast<std::uint32_t>(lo)) -
        block_start_.begin()) - 1;
    for (std::int64_t ii = lo; ii < hi; ++ii) {
      const auto i = static_cast<std::uint32_t>(ii);
      while (blk + 1 < blocks && i >= block_start[blk + 1]) ++blk;
      const std::uint32_t block_hi = block_start[blk + 1];
      const std::size_t row = used;
      query.r = pos[i];
      query.d = diam[i];
      query.i = i;
      const auto runs = grid.runs_of(i);  // the cell it was binned in, and its neighbours
      // Room for every candidate (the test writes each and keeps it or not).
      std::size_t candidates_here = 0;
      for (const auto& run : runs) candidates_here += grid.slot_end(run) - grid.slot_begin(run);
      const std::size_t need = row + candidates_here + kCandidateSlack;
      if (need > mine.size()) {
        mine.resize(std::max(2 * mine.size(), need));
        its_owners.resize(mine.size());
      }
      std::uint32_t* const out = mine.data() + row;
      std::size_t count = 0;
      // The spatial sort numbers the grains cell by cell, so most runs hold only
      // lower partners (skipped whole) or only higher ones; in the others the lower
      // ones are tested too and fail on j > i.
      for (const auto& run : runs) {
        if (grid.top_of(run) <= i) continue;
        count += candidates(slots_, grid.slot_begin(run), grid.slot_end(run), query, out + count);
      }
      // Sorted by partner: the force sum then has one order whichever list it came
      // from (after a restart the lists are rebuilt from scratch).
      sort_row(out, out + count);
      std::size_t own = count;  // the row's partners in its own block
      while (own > 0 && out[own - 1] >= block_hi) --own;
      crossing[i] = static_cast<std::uint32_t>(count - own);
      crossing_here += crossing[i];
      // The slots' row, eight at a time (one store; the next row writes over the rest).
      std::uint32_t* const owner_out = its_owners.data() + row;
      for (std::size_t k = 0; k < count; k += kCandidateSlack)
        for (std::size_t l = 0; l < kCandidateSlack; ++l) owner_out[k + l] = i;
      for (std::size_t k = own; k < count; ++k) owner_out[k] |= kCrossing;
      used = row + count;
      start[i + 1] = static_cast<std::uint32_t>(count);
      longest = std::max(longest, static_cast<std::uint32_t>(count));
    }
    scan_[me].pairs = static_cast<std::uint32_t>(used);
    scan_[me].crossing = crossing_here;
    scan_[me].longest = longest;
    threads_barrier();
    // The rows' places (each thread its own stretch's, after the earlier stretches'),
    // and the crossing pairs' places in pair_force_.
    std::uint32_t at = 0, x_at = 0;
    for (std::size_t u = 0; u < me; ++u) at += scan_[u].pairs, x_at += scan_[u].crossing;
    if (me == 0) {
      std::uint32_t pairs = 0, crossing_pairs = 0, longest_row = 0;
      for (std::size_t u = 0; u < team; ++u) {
        pairs += scan_[u].pairs;
        crossing_pairs += scan_[u].crossing;
        longest_row = std::max(longest_row, scan_[u].longest);
      }
      max_row_ = longest_row;
      grain_nbr_.resize(pairs);
      grain_owner_.resize(pairs);
      lower_cross_.resize(crossing_pairs);
      cross_index_[n] = crossing_pairs;
    }
    const std::uint32_t first_slot = at;
    for (std::int64_t ii = lo; ii < hi; ++ii) {
      const auto i = static_cast<std::size_t>(ii);
      at += start[i + 1];
      start[i + 1] = at;
    }
    threads_barrier();
    std::copy(mine.begin(), mine.begin() + static_cast<std::ptrdiff_t>(used), grain_nbr_.begin() + first_slot);
    std::copy(its_owners.begin(), its_owners.begin() + static_cast<std::ptrdiff_t>(used),
              grain_owner_.begin() + first_slot);
    // The pairs that cross from one block into a later one (few: those near the blocks'
    // ends), seen from both partners.
    for (std::int64_t ii = lo; ii < hi; ++ii) {
      const auto i = static_cast<std::uint32_t>(ii);
      const std::uint32_t p = start[i + 1] - crossing[i];
      crossing[i] = p;
      cross_index_[i] = x_at;
      for (std::uint32_t q = p; q < start[i + 1]; ++q, ++x_at) lower_cross_[x_at] = {grain_nbr_[q], x_at, i};
    }
    mine.swap(scan_[me].rows);
    its_owners.swap(scan_[me].owners);
  });
  // By higher partner, then by lower partner (q ascends with it).
  std::sort(lower_cross_.begin(), lower_cross_.end(),
            [](const LowerCross& x, const LowerCross& y) { return x.j != y.j ? x.j < y.j : x.q < y.q; });
  if (cross_ready_.size() != blocks) cross_ready_ = std::vector<Ready>(blocks);
  lower_block_.resize(blocks + 1);
  for (std::size_t b = 0; b <= blocks; ++b)
    lower_block_[b] = static_cast<std::uint32_t>(
        std::lower_bound(lower_cross_.begin(), lower_cross_.end(), block_start_[b],
                         [](const LowerCross& x, std::uint32_t j) { return x.j < j; }) -
        lower_cross_.begin());
  const std::size_t crossing = cross_index_[n];
  pair_force_.resize(crossing);
  pair_torque_.resize(p_.damping.transverse ? crossing : 0);
  ++timings_.grain_rebuilds;
}

// Block b (swept by thread b) gets share b of the grains: equal shares at first, then
// each build moves the shares half way towards the threads' measured speeds (grains swept
// per second since the last build), so that one slow stretch moves the boundaries little.
template <int D>
void Engine<D>::size_blocks() {
  const std::size_t n = state_.size();
  const std::size_t blocks = static_cast<std::size_t>(std::max(1, omp_get_max_threads()));
  if (block_share_.size() != blocks || block_start_.size() != blocks + 1 || sweep_clock_.size() != blocks) {
    block_share_.assign(blocks, 1.0 / static_cast<double>(blocks));
  } else if (blocks > 1) {
    std::vector<double> speed(blocks);
    double total = 0;
    for (std::size_t b = 0; b < blocks; ++b) {
      const double grains = block_start_[b + 1] - block_start_[b];
      speed[b] = sweep_clock_[b].seconds > 0 ? grains / sweep_clock_[b].seconds : 0;
      total += speed[b];
    }
    if (std::all_of(speed.begin(), speed.end(), [](double x) { return x > 0; })) {
      double sum = 0;
      for (std::size_t b = 0; b < blocks; ++b) {
        block_share_[b] = std::max(0.25 / static_cast<double>(blocks), 0.5 * (block_share_[b] + speed[b] / total));
        sum += block_share_[b];
      }
      for (double& x : block_share_) x /= sum;
    }
  }
  sweep_clock_.assign(blocks, SweepClock{});
  block_start_.resize(blocks + 1);
  for (std::size_t b = 0; b <= blocks; ++b)
    block_start_[b] = static_cast<std::uint32_t>(share_start(b, blocks, static_cast<std::int64_t>(n)));
}

// Where share b of n items starts when `parts` threads share them out by block_share_
// (equal shares while there is none for that many threads). Ascending in b, from 0 to n.
template <int D>
std::int64_t Engine<D>::share_start(std::size_t b, std::size_t parts, std::int64_t n) const {
  if (b >= parts) return n;
  if (block_share_.size() != parts) return n * static_cast<std::int64_t>(b) / static_cast<std::int64_t>(parts);
  double cumulative = 0;
  for (std::size_t k = 0; k < b; ++k) cumulative += block_share_[k];
  return std::clamp<std::int64_t>(std::llround(cumulative * static_cast<double>(n)), 0, n);
}

// The calling thread's stretch [first, last) of n items, inside a parallel part.
template <int D>
std::pair<std::int64_t, std::int64_t> Engine<D>::this_threads_share(std::int64_t n) const {
  const auto me = static_cast<std::size_t>(omp_get_thread_num());
  const auto team = static_cast<std::size_t>(omp_get_num_threads());
  return {share_start(me, team, n), share_start(me + 1, team, n)};
}

template <int D>
void Engine<D>::rebuild_base_lists() {
  auto& s = state_;
  const std::size_t n = s.size();
  const double zb = base_offset();
  const std::int64_t nn = static_cast<std::int64_t>(n);
  base_ref_.resize(n);
  base_start_.resize(n + 1);
  base_start_[0] = 0;
  // Base grains never move in the base frame, so a grain's list stays complete until
  // the grain itself has moved a full skin (not half, as for two moving grains); a
  // grain above the base's reach may move that much further. Stored as 1 / slack^2.
  base_inv_slack2_.resize(n);
  if (p_.base.size() == 0) {
    std::fill(base_start_.begin(), base_start_.end(), 0u);
    std::fill(base_inv_slack2_.begin(), base_inv_slack2_.end(), 0.0);
    for (std::size_t i = 0; i < n; ++i) base_ref_[i] = base_frame(s.pos[i], zb);
    return;
  }
  const double cf = cutoff_factor(p_.law);
  const double top = p_.base.top();
  base_tally_.assign(static_cast<std::size_t>(std::max(1, omp_get_max_threads())), BaseTally{});
  // Each thread its share of the grains, here and in the compression below (everything
  // per grain is done by the thread whose share it is in, no pass of one thread over all).
  while (true) {
    const auto cap = static_cast<std::size_t>(base_cap_);
    base_scratch_.resize(n * cap);
    std::atomic<bool> overflow{false};
    auto build = [&](const auto& map) {
      on_threads([&] {
      const auto [lo, hi] = this_threads_share(nn);
      bool over = false;
      std::uint32_t rows = 0, pairs = 0;
      std::vector<std::uint32_t> found;  // a row's candidates
      const double* const base_s = p_.base.s.data();
      const double* const base_z = p_.base.z.data();
      const auto bgrid = base_grid_.view();
      for (std::int64_t ii = lo; ii < hi; ++ii) {
        const auto i = static_cast<std::size_t>(ii);
        base_ref_[i] = base_frame(s.pos[i], zb);
        const double reach = cf * 0.5 * (s.diameter[i] + p_.base.diameter) + p_.skin;
        const Vec<2> q = map.profile(s.pos[i], zb);
        const double slack = p_.skin + std::max(0.0, q[1] - (top + reach));
        base_inv_slack2_[i] = 1.0 / (slack * slack);
        std::uint32_t count = 0;
        if (q[1] < top + reach) {
          const auto runs = bgrid.runs_around(q);
          std::size_t candidates_here = 0;
          for (const auto& run : runs) candidates_here += bgrid.slot_end(run) - bgrid.slot_begin(run);
          if (found.size() < candidates_here) found.resize(2 * candidates_here);
          // Each candidate written, kept or not without a branch (as in the grain lists).
          for (const auto& run : runs) {
            for (std::uint32_t slot = bgrid.slot_begin(run); slot < bgrid.slot_end(run); ++slot) {
              const std::uint32_t k = bgrid.items[slot];
              const double dsv = map.ds(q[0], base_s[k]);
              const double dz = q[1] - base_z[k];
              found[count] = k;
              count += static_cast<std::uint32_t>(dsv * dsv + dz * dz < reach * reach);
            }
          }
          if (count > cap) {
            over = true;
            count = 0;
          }
          std::uint32_t* row = base_scratch_.data() + i * cap;
          std::copy(found.begin(), found.begin() + count, row);
          sort_row(row, row + count);
        }
        base_start_[i + 1] = count;
        rows += count > 0 ? 1 : 0;
        pairs += count;
      }
      base_tally_[static_cast<std::size_t>(omp_get_thread_num())] = {rows, pairs};
      if (over) overflow.store(true, std::memory_order_relaxed);
      });
    };
    if (p_.mapping == BaseMapping::radial) build(RadialMap<D>{});
    else build(PlanarMap<D>{p_.base_period});
    if (!overflow.load()) break;
    base_cap_ *= 2;
  }
  // Compressed: the rows of consecutive grains next to each other (the force sweep reads
  // them in order; rows at a fixed stride, mostly empty, cost a cache miss each in a
  // large bed: 13% of a 10^5-grain sweep's samples sat on that load).
  std::uint32_t rows = 0, pairs = 0;
  for (const auto& t : base_tally_) rows += t.rows, pairs += t.pairs;
  base_rows_.resize(rows);
  base_nbr_.resize(pairs);
  const auto cap = static_cast<std::size_t>(base_cap_);
  on_threads([&] {
    const auto me = static_cast<std::size_t>(omp_get_thread_num());
    std::uint32_t row_at = 0, at = 0;  // after the earlier shares' rows and pairs
    for (std::size_t u = 0; u < me; ++u) row_at += base_tally_[u].rows, at += base_tally_[u].pairs;
    for (auto [ii, ii_end] = this_threads_share(nn); ii < ii_end; ++ii) {
      const auto i = static_cast<std::size_t>(ii);
      const std::uint32_t count = base_start_[i + 1];
      if (count > 0) base_rows_[row_at++] = static_cast<std::uint32_t>(i);
      std::copy(base_scratch_.begin() + static_cast<std::ptrdiff_t>(i * cap),
                base_scratch_.begin() + static_cast<std::ptrdiff_t>(i * cap + count), base_nbr_.begin() + at);
      at += count;
      base_start_[i + 1] = at;
    }
  });
  ++timings_.base_rebuilds;
}

template <int D>
[[gnu::always_inline]] inline Vec<D> Engine<D>::external_force(std::size_t i, double drag) const {
  return gravity_and_drag(p_.g, state_.inv_mass[i], state_.vel[i], drag);
}

template <int D>
double Engine<D>::settle_drag_now() const {
  return state_.time < 0.0 ? p_.settle_drag : 0.0;
}

template <int D>
template <typename Engine<D>::After Then>
void Engine<D>::forces() {
  auto& s = state_;
  const auto& box = p_.container;
  const auto& base = p_.base;
  constexpr bool Kick = Then != After::nothing;
  constexpr bool Drifting = Then == After::kick_and_drift;
  if (staged_.size() < static_cast<std::size_t>(std::max(1, omp_get_max_threads())))
    staged_.resize(static_cast<std::size_t>(std::max(1, omp_get_max_threads())));
  if (max_row_ + static_cast<std::size_t>(base_cap_) > Staged::kCap)
    throw InstabilityError(fmt::format(
        "a grain has {} neighbours and up to {} base contacts within its interaction range plus the skin, more "
        "than the {} one force pass can hold (grain sizes too far apart, or grains crushed together)",
        max_row_, base_cap_, Staged::kCap));
  if constexpr (Drifting) prepare_drift();
  worst_.resize(static_cast<std::size_t>(std::max(1, omp_get_max_threads())));  // each thread writes its own
  const std::uint64_t sweep = ++sweep_epoch_;
  // Everything the loops read is private to each thread (the copies and the array
  // pointers below), so no use goes through the closure or OpenMP's shared block.
  // transverse: std::true_type or std::false_type. Without the transverse force no
  // contact makes a torque, so the pair torques are neither stored nor summed (the
  // torques stay exactly zero, as they would from summing zeros).
  auto kernel = [&](const auto law_in, const auto map_in, const auto sep_in, const auto transverse) {
    constexpr bool Tr = decltype(transverse)::value;
    const auto drift_in = drift_of(sep_in);
    on_threads([&] {
      // The thread's time for its whole part (the crossing pairs it computes included),
      // which the next build's block sizes even out.
      const auto part_t0 = Clock::now();
      const auto law = law_in;
      const auto map = map_in;
      const auto sep = sep_in;
      const auto drift = drift_in;
      const double zb = base_offset();
      const double vb = base_velocity();
      const double cf = law.cutoff_factor();  // the kernel's own law: a constant for most laws
      const DampingParams damp = p_.damping;
      const double drag = settle_drag_now();
      const double h = 0.5 * p_.dt;
      const auto blocks = static_cast<int>(block_start_.size()) - 1;
      double overlap = 0;  // this thread's largest (the largest contact's, in worst)
      // Raw array pointers, read once.
      const Vec<D>* const pos = s.pos.data();
      Vec<D>* const vel = s.vel.data();
      Spin<D>* const spin = s.spin.data();
      const double* const diam = s.diameter.data();
      const double* const inv_mass = s.inv_mass.data();
      const double* const inv_inertia = s.inv_inertia.data();
      Vec<D>* const force = s.force.data();
      Spin<D>* const torque = s.torque.data();
      const std::uint32_t* const g_start = grain_start_.data();
      const std::uint32_t* const g_nbr = grain_nbr_.data();
      const std::uint32_t* const g_owner = grain_owner_.data();
      const std::uint32_t* const x_index = cross_index_.data();
      const LowerCross* const lower = lower_cross_.data();
      const std::uint32_t* const lower_block = lower_block_.data();
      const std::uint32_t* const block_start = block_start_.data();
      Ready* const ready = cross_ready_.data();
      Vec<D>* const pf = pair_force_.data();
      Spin<D>* const pt = pair_torque_.data();
      const std::uint32_t* const b_start = base_start_.data();
      const std::uint32_t* const base_rows_begin = base_rows_.data();
      const std::uint32_t* const base_rows_end = base_rows_begin + base_rows_.size();
      const std::uint32_t* const b_nbr = base_nbr_.data();
      const double* const base_s = base.s.data();
      const double* const base_z = base.z.data();
      const double base_d = base.diameter;
      const double g = p_.g;
      const int nthreads = omp_get_num_threads();
      const int t = omp_get_thread_num();
      DriftTally tally;
      if constexpr (Drifting) drift_begin(static_cast<std::size_t>(t), static_cast<std::size_t>(nthreads));
      if (t == 0)
        for (auto u = static_cast<std::size_t>(nthreads); u < worst_.size(); ++u) worst_[u] = WorstContact{};
      std::vector<std::uint32_t>* const fast = Drifting ? &fast_per_thread_[static_cast<std::size_t>(t)].grains : nullptr;
      // Rows staged together: kChunk, or fewer where their list entries (pairs and base
      // partners: at most that many contacts are staged) would not fit. Each chunk's loops
      // start and end once (their set-up and the vector loop's tail), so long chunks pay
      // off: on saw2d 32, 64 and 128 rows were each about 3% faster than half as many, 256
      // no faster. A multiple of 8 rows leaves the drift's vector loop no scalar tail.
      constexpr std::uint32_t kChunk = 128;
      Staged& st = staged_[static_cast<std::size_t>(t)];
      auto chunk_end = [&](std::uint32_t lo, std::uint32_t block_hi) {
        std::uint32_t hi = std::min(block_hi, lo + kChunk);
        while (hi > lo + 1 && (g_start[hi] - g_start[lo]) + (b_start[hi] - b_start[lo]) > Staged::kCap)
          hi = lo + (hi - lo) / 2;
        return hi;
      };
      st.reserve();
      double* const sc = st.columns.data();
      std::uint32_t* const si = st.i.data();
      std::uint32_t* const sj = st.j.data();
      auto col = [sc](int c) __attribute__((always_inline)) { return Staged::column(sc, c); };

      // Each grain's force is summed in one order whatever the thread count: gravity
      // (and settling drag), its lower partners in ascending order, its own row (its
      // higher partners, ascending), then the base. Each thread sweeps its blocks of
      // grains (one per thread, fixed at the list build) in ascending order, adding each
      // pair's force to both grains at once (a grain's lower partners in its block come
      // before it, so its sum is complete when the sweep reaches it, and it can be kicked
      // and drifted there: nothing reads it later in the sweep). The pairs that reach into
      // a later block are computed first, into the pair buffers, and taken from there by
      // both sides in their places in that order. Pairs out of range add nothing
      // (skipping them leaves the sums' bits as adding zeros would: a sum that starts at
      // +0 never becomes -0).
      // A pair in range: the force on i, its torque per diameter and the distance, from
      // the separation d = r_i - r_j, v_ij and the spins' half sum (spin_half, 3D; 2D).
      struct PairForce { Vec<D> f; Spin<D> t{}; double r; };
      // The transverse flag as a constant of this kernel, so that no test of it is left
      // in the force loop to keep the compiler from vectorising it.
      const DampingParams damp_tr = [&] { DampingParams x = damp; x.transverse = Tr; return x; }();
      auto pair_force = [&](const Vec<D>& d, double r2, double sigma, const Vec<D>& v_ij,
                            const Spin<D>& spin_half) __attribute__((always_inline)) {
        PairForce out;
        out.r = std::sqrt(r2);
        const Vec<D> unit = d * (1.0 / out.r);
        if constexpr (Tr) {
          // Component by component (a whole-struct copy here kept GCC from vectorising).
          const ContactForce<D> c = contact_force(law, damp_tr, unit, out.r, sigma, v_ij, spin_half);
          for (int a = 0; a < D; ++a) out.f[a] = c.force[a];
          if constexpr (D == 2) out.t = c.torque_per_diameter;
          else for (int a = 0; a < 3; ++a) out.t[a] = c.torque_per_diameter[a];
        } else {
          const double normal = normal_force(law, damp_tr, unit, out.r, sigma, v_ij);
          for (int a = 0; a < D; ++a) out.f[a] = unit[a] * normal;
        }
        return out;
      };
      // The largest overlap, and which contact made it (for the error message).
      WorstContact worst;
      auto note = [&](double r, double sigma, std::uint32_t i, std::uint32_t j) __attribute__((always_inline)) {
        const double before = overlap;
        note_overlap(r, sigma, overlap);
        if (overlap != before) worst = {overlap, i, j, false};
      };
      // 1. The pairs that cross into this thread's blocks from earlier ones (few, none on
      // one thread), computed before any grain moves, by the thread of the higher
      // partner's block; it then says so. The lower partner's thread waits for that only
      // when it reaches its first row with such pairs (at the end of its sweep, normally
      // long after), not at a barrier of all threads. The lower partners' state was last
      // written on another core: all of it is asked for first, so that its transfers
      // overlap (a transfer costs 75 - 450 ns on these VMs; one after another, the 20 or so
      // pairs of a two-thread saw2d step held that thread 1.3 - 1.8 us a step).
      for (int b = t; b < blocks; b += nthreads)
        for (std::uint32_t e = lower_block[b]; e < lower_block[b + 1]; ++e) {
          const std::uint32_t i = lower[e].i;
          __builtin_prefetch(&pos[i]);
          __builtin_prefetch(&vel[i]);
          __builtin_prefetch(&spin[i]);
        }
      for (int b = t; b < blocks; b += nthreads) {
        for (std::uint32_t e = lower_block[b]; e < lower_block[b + 1]; ++e) {
          const LowerCross x = lower[e];
          const std::uint32_t i = x.i, j = x.j;
          const double di = diam[i];
          const Vec<D> d = sep(pos[i], pos[j]);
          const double sigma = 0.5 * (di + diam[j]);
          const double r2 = norm2(d);
          PairForce c{};
          if (r2 < range_squared(cf, sigma)) {
            c = pair_force(d, r2, sigma, vel[i] - vel[j], (spin[i] * di + spin[j] * diam[j]) * 0.5);
            note(c.r, sigma, i, j);
          }
          pf[x.q] = c.f;
          if constexpr (Tr) pt[x.q] = c.t;
        }
        ready[b].sweep.store(sweep, std::memory_order_release);
      }
      for (int b = t; b < blocks; b += nthreads) {
        const std::uint32_t block_lo = block_start[b], block_hi = block_start[b + 1];
        // The block's first row with crossing pairs (block_hi if none: rows before it hold
        // none, so share its index), before which the later blocks' threads must have
        // computed them.
        const std::uint32_t* const x_lo = x_index + block_lo;
        std::uint32_t first_crossing = block_hi;
        if (*x_lo != x_index[block_hi])
          first_crossing = static_cast<std::uint32_t>(std::upper_bound(x_lo + 1, x_index + block_hi + 1, *x_lo) - x_index - 1);
        // The block's first grain with base partners (the chunks take them in order).
        const std::uint32_t* next_base_row = std::lower_bound(base_rows_begin, base_rows_end, block_lo);
        // 2. Each grain's sum starts with gravity and the pairs from earlier blocks (its
        // first lower partners: they ascend).
        for (std::uint32_t i = block_lo; i < block_hi; ++i) {
          force[i] = gravity_and_drag(g, inv_mass[i], vel[i], drag);
          torque[i] = Spin<D>{};
        }
        for (std::uint32_t e = lower_block[b]; e < lower_block[b + 1]; ++e) {
          const LowerCross x = lower[e];
          force[x.j] -= pf[x.q];
          if constexpr (Tr) torque[x.j] += pt[x.q] * diam[x.j];
        }
        // 3. The sweep, a chunk of rows at a time. Their in-range contacts are staged
        // (the chunk's pairs in list order, then its base contacts; each written whether in
        // range or not and kept or not without a branch: a branch on the range test
        // mispredicts often), their forces computed in one loop with no branch per contact
        // (vectorised: the roots and divisions of several contacts in one instruction),
        // then added to the grains. The pairs are staged and added in loops over the whole
        // chunk, not row by row (rows hold one to four pairs; measured on one thread: 0.984
        // of the time of row-by-row loops, from the adding and the kicks; the base contacts
        // in one loop were slower, 1.03). The sums keep their order: grain i's terms come from
        // rows <= i only, so adding the chunk's pairs in list order, then the rows'
        // crossing pairs, then the base contacts, adds each grain's lower partners, its
        // own pairs, its crossing pairs and its base contacts in that order, as a row by
        // row sweep does. Staging reads only the chunk's rows and their higher partners,
        // which no row has kicked or drifted yet (that comes after the chunk's sums).
        for (std::uint32_t chunk_lo = block_lo, chunk_hi; chunk_lo < block_hi; chunk_lo = chunk_hi) {
          chunk_hi = chunk_end(chunk_lo, block_hi);
          if (chunk_hi > first_crossing) {
            for (int c = b + 1; c < blocks; ++c) Team::wait_until(ready[c].sweep, sweep);
            first_crossing = block_hi;  // waited
          }
          std::uint32_t m = stage_pairs<Tr>(g_start[chunk_lo], g_start[chunk_hi], g_owner, g_nbr, pos, vel, spin,
                                            diam, cf, sep, si, sj, sc);
          const std::uint32_t pairs = m;
          // The base contacts row by row, from the list of rows that have some (most have
          // none: a test of every row held 2.3% of a one-thread saw2d step's samples), and
          // what a grain's contacts share (its profile point: a root for a torus) is worked
          // out once. Each candidate writes its separation and r^2 and is kept by the range
          // test; then what the row's kept contacts share (the grain, v_i - v_b, the spins'
          // half sum, sigma) is written eight entries at a time, one vector store a column
          // (the columns have room past kCap; the next row writes over the rest). On saw2d
          // (per step 2556 candidates, 1052 kept, 296 rows) that is 3 stores a candidate and
          // 5 a row, against 9 a candidate written whole: about 2.5 times fewer.
          for (; next_base_row < base_rows_end && *next_base_row < chunk_hi; ++next_base_row) {
            const std::uint32_t i = *next_base_row;
            const std::uint32_t kb_lo = b_start[i], kb_hi = b_start[i + 1];
            const Vec<D> ri = pos[i];
            const Vec<2> qi = map.profile(ri, zb);
            const BasePartner<D> bp = base_partner(vel[i], spin[i], diam[i], base_d, vb);
            const double range2 = range_squared(cf, bp.sigma);
            const std::uint32_t row_m = m;
            for (std::uint32_t kb = kb_lo; kb < kb_hi; ++kb) {
              const std::uint32_t bk = b_nbr[kb];
              double r2;
              const Vec<D> d = base_separation(map, ri, qi, base_s[bk], base_z[bk], r2);
              for (int a = 0; a < D; ++a) col(Staged::kD + a)[m] = d[a];
              col(Staged::kR2)[m] = r2;
              m += r2 < range2 ? 1 : 0;
            }
            for (std::uint32_t k = row_m; k < m; k += Staged::kRowFill)
              for (std::uint32_t l = k; l < k + Staged::kRowFill; ++l) {
                si[l] = i;
                for (int a = 0; a < D; ++a) col(Staged::kV + a)[l] = bp.v_ij[a];
                if constexpr (Tr) Staged::put_spin(sc, Staged::kSh, l, bp.spin_half);
                col(Staged::kSigma)[l] = bp.sigma;
              }
          }
          // Whether a contact may overlap more than the largest so far (found without a
          // branch per contact; which one, and by how much, is looked up only then).
          const double overlap_so_far = overlap;
          int deeper = 0;
#pragma GCC ivdep
          for (std::uint32_t k = 0; k < m; ++k) {
            Vec<D> d, v;
            for (int a = 0; a < D; ++a) {
              d[a] = col(Staged::kD + a)[k];
              v[a] = col(Staged::kV + a)[k];
            }
            Spin<D> spin_half{};
            if constexpr (Tr) spin_half = Staged::spin_at(sc, Staged::kSh, k);
            const double sigma = col(Staged::kSigma)[k];
            const PairForce c = pair_force(d, col(Staged::kR2)[k], sigma, v, spin_half);
            for (int a = 0; a < D; ++a) col(Staged::kF + a)[k] = c.f[a];
            if constexpr (Tr) Staged::put_spin(sc, Staged::kT, k, c.t);
            col(Staged::kR)[k] = c.r;
            deeper |= static_cast<int>(sigma - c.r > overlap_so_far * sigma);
          }
          auto force_of = [&](std::uint32_t k) __attribute__((always_inline)) {
            Vec<D> out;
            for (int a = 0; a < D; ++a) out[a] = col(Staged::kF + a)[k];
            return out;
          };
          auto torque_of = [&](std::uint32_t k) __attribute__((always_inline)) {
            return Staged::spin_at(sc, Staged::kT, k);
          };
          for (std::uint32_t k = 0; k < pairs; ++k) {
            const std::uint32_t i = si[k], j = sj[k];
            const Vec<D> fk = force_of(k);
            force[i] += fk;
            force[j] -= fk;
            if constexpr (Tr) {
              const Spin<D> tk = torque_of(k);
              torque[i] += tk * diam[i];
              torque[j] += tk * diam[j];
            }
          }
          if (x_index[chunk_lo] != x_index[chunk_hi]) {
            for (std::uint32_t i = chunk_lo; i < chunk_hi; ++i)
              for (std::uint32_t q = x_index[i]; q < x_index[i + 1]; ++q) {
                force[i] += pf[q];
                if constexpr (Tr) torque[i] += pt[q] * diam[i];
              }
          }
          for (std::uint32_t k = pairs; k < m; ++k) {
            const std::uint32_t i = si[k];
            force[i] += force_of(k);
            if constexpr (Tr) torque[i] += torque_of(k) * diam[i];
          }
          if (deeper) {
            for (std::uint32_t k = 0; k < m; ++k) {
              const double before = overlap;
              note_overlap(col(Staged::kR)[k], col(Staged::kSigma)[k], overlap);
              if (overlap != before) worst = {overlap, si[k], k < pairs ? sj[k] : 0, k >= pairs};
            }
          }
          // Every pair of the chunk's grains is in: kick them (their higher partners, not
          // yet kicked, read their velocities no more), and inside advance start their next step.
          if constexpr (Kick) {
            if constexpr (Drifting) {
              drift.template rows<true>(chunk_lo, chunk_hi, tally, *fast);
            } else {
              for (std::uint32_t i = chunk_lo; i < chunk_hi; ++i) {
                vel[i] += force[i] * (h * inv_mass[i]);
                spin[i] += torque[i] * (h * inv_inertia[i]);
              }
            }
          }
        }
      }
      if constexpr (Drifting) drift_tally_[static_cast<std::size_t>(t)] = tally;
      worst_[static_cast<std::size_t>(t)] = worst;
      if (nthreads > 1 && static_cast<std::size_t>(t) < sweep_clock_.size())
        sweep_clock_[static_cast<std::size_t>(t)].seconds += seconds_since(part_t0);
    });
  };
  with_min_image(box, [&](const auto sep) {
    std::visit(
        [&](const auto& law) {
          auto with_transverse = [&](const auto map) {
            if (p_.damping.transverse) kernel(law, map, sep, std::true_type{});
            else kernel(law, map, sep, std::false_type{});
          };
          if (p_.mapping == BaseMapping::radial) with_transverse(RadialMap<D>{});
          else with_transverse(PlanarMap<D>{p_.base_period});
        },
        p_.law);
  });
  double overlap = 0;
  for (const auto& w : worst_) overlap = std::max(overlap, w.overlap);
  max_overlap_ = overlap;
  if (overlap > p_.max_overlap) {
    // The worst contact (the first thread's on a tie), named from before the drift.
    const WorstContact* w = &worst_[0];
    for (const auto& c : worst_) if (c.overlap > w->overlap) w = &c;
    report_overlap(*w);
  }
  if constexpr (Drifting) finish_drift();
}

template <int D>
void Engine<D>::report_overlap(const WorstContact& w) const {
  const auto& s = state_;
  const std::string who = w.base ? fmt::format("grain id {} and the base", s.id[w.i])
                                 : fmt::format("grains id {} and id {}", s.id[w.i], s.id[w.j]);
  throw InstabilityError(fmt::format(
      "step {} (time {:.6g}): {} overlap by {:.0f}% of their mean diameter (dt too large for the "
      "contact stiffness?)", s.step, s.time, who, 100.0 * max_overlap_));
}

template <int D>
void Engine<D>::compute_forces_reference() {
  auto& s = state_;
  const std::size_t n = s.size();
  const double zb = base_offset();
  const double vb = base_velocity();
  const double cf = cutoff_factor(p_.law);
  const auto& box = p_.container;
  double overlap = 0;
  auto kernel = [&](const auto& law, const auto& map) {
    for (std::size_t i = 0; i < n; ++i) {
      Vec<D> f = external_force(i, settle_drag_now());
      Spin<D> tq{};
      const double di = s.diameter[i];
      for (std::size_t j = 0; j < n; ++j) {
        if (j == i) continue;
        const Vec<D> d = box.separation(s.pos[i], s.pos[j]);
        const double sigma = 0.5 * (di + s.diameter[j]);
        add_contact<D>(law, p_.damping, d, norm2(d), sigma, range_squared(cf, sigma), s.vel[i] - s.vel[j],
                       (s.spin[i] * di + s.spin[j] * s.diameter[j]) * 0.5, di, f, tq, overlap);
      }
      const Vec<2> q = map.profile(s.pos[i], zb);
      const BasePartner<D> bp = base_partner(s.vel[i], s.spin[i], di, p_.base.diameter, vb);
      for (std::size_t b = 0; b < p_.base.size(); ++b) {
        double r2;
        const Vec<D> d = base_separation(map, s.pos[i], q, p_.base.s[b], p_.base.z[b], r2);
        add_contact<D>(law, p_.damping, d, r2, bp.sigma, range_squared(cf, bp.sigma), bp.v_ij, bp.spin_half, di,
                       f, tq, overlap);
      }
      s.force[i] = f;
      s.torque[i] = tq;
    }
  };
  std::visit(
      [&](const auto& law) {
        if (p_.mapping == BaseMapping::radial) kernel(law, RadialMap<D>{});
        else kernel(law, PlanarMap<D>{p_.base_period});
      },
      p_.law);
  max_overlap_ = overlap;
}

template class Engine<2>;
template class Engine<3>;

}  // namespace granseg
