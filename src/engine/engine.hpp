#pragma once
// The time-stepping engine for D = 2 or 3: a few parts, each with one job, run by a short
// step script (Engine::one_step):
//   Integrator  the half kicks and drift, the container, escapes and bad states;
//   Neighbours  the grain and base neighbour lists and when to rebuild them;
//   ForceSweep  the contact forces from the lists, in one sweep per thread;
//   reference_forces  the same forces from an O(N^2) loop, the tests' oracle.
// Results are the same bits on any number of threads and after a restart.
#include <cstdint>
#include <functional>
#include <utility>
#include <vector>

#include "engine/engine_params.hpp"
#include "engine/force_sweep.hpp"
#include "engine/integrator.hpp"
#include "engine/neighbours.hpp"
#include "engine/state.hpp"
#include "engine/step_timings.hpp"

namespace granseg {

template <int D>
class Engine {
 public:
  using Exit = typename Integrator<D>::Exit;

  // forces_valid: the state's force and torque arrays already hold the forces of its
  // positions and velocities (a restart); otherwise they are computed.
  Engine(EngineParams<D> params, State<D> state, bool forces_valid = false);

  void step() { advance(1); }
  // `steps` steps. Between two of them the opening half kick and drift of the next are
  // done inside the force sweep, each grain's as soon as its force is complete: the
  // same arithmetic, so the same bits as step() repeated. The state is a whole step's
  // only when advance returns.
  void advance(std::int64_t steps);

  State<D>& state() { return state_; }
  const State<D>& state() const { return state_; }
  const EngineParams<D>& params() const { return p_; }
  double time() const { return state_.time; }
  double base_offset() const { return p_.base.offset(state_.time); }
  double base_velocity() const { return p_.base.velocity(state_.time); }
  double last_max_overlap() const { return max_overlap_; }
  const StepTimings& timings() const { return timings_; }
  void reset_timings() { timings_ = {}; }
  // Mean list entries per grain: grain pairs (each pair once) and base partners.
  std::pair<double, double> list_sizes() const;

  // After grains were added or removed from outside (feed).
  void state_changed() { neighbours_.invalidate(); }

  // Called in every step after the drift and the clock, before the lists: a caller that
  // shares one system with other processes (app/slab_split.hpp) exchanges grains there.
  // It returns whether the state's grains or their order changed (the lists are then
  // rebuilt). With a hook, advance() should be called one step at a time.
  using StepHook = std::function<bool(State<D>&)>;
  void set_step_hook(StepHook hook) { hook_ = std::move(hook); }

  // Grains that left through the container's openings since the last call, in the order
  // they left.
  std::vector<Exit> take_exits() { return integrator_.take_exits(); }

  // Recomputes the forces from scratch (lists rebuilt); for tests and restarts.
  void compute_forces();
  // The same forces from the reference path (engine/reference_forces.hpp).
  void compute_forces_reference();

 private:
  void one_step(bool fuse_next);
  void drift();
  template <SweepThen Then>
  void sweep();
  void finish_drift();

  EngineParams<D> p_;
  State<D> state_;
  Neighbours<D> neighbours_;
  Integrator<D> integrator_;
  ForceSweep<D> sweep_;
  bool drifted_ = false;  // inside advance: the next step's kick and drift are done
  double max_overlap_ = 0;
  StepTimings timings_;
  StepHook hook_;
};

extern template class Engine<2>;
extern template class Engine<3>;

}  // namespace granseg
