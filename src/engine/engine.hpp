#pragma once
// The time-stepping engine: neighbours -> forces -> integration, for D = 2 or 3.
// One step reads like the physics (see step()): half kick and drift with the container
// enforced, move the base, refresh the neighbour lists when some pair may have come a
// skin closer (bounded by twice the largest displacement from a guess of the common
// motion, and by the spread of all displacements), forces at the new positions with the
// half-step velocities, half kick.
#include <atomic>
#include <chrono>
#include <cstdint>
#include <limits>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include "engine/candidate_test.hpp"
#include "engine/cell_grid.hpp"
#include "engine/pair_staging.hpp"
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
  std::int64_t team_steps = 0;  // steps run inside one region for many (engine/team.hpp)
};

template <int D>
class Engine {
 public:
  // forces_valid: the state's force/torque arrays already hold the forces of its
  // current positions and velocities (a restart); otherwise they are computed.
  Engine(EngineParams<D> params, State<D> state, bool forces_valid = false);

  void step() { advance(1); }
  // `steps` steps. Between two of them the opening half kick and drift of the next are
  // done inside the force sweep (each grain's as soon as its force is complete): the
  // same arithmetic, so the same bits as step() repeated, in one pass over the grains
  // fewer. The state is a whole step's only when advance returns.
  void advance(std::int64_t steps);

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
  // Per thread: what the drift measured, combined after the parallel region.
  struct alignas(64) DriftTally {
    double dc = 0, db = 0;  // largest squared displacements (see kick_and_drift)
    double lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};
    std::int64_t first_bad = std::numeric_limits<std::int64_t>::max();
    bool any_exit = false;
  };
  template <class Sep>
  struct Drift;
  template <class Sep>
  Drift<Sep> drift_of(Sep sep);
  void prepare_drift();
  void drift_begin(std::size_t t, std::size_t team);
  void finish_drift();
  void kick_and_drift();
  void one_step(bool fuse_next);
  void maybe_rebuild();
  void rebuild_grain_lists();
  bool lists_still_complete() const;
  void rebuild_base_lists();
  void spatial_sort();
  void size_blocks();
  std::int64_t share_start(std::size_t b, std::size_t parts, std::int64_t n) const;
  std::pair<std::int64_t, std::int64_t> this_threads_share(std::int64_t n) const;
  // The forces of the current state; with Kick, each grain's closing half kick too
  // (one pass over the grains fewer).
  enum class After { nothing, kick, kick_and_drift };
  template <After Then>
  void forces();
  Vec<D> external_force(std::size_t i, double drag) const;
  double settle_drag_now() const;
  [[noreturn]] void report_bad_state() const;
  void remove_exited();
  // Per thread: the contact that overlapped most in the last force pass (j: the partner,
  // or base true), for the message when it is too much.
  struct alignas(64) WorstContact { double overlap = 0; std::uint32_t i = 0, j = 0; bool base = false; };
  [[noreturn]] void report_overlap(const WorstContact& w) const;

  EngineParams<D> p_;
  State<D> state_;

  CellGrid<D> grain_grid_;
  CellGrid<2> base_grid_;
  int base_cap_ = D == 2 ? 16 : 24;
  // Half lists: row i holds the partners j > i (sorted), compressed: pairs
  // grain_start_[i] .. grain_start_[i + 1] - 1 of grain_nbr_. Each pair's force is
  // computed once and added to both grains in ascending partner order (lower partners
  // first), which is exactly the order, and so the bits, of a full loop over partners;
  // the pairs that cross thread blocks pass through pair_force_. See forces().
  std::vector<std::uint32_t> grain_start_, grain_nbr_;
  // Per list slot: the row's grain, with kCrossing set on the row's crossing tail (see
  // cross_slot_), so that the force sweep walks a chunk's pairs in one loop, not a short
  // loop per row (see forces()).
  std::vector<std::uint32_t> grain_owner_;
  static constexpr std::uint32_t kCrossing = kSlotCrossing, kOwnerMask = kSlotOwnerMask;
  std::size_t max_row_ = 0;  // the longest row
  // Per thread, during a build: its rows (and each slot's row, as in grain_owner_), and
  // their totals; the buffers' capacity is kept for the next build.
  struct alignas(64) ScanBuffer {
    std::vector<std::uint32_t> rows, owners;
    std::uint32_t pairs = 0, crossing = 0, longest = 0;
  };
  std::vector<ScanBuffer> scan_;
  SlotColumns<D> slots_;  // the grains in the grid's binned order, during a build
  // The force sweep's blocks, fixed at each list build: block b holds grains
  // block_start_[b] .. block_start_[b + 1] - 1.
  std::vector<std::uint32_t> block_start_;
  // Each thread's share of the grains, and the seconds its sweeps took since the last
  // build: the next build sizes the blocks so that the threads finish together (the CPUs
  // of a shared machine run at different speeds, by a quarter on these VMs at times). Only
  // which thread sums which grain depends on them, never the sums.
  std::vector<double> block_share_;
  struct alignas(64) SweepClock { double seconds = 0; };
  std::vector<SweepClock> sweep_clock_;
  // Per grain: the first slot of its row whose partner is in a later block (the row's
  // crossing tail), and where that tail's pairs sit in pair_force_ (cross_index_[i] ..
  // cross_index_[i + 1] - 1).
  std::vector<std::uint32_t> cross_slot_, cross_index_;
  // The crossing pairs again, from their higher partner j (i the lower one, q its place in
  // pair_force_): sorted by j, then by the lower partner; block b's grains have entries
  // lower_block_[b] .. lower_block_[b + 1] - 1.
  struct LowerCross { std::uint32_t j, q, i; };
  std::vector<LowerCross> lower_cross_;
  // Per block, the last sweep (by sweep_epoch_) whose crossing pairs into it are in
  // pair_force_: the block's thread computes them first, and the thread of the block they
  // come from waits for that before it sums or moves their lower partners (see forces()).
  struct alignas(64) Ready { std::atomic<std::uint64_t> sweep{0}; };
  std::vector<Ready> cross_ready_;
  std::uint64_t sweep_epoch_ = 0;
  std::vector<std::uint32_t> lower_block_;
  std::vector<Vec<D>> pair_force_;  // the crossing pairs' forces (on the lower partner)
  std::vector<Spin<D>> pair_torque_;
  // Per thread: the in-range contacts of a chunk of rows (grain pairs, then each row's
  // base contacts), staged so that their forces are computed in one loop without a
  // branch per contact. One column per component (structure of arrays), so that the
  // compiler runs that loop several contacts to a vector instruction (see forces()).
  static constexpr int kSpinParts = D == 2 ? 1 : 3;
  struct Staged {
    // Column c holds entries c * kStride .. c * kStride + kCap - 1 of one buffer: with a
    // stride fixed at compile time one pointer reaches every column (a pointer per column
    // spilled registers in the staging loop), and a stride that is not a multiple of 4 KiB
    // keeps the columns' first entries out of one cache set.
    static constexpr std::size_t kCap = 4096;  // contacts of one chunk at most
    static constexpr std::size_t kStride = kCap + 24;
    static constexpr int kD = 0, kV = D, kF = 2 * D;  // separation, v_i - v_j, force on i
    static constexpr int kSh = 3 * D, kT = 3 * D + kSpinParts;  // spins' half sum, torque per diameter
    static constexpr int kR2 = 3 * D + 2 * kSpinParts, kR = kR2 + 1, kSigma = kR2 + 2, kColumns = kR2 + 3;
    std::vector<double> columns;
    // Entries a row's base contacts fill at a time (past kCap too: kStride leaves room).
    static constexpr std::uint32_t kRowFill = 8;
    static_assert(kStride - kCap >= kStagingSlack);
    std::vector<std::uint32_t> i, j;  // the contact's grains (j: the partner; not set for the base)
    // Column c of the buffer sc points to; a spin or torque fills kSpinParts columns from c.
    [[gnu::always_inline]] static double* column(double* sc, int c) {
      return sc + static_cast<std::size_t>(c) * kStride;
    }
    [[gnu::always_inline]] static void put_spin(double* sc, int c, std::size_t k, const Spin<D>& w) {
      if constexpr (D == 2) column(sc, c)[k] = w;
      else for (int a = 0; a < 3; ++a) column(sc, c + a)[k] = w[a];
    }
    [[gnu::always_inline]] static Spin<D> spin_at(double* sc, int c, std::size_t k) {
      Spin<D> w{};
      if constexpr (D == 2) w = column(sc, c)[k];
      else for (int a = 0; a < 3; ++a) w[a] = column(sc, c + a)[k];
      return w;
    }
    void reserve() {
      if (!j.empty()) return;
      columns.resize(kColumns * kStride);
      i.resize(kStride);
      j.resize(kStride);
    }
  };
  std::vector<Staged> staged_;
  template <bool Tr, class Sep>
  static std::uint32_t stage_pairs(std::uint32_t p, std::uint32_t p_end, const std::uint32_t* g_owner,
                                   const std::uint32_t* g_nbr, const Vec<D>* pos, const Vec<D>* vel,
                                   const Spin<D>* spin, const double* diam, double cf, Sep sep, std::uint32_t* si,
                                   std::uint32_t* sj, double* sc);
  std::vector<DriftTally> drift_tally_;  // per thread
  std::vector<WorstContact> worst_;
  bool drifted_ = false;  // inside advance: the next step's kick and drift are done
  // Base partners, compressed like the grain rows: grain i's are base_nbr_[base_start_[i]
  // .. base_start_[i + 1] - 1] (built at a fixed width in base_scratch_ first).
  std::vector<std::uint32_t> base_start_, base_nbr_, base_scratch_;
  std::vector<std::uint32_t> base_rows_;  // the grains with base partners, ascending
  struct alignas(64) BaseTally { std::uint32_t rows = 0, pairs = 0; };
  std::vector<BaseTally> base_tally_;  // per thread during a build: its share's rows with partners, and partners
  std::vector<Vec<D>> grain_ref_, base_ref_;            // positions at the last builds
  std::vector<double> base_inv_slack2_;                 // per grain: 1 / (allowed base-frame move)^2
  double grain_drift_ = 0;     // bound on how much closer any pair has come since the build
  // Guess of the bed's common displacement since the build (extrapolated from the
  // centres of the last two steps' displacement boxes): the drift bound measures from it.
  double drift_centre_[3] = {0, 0, 0}, drift_centre_prev_[3] = {0, 0, 0};
  double max_disp2_base_ = 0;  // largest (base-frame displacement / slack)^2
  // Grains more than half a skin from the guess of the common motion, per thread (the
  // ones it drifted, ascending), their count, and that guess, from the last drift. Each
  // list on its own cache line (the threads push onto theirs during the sweep).
  struct alignas(64) FastList { std::vector<std::uint32_t> grains; };
  std::vector<FastList> fast_per_thread_;
  std::size_t fast_count_ = 0;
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
