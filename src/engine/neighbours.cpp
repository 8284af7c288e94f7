#include "engine/neighbours.hpp"

#include <algorithm>
#include <cmath>

#include "engine/parallel.hpp"

namespace granseg {

template <int D>
Neighbours<D>::Neighbours(const EngineParams<D>& p) {
  const double cf = cutoff_factor(p.law);
  grains_.configure(p.container, cf * p.max_diameter + p.skin);
  base_.configure(p.base, p.base_period, cf * 0.5 * (p.max_diameter + p.base.diameter) + p.skin);
}

template <int D>
void Neighbours<D>::build(const State<D>& s, const EngineParams<D>& p, double zb, StepTimings& t) {
  rebuild_grains(s, p, t);
  rebuild_base(s, p, zb, t);
  valid_ = true;
}

template <int D>
void Neighbours<D>::rebuild_grains(const State<D>& s, const EngineParams<D>& p, StepTimings& t) {
  for (int a = 0; a < 3; ++a) drift_centre_[a] = drift_centre_prev_[a] = 0;
  blocks_.resize(s.size(), thread_count());
  grains_.build(s, blocks_, cutoff_factor(p.law), p.skin, p.container);
  ++t.grain_rebuilds;
}

template <int D>
void Neighbours<D>::rebuild_base(const State<D>& s, const EngineParams<D>& p, double zb, StepTimings& t) {
  base_.build(s, blocks_, p.base, p.mapping, p.base_period, zb, cutoff_factor(p.law), p.skin);
  if (p.base.size() > 0) ++t.base_rebuilds;
}

// Any common vector c gives a bound, |d_i - d_j| <= |d_i - c| + |d_j - c|: measured from a
// guess of the bed's common motion it is tighter than twice the largest displacement
// (the base throws the bed up and catches it every cycle) and than the displacements'
// box's diagonal (the fastest grains along each axis are seldom one grain).
template <int D>
DriftRefs<D> Neighbours<D>::drift_refs(const EngineParams<D>& p) {
  for (int a = 0; a < D; ++a) guess_[a] = 2.0 * drift_centre_[a] - drift_centre_prev_[a];
  DriftRefs<D> r;
  r.have_refs = valid_;
  r.centre = guess_;
  r.half_skin2 = 0.25 * p.skin * p.skin;
  r.grain_ref = grains_.ref();
  r.base_ref = base_.ref();
  r.base_inv_slack2 = base_.inv_slack2();
  return r;
}

// Two bounds on how much closer any pair can have come: twice the largest displacement
// from the guess, and the diagonal of the displacements' box; the smaller counts.
template <int D>
void Neighbours<D>::note_drift(const DriftTally& all) {
  double spread2 = 0;
  for (int a = 0; a < D; ++a) spread2 += (all.hi[a] - all.lo[a]) * (all.hi[a] - all.lo[a]);
  grain_drift_ = std::min(2.0 * std::sqrt(all.dc), std::sqrt(spread2));
  for (int a = 0; a < D; ++a) {
    drift_centre_prev_[a] = drift_centre_[a];
    drift_centre_[a] = 0.5 * (all.lo[a] + all.hi[a]);
  }
  max_disp2_base_ = all.db;
}

template <int D>
bool Neighbours<D>::bounds_finite() const {
  return std::isfinite(grain_drift_) && std::isfinite(max_disp2_base_);
}

template <int D>
void Neighbours<D>::refresh(State<D>& s, const EngineParams<D>& p, double zb, std::span<const FastList> fast,
                            std::size_t fast_count, StepTimings& t) {
  if (p.sort_every > 0 && s.step % p.sort_every == 0) {
    s.permute(grains_.cell_order(s));
    valid_ = false;
  }
  if (!valid_) {
    build(s, p, zb, t);
    return;
  }
  if (blocks_.count() != thread_count()) {
    rebuild_grains(s, p, t);  // the thread count changed: new blocks for the sweep
  } else if (grain_drift_ > p.skin) {
    if (grains_.still_complete(s, fast, fast_count, guess_, cutoff_factor(p.law), p.container))
      ++t.grain_rebuilds_avoided;
    else
      rebuild_grains(s, p, t);
  }
  if (max_disp2_base_ > 1.0) rebuild_base(s, p, zb, t);  // already relative to each grain's slack
}

template class Neighbours<2>;
template class Neighbours<3>;

}  // namespace granseg
