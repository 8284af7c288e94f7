#include "engine/engine.hpp"

#include <chrono>

#include "engine/parallel.hpp"
#include "engine/reference_forces.hpp"
#include "engine/team.hpp"

namespace granseg {
namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

}  // namespace

template <int D>
Engine<D>::Engine(EngineParams<D> params, State<D> state, bool forces_valid)
    : p_(std::move(params)), state_(std::move(state)), neighbours_(p_), integrator_(p_.dt, p_.container) {
  if (!forces_valid) compute_forces();
}

template <int D>
void Engine<D>::advance(std::int64_t steps) {
  auto all_steps = [&] {
    for (std::int64_t k = 0; k < steps; ++k) one_step(k + 1 < steps);
  };
  // One region for all the steps, where a team suits (engine/team.hpp).
  const int threads = static_cast<int>(thread_count());
  if (Team::current() == nullptr && Team::suits(threads)) {
    Team::with_team(threads, all_steps);
    timings_.team_steps += steps;
  } else {
    all_steps();
  }
}

// One step: the opening half kick and drift (inside advance, already done by the last
// sweep), the clock and so the base moved on, the lists refreshed, then the forces with
// the closing half kick (and, when another step follows, its opening kick and drift).
template <int D>
void Engine<D>::one_step(bool fuse_next) {
  auto t0 = Clock::now();
  if (drifted_) drifted_ = false;
  else drift();
  ++state_.step;
  state_.time = static_cast<double>(state_.step) * p_.dt;
  timings_.integrate += seconds_since(t0);
  if (hook_ && hook_(state_)) neighbours_.invalidate();

  t0 = Clock::now();
  neighbours_.refresh(state_, p_, base_offset(), integrator_.fast_lists(), integrator_.fast_count(), timings_);
  timings_.neighbours += seconds_since(t0);

  t0 = Clock::now();
  if (fuse_next) {
    sweep<SweepThen::kick_and_drift>();
    drifted_ = true;
  } else {
    sweep<SweepThen::kick>();
  }
  timings_.forces += seconds_since(t0);
  ++timings_.steps;
}

template <int D>
double next_base_offset(const EngineParams<D>& p, const State<D>& s) {
  return p.base.offset(static_cast<double>(s.step + 1) * p.dt);
}

template <int D>
void Engine<D>::drift() {
  integrator_.prepare(state_.size(), thread_count());
  integrator_.kick_and_drift(state_, neighbours_.drift_refs(p_), next_base_offset(p_, state_));
  finish_drift();
}

template <int D>
void Engine<D>::finish_drift() {
  const DriftTally all = integrator_.combined();
  neighbours_.note_drift(all);
  if (integrator_.finish(state_, all, neighbours_.bounds_finite())) neighbours_.invalidate();
}

template <int D>
template <SweepThen Then>
void Engine<D>::sweep() {
  constexpr bool Drifting = Then == SweepThen::kick_and_drift;
  DriftRefs<D> refs;
  if constexpr (Drifting) {
    integrator_.prepare(state_.size(), thread_count());
    refs = neighbours_.drift_refs(p_);
  }
  sweep_.template run<Then>(state_, p_, neighbours_, integrator_, refs, base_offset(), base_velocity(),
                            next_base_offset(p_, state_));
  max_overlap_ = sweep_.max_overlap();
  if constexpr (Drifting) finish_drift();
}

template <int D>
void Engine<D>::compute_forces() {
  neighbours_.build(state_, p_, base_offset(), timings_);
  sweep<SweepThen::nothing>();
}

template <int D>
void Engine<D>::compute_forces_reference() {
  max_overlap_ = reference_forces(state_, p_);
}

template <int D>
std::pair<double, double> Engine<D>::list_sizes() const {
  const double n = static_cast<double>(std::max<std::size_t>(1, state_.size()));
  return {static_cast<double>(neighbours_.grains().pairs()) / n, static_cast<double>(neighbours_.base().pairs()) / n};
}

template class Engine<2>;
template class Engine<3>;

}  // namespace granseg
