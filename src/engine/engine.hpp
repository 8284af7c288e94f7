#pragma once
// The time-stepping engine: neighbours -> forces -> integration, for D = 2 or 3.
// One step reads like the physics (see step()): half kick and drift with the container
// enforced, move the base, refresh the neighbour lists when some pair may have come a
// skin closer (bounded by twice the largest displacement, and by the spread of all
// displacements), forces at the new positions with the half-step velocities, half kick.
#include <chrono>
#include <cstdint>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include "engine/cell_grid.hpp"
#include "engine/state.hpp"
#include "geometry/base_profile.hpp"
#include "geometry/container.hpp"
#include "model/contact.hpp"
#include "model/normal_laws.hpp"

namespace granseg {

using AnyLaw = std::variant<WcaLaw, LinearLaw, HertzLaw>;

// How a base profile point maps into the grains' space.
enum class BaseMapping {
  planar,  // s = x: base discs (2D) or rods along y (3D box)
  radial   // s = distance from the z axis: tori (3D cylinder)
};

template <int D>
struct EngineParams {
  AnyLaw law = WcaLaw{};
  DampingParams damping;
  double g = 5.0;
  double dt = 0.005;
  double skin = 0.3;          // Verlet skin: lists hold pairs within range + skin
  double settle_drag = 0.0;   // while settling (time < 0): extra force -settle_drag m v
  int sort_every = 2000;      // steps between spatial sorts of the grain arrays
  double max_overlap = 0.9;   // a contact overlapping more than this share of sigma is fatal
  Container<D> container;
  BaseProfile base;           // empty: no base
  BaseMapping mapping = BaseMapping::planar;
  double base_period = 0.0;   // > 0: the profile is periodic in s with this period
  double max_diameter = 1.0;  // largest grain the lists must serve (feed included)
};

struct StepTimings {
  double forces = 0, neighbours = 0, integrate = 0;  // seconds
  std::int64_t grain_rebuilds = 0, base_rebuilds = 0, steps = 0;
  // Steps at which the drift bound asked for a rebuild but the fast grains' check
  // showed the lists still complete.
  std::int64_t grain_rebuilds_avoided = 0;
};

template <int D>
class Engine {
 public:
  // forces_valid: the state's force/torque arrays already hold the forces of its
  // current positions and velocities (a restart); otherwise they are computed.
  Engine(EngineParams<D> params, State<D> state, bool forces_valid = false);

  void step();
  void advance(std::int64_t steps) { for (std::int64_t k = 0; k < steps; ++k) step(); }

  State<D>& state() { return state_; }
  const State<D>& state() const { return state_; }
  const EngineParams<D>& params() const { return p_; }
  double time() const { return state_.time; }
  double base_offset() const { return p_.base.offset(state_.time); }
  double base_velocity() const { return p_.base.velocity(state_.time); }
  double last_max_overlap() const { return max_overlap_; }
  const StepTimings& timings() const { return timings_; }
  // Mean list entries per grain: grain pairs (each pair once) and base partners.
  std::pair<double, double> list_sizes() const;
  void reset_timings() { timings_ = {}; }

  // After grains were added or removed from outside (feed).
  void state_changed();

  // Grains that left through the container's openings since the last call, in the
  // order they left: (opening index, species, id).
  struct Exit { int opening; Species species; std::uint64_t id; };
  std::vector<Exit> take_exits() { return std::exchange(exits_, {}); }
  // Recomputes forces from scratch (lists rebuilt); for tests and restarts.
  void compute_forces();

  // The reference path: the same forces from an O(N^2) loop over all pairs and all
  // base grains, no lists. Tests compare the optimised path against it.
  void compute_forces_reference();

 private:
  void kick_and_drift();
  void maybe_rebuild();
  void rebuild_grain_lists();
  bool lists_still_complete() const;
  void rebuild_base_lists();
  void spatial_sort();
  // The forces of the current state; with Kick, each grain's closing half kick too
  // (one pass over the grains fewer).
  template <bool Kick>
  void forces();
  Vec<D> external_force(std::size_t i, double drag) const;
  double settle_drag_now() const;
  [[noreturn]] void report_bad_state() const;
  void remove_exited();
  [[noreturn]] void report_overlap() const;

  EngineParams<D> p_;
  State<D> state_;

  CellGrid<D> grain_grid_;
  CellGrid<2> base_grid_;
  int base_cap_ = D == 2 ? 16 : 24;
  // Half lists: row i holds the partners j > i (sorted), compressed: pairs
  // grain_start_[i] .. grain_start_[i + 1] - 1 of grain_nbr_. Each pair's force is
  // computed once and added to both grains in ascending partner order (lower partners
  // first), which is exactly the order, and so the bits, of a full loop over partners;
  // the pairs that cross thread blocks pass through pair_force_ (lower partners via
  // lower_*). See forces().
  std::vector<std::uint32_t> grain_start_, grain_nbr_;
  std::size_t max_row_ = 0;  // the longest row
  std::vector<std::vector<std::uint32_t>> scan_rows_;  // per thread: its rows during a build
  struct GridSlot { Vec<D> r; double d; std::uint32_t index; };
  std::vector<GridSlot> slots_;  // the grains in the grid's binned order, during a build
  std::vector<std::uint32_t> lower_start_, lower_pair_;
  std::vector<Vec<D>> pair_force_;
  std::vector<Spin<D>> pair_torque_;
  std::vector<std::uint32_t> base_count_, base_nbr_;
  std::vector<Vec<D>> grain_ref_, base_ref_;            // positions at the last builds
  std::vector<double> base_inv_slack2_;                 // per grain: 1 / (allowed base-frame move)^2
  double grain_drift_ = 0;     // bound on how much closer any pair has come since the build
  // Guess of the bed's common displacement since the build (extrapolated from the
  // centres of the last two steps' displacement boxes): the drift bound measures from it.
  double drift_centre_[3] = {0, 0, 0}, drift_centre_prev_[3] = {0, 0, 0};
  double max_disp2_base_ = 0;  // largest (base-frame displacement / slack)^2
  // Grains more than half a skin from the guess of the common motion (ascending), and
  // that guess, from the last drift.
  std::vector<std::uint32_t> fast_;
  std::vector<std::vector<std::uint32_t>> fast_per_thread_;
  Vec<D> fast_centre_{};
  bool lists_valid_ = false;
  double max_overlap_ = 0;
  StepTimings timings_;
  std::vector<int> exit_of_;   // per grain, the opening it left through in this drift
  std::vector<Exit> exits_;
};

extern template class Engine<2>;
extern template class Engine<3>;

}  // namespace granseg
