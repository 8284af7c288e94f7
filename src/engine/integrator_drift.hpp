#pragma once
// Integrator<D>::Drift's loops (included by integrator.hpp: the force sweep instantiates
// them for its own separations).
#include "engine/integrator.hpp"

namespace granseg {

template <int D>
template <class Sep>
template <bool Closing>
void Integrator<D>::Drift<Sep>::rows(std::uint32_t lo, std::uint32_t hi, DriftTally& t,
                                     std::vector<std::uint32_t>& fast) const {
  if constexpr (D == 2) {
    if (box->openings.empty() && box->kind[1] == Boundary::open) {
      for (std::uint32_t b = lo; b < hi; b += kRows) {
        const std::uint32_t e = std::min(hi, b + kRows);
        if (refs.have_refs) rows_2d<Closing, true>(b, e, t, fast);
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

template <int D>
template <class Sep>
void Integrator<D>::Drift<Sep>::operator()(std::uint32_t i, Vec<D> v, Spin<D> w, const Vec<D>& f,
                                           const Spin<D>& tq, DriftTally& t, std::vector<std::uint32_t>& fast) const {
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
  if (!refs.have_refs) return;
  const Vec<D> moved = sep(r, refs.grain_ref[i]);
  const double mc = norm2(moved - refs.centre);
  t.dc = std::max(t.dc, mc);
  if (mc > refs.half_skin2) fast.push_back(i);
  for (int a = 0; a < D; ++a) {
    t.lo[a] = std::min(t.lo[a], moved[a]);
    t.hi[a] = std::max(t.hi[a], moved[a]);
  }
  Vec<D> rb = r;
  rb[D - 1] -= zb_next;
  t.db = std::max(t.db, norm2(sep(rb, refs.base_ref[i])) * refs.base_inv_slack2[i]);
}

template <int D>
template <class Sep>
template <bool Closing, bool Refs>
void Integrator<D>::Drift<Sep>::rows_2d(std::uint32_t lo, std::uint32_t hi, DriftTally& t,
                                        std::vector<std::uint32_t>& fast) const {
  const auto X = box->axis(0);  // periodic only if Sep is; z is open (see rows)
  const double cx = refs.centre[0], cz = refs.centre[1];
  const double hh = h, step = dt, top = ztop, floor = zfloor, zb = zb_next, fast2 = refs.half_skin2;
  Vec<D>* const p = pos;
  Vec<D>* const u = vel;
  double* const w = spin;
  const Vec<D>* const f = force;
  const double* const tq = torque;
  const double* const im = inv_mass;
  const double* const ii = inv_inertia;
  const Vec<D>* const g = refs.grain_ref;
  const Vec<D>* const b = refs.base_ref;
  const double* const slack = refs.base_inv_slack2;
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

}  // namespace granseg
